"""The strapdown navigator: explicit state, chunked processing over numba kernels.

A :class:`Navigator` holds the whole state of the navigation computer in one
float64 vector (plus at most ``n - 1`` buffered sensor samples that do not yet
make a full attitude update), so it can process a recording in chunks of any
size, stream, and be checkpointed with :meth:`Navigator.get_state` /
:meth:`Navigator.set_state`. Processing in chunks gives bit-identical results
to processing at once.

The structure is Savage's multi-rate one (*Strapdown Analytics*, 2nd ed.,
sec. 7): sensor samples (rates or increments) at ``f_s``; attitude update
every ``coning_samples`` samples; velocity/position update every
``nav_every`` attitude updates. Equations: :mod:`._nav_kernels`.
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from .. import earth
from .. import rotation as rot
from ..errors import AlgorithmError, InputError
from . import _nav_kernels as nk
from ._attitude_kernels import y_from_quat_nb
from .attitude import REPRESENTATIONS
from .coning import coning_coefficients
from .integrators import get_method, rate_poly_matrix_increments, rate_poly_matrix_rates

__all__ = ["NavigatorConfig", "Navigator", "navigate", "resample_reference",
           "trajectory_frame", "trajectory_with_initial", "prepend_initial", "initial_row",
           "TRAJECTORY_COLUMNS", "PVA_COLUMNS"]

PVA_COLUMNS = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]
TRAJECTORY_COLUMNS = PVA_COLUMNS + ["q_w", "q_x", "q_y", "q_z"]

_ALTITUDE_MODES = {"free": nk.ALT_FREE, "fixed": nk.ALT_FIXED, "damped": nk.ALT_DAMPED}
_GRAVITY = {"somigliana": nk.GRAV_SOMIGLIANA, "j2": nk.GRAV_J2}
_HDAMP = {"off": nk.HDAMP_OFF, "feedback": nk.HDAMP_FEEDBACK, "forward": nk.HDAMP_FORWARD}
_FRAMES = ("ned", "eci")
_OUT_COLS = 14
_EMPTY = np.empty(0)
_EMPTY3 = np.empty((0, 3))
_EMPTY2 = np.empty((0, 2))


def _choice(name: str, value: str, choices) -> str:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}; got {value!r}")
    return value


@dataclass(frozen=True)
class NavigatorConfig:
    """Options of the navigation computer.

    Parameters
    ----------
    attitude
        Attitude algorithm: ``"rotvec"`` (rotation vector, Savage; default),
        ``"quaternion"`` (Rodrigues-Hamilton), ``"dcm"`` (Poisson equation) or
        ``"euler"`` (Euler-Krylov angles).
    integrator
        ``"coning"`` (closed-form ``n``-sample rotation vector; rotvec only),
        an explicit Runge-Kutta method of thesis Table 2.1 (``euler``,
        ``modified-euler``, ``midpoint``, ``kutta3``, ``heun3``, ``rk4``,
        ``rk38``) or a predictor-corrector method of Table 2.2 (``pc2``,
        ``abm3``, ``abm4``). Default: ``coning`` for rotvec, ``rk4`` otherwise.
    coning_samples
        Number ``n`` of sensor samples per attitude update (1-6); the coning
        and sculling corrections use ``n`` samples.
    nav_frame
        ``"ned"`` (local level, generalized Poisson equation) or ``"eci"``.
    altitude
        Vertical channel: ``"free"`` (unstable, thesis 2.1), ``"fixed"``
        (held at ``altitude_ref``, or the initial altitude) or ``"damped"``
        (second-order loop on an external height, see ``damping_period``).
    gravity
        Gravity model of both frames (``[navigator] gravity`` in a config file):

        - ``"somigliana"`` (default): WGS-84 normal gravity with the height
          term (:func:`strapdown.earth.normal_gravity`). NED uses
          ``g_n = [0, 0, g(lat, h)]``; ECI uses the gravitation that
          reproduces it, ``gamma_e = mat_en g_n - RATE^2 [x, y, 0]`` (normal
          gravity minus the centrifugal acceleration, rotated to ECI;
          :func:`strapdown.earth.normal_gravitation_ecef`), so an IMU record
          gives the same trajectory in either frame;
        - ``"j2"``: J2 gravitation (Groves eq. 2.142); NED adds the
          centrifugal term (:func:`strapdown.earth.gravity_ecef`), ECI uses it
          as is.

        Match the model that generated the data: the two differ by about
        1e-5 m/s^2, which a free vertical channel turns into ~100 m in 1 h.
    n_sub
        Rotation-vector sub-steps per attitude update for Runge-Kutta and
        predictor-corrector integration of the Bortz equation.
    nav_every
        Attitude updates per velocity/position update (NED; slow loop).
        Between navigation updates the output holds the last position and
        velocity.
    damping_period
        Period [s] of the damped vertical loop (damping ratio 0.707).
    altitude_ref
        Height for ``altitude="fixed"`` [m]; default the initial height.
    horizontal_damping
        Damping of the Schuler oscillations of the horizontal channels by an
        external NED horizontal velocity ``v_ref`` (thesis 2.5; NED frame only;
        the reference is passed as ``v_ext`` to :meth:`Navigator.process_arrays`
        or :func:`navigate`):

        - ``"off"`` (default): the undamped, free-running Schuler loop;
        - ``"feedback"``: negative feedback of ``dv = v_n - v_ref`` around the
          first integrator (thesis Fig. 2.15), ``v_n' = ... - k_v dv``. The
          single-channel error equations ``dv' = -g beta - k_v dv + b``,
          ``beta' = dv / R + eps`` give ``s^2 + k_v s + w_0^2``: damping ratio
          ``zeta = k_v / (2 w_0)``, natural frequency ``w_0 = sqrt(g/R)``
          unchanged; a constant gyro drift leaves the steady tilt
          ``beta_ss = k_v eps / w_0^2`` (thesis eq. 2.50);
        - ``"forward"``: forward link around the first integrator (thesis
          Fig. 2.16): the velocity fed to the platform-rate channel is
          ``v + k_f dv'``, so that ``beta' = (dv + k_f dv') / R + eps`` and
          ``beta'' + k_f w_0^2 beta' + w_0^2 beta = eps'`` (thesis eq. 2.54):
          ``zeta = k_f w_0 / 2``; no steady tilt from a constant drift, only
          from a drift ramp, ``beta_ss = eps' / w_0^2``.

        References: Titterton & Weston, *Strapdown Inertial Navigation
        Technology*, 2nd ed., sec. 10.2 (damped Schuler loop); Britting,
        *Inertial Navigation Systems Analysis*, ch. 8; Savage, *Strapdown
        Analytics*, sec. 14. The closed forms: :mod:`strapdown.analysis.damping`.
    horizontal_damping_ratio
        Damping ratio ``zeta`` >= 0 of the damped horizontal loop; the gain is
        ``k_v = 2 zeta w_0`` [1/s] (feedback) or ``k_f = 2 zeta / w_0`` [s]
        (forward), ``w_0`` the Schuler frequency at the initial position.
    horizontal_damping_gain
        The gain itself (``k_v`` [1/s] or ``k_f`` [s], >= 0), instead of
        ``horizontal_damping_ratio``.
    """

    attitude: str = "rotvec"
    integrator: str | None = None
    coning_samples: int = 2
    nav_frame: str = "ned"
    altitude: str = "free"
    gravity: str = "somigliana"
    n_sub: int = 1
    nav_every: int = 1
    damping_period: float = 100.0
    altitude_ref: float | None = None
    horizontal_damping: str = "off"
    horizontal_damping_ratio: float = 0.5
    horizontal_damping_gain: float | None = None

    def __post_init__(self) -> None:
        _choice("attitude", self.attitude, tuple(REPRESENTATIONS))
        _choice("nav_frame", self.nav_frame, _FRAMES)
        _choice("altitude", self.altitude, tuple(_ALTITUDE_MODES))
        _choice("gravity", self.gravity, tuple(_GRAVITY))
        if self.integrator is None:
            object.__setattr__(self, "integrator",
                               "coning" if self.attitude == "rotvec" else "rk4")
        method = get_method(self.integrator)
        if method.name == "coning" and self.attitude != "rotvec":
            raise ValueError("integrator 'coning' applies to attitude='rotvec' only")
        if not 1 <= int(self.coning_samples) <= 6:
            raise ValueError(f"coning_samples must be 1..6, got {self.coning_samples}")
        if int(self.n_sub) < 1 or int(self.nav_every) < 1:
            raise ValueError("n_sub and nav_every must be >= 1")
        if self.nav_every > 1 and self.nav_frame == "eci":
            raise ValueError("nav_every > 1 is supported in the NED frame only")
        if not self.damping_period > 0:
            raise ValueError("damping_period must be > 0 s")
        _choice("horizontal_damping", self.horizontal_damping, tuple(_HDAMP))
        if not (np.isfinite(self.horizontal_damping_ratio) and self.horizontal_damping_ratio >= 0):
            raise ValueError("horizontal_damping_ratio must be finite and >= 0, got "
                             f"{self.horizontal_damping_ratio!r}")
        if self.horizontal_damping_gain is not None and not (
                np.isfinite(self.horizontal_damping_gain) and self.horizontal_damping_gain >= 0):
            raise ValueError("horizontal_damping_gain must be finite and >= 0, got "
                             f"{self.horizontal_damping_gain!r}")
        if self.horizontal_damping != "off" and self.nav_frame != "ned":
            raise ValueError("horizontal_damping is supported in the NED frame only "
                             "(nav_frame='ned')")

    @classmethod
    def from_mapping(cls, mapping: dict[str, Any], source: str | None = None,
                     table: str = "navigator") -> NavigatorConfig:
        """Build from a mapping (e.g. the ``[navigator]`` TOML table).

        Every key is checked before the options are: an unknown key, a value of the
        wrong type (``coning_samples = "two"``; an integer key given a float, even an
        integral one such as ``2.0``, as for every integer key of a configuration) or
        an invalid option is a :class:`~strapdown.config.ConfigError` naming
        ``source``, the line of the key when ``source`` is a readable TOML file, and
        the dotted key ``table.key``.
        """
        import re

        from ..config import ConfigError, Spec, validate
        from ..config.files import locate

        known = {f.name: f for f in fields(cls)}

        def fail(message: str, key: str | None) -> ConfigError:
            where = None if key is None else (f"{table}.{key}" if table else key)
            return locate(ConfigError(message, file=source, key=where))

        for key, value in mapping.items():
            if key not in known:
                raise fail(f"unknown navigator option; expected one of "
                           f"{', '.join(sorted(known))}", key)
            annotation = str(known[key].type)
            if value is None and "None" in annotation:
                continue
            kind = {"int": int, "float": float, "str": str}.get(
                annotation.split("|")[0].strip())
            if kind is not None:
                try:
                    validate({key: value}, {key: Spec(type=kind)}, source, prefix=table)
                except ConfigError as exc:
                    raise locate(exc) from None
        try:
            return cls(**mapping)
        except (TypeError, ValueError) as exc:
            message = " ".join(str(exc).split())
            named = [k for k in known if re.search(rf"\b{k}\b", message)]
            raise fail(message, named[0] if named else None) from None


class Navigator:
    """Strapdown navigation computer with an explicit, checkpointable state.

    Parameters
    ----------
    pva
        Initial position, velocity and attitude: mapping or sequence with
        ``lat, lon`` [deg], ``alt`` [m], ``VN, VE, VD`` [m/s], ``roll, pitch,
        heading`` [deg].
    config
        :class:`NavigatorConfig` (default options if omitted).
    kind
        ``"increments"`` (``dtheta``/``dv`` per sample interval) or
        ``"rates"`` (angular rate and specific force samples).

    Notes
    -----
    The first sample passed to :meth:`process` sets the initial time; for
    increments its increment is not used, for rates it is the first rate
    sample. Each later increment covers ``(t_prev, t]``. Rates are turned
    into sub-interval increments by integrating the degree-``n`` polynomial
    through the ``n + 1`` samples of each attitude update (the trapezoid rule
    for ``n = 1``, Simpson's rule, thesis eq. 2.30, for ``n = 2``).
    """

    def __init__(self, pva: ArrayLike | dict, config: NavigatorConfig | None = None,
                 kind: str = "increments") -> None:
        self.config = config or NavigatorConfig()
        self.kind = _choice("kind", kind, ("increments", "rates"))
        cfg = self.config
        n = int(cfg.coning_samples)
        self._n = n
        self._pva0 = _pva_array(pva)
        method = get_method(cfg.integrator)
        self._opts = np.array([REPRESENTATIONS[cfg.attitude], method.id, n,
                               _ALTITUDE_MODES[cfg.altitude], _GRAVITY[cfg.gravity],
                               cfg.n_sub, cfg.nav_every, int(self.kind == "rates"),
                               _HDAMP[cfg.horizontal_damping]],
                              dtype=np.int64)
        w_v = 2 * np.pi / cfg.damping_period
        h_ref = self._pva0[2] if cfg.altitude_ref is None else float(cfg.altitude_ref)
        # damped vertical loop: s^2 + 2 zeta w_v s + w_v^2 once the gravity gradient 2 g/R
        # of the free channel is cancelled
        w_s = earth.schuler_frequency(np.radians(self._pva0[0]), self._pva0[2])
        k_v, k_f = self.horizontal_gains()
        self._params = np.array([h_ref, 2 * 0.707 * w_v, w_v ** 2 + 2 * w_s ** 2, k_v, k_f])
        # one trailing zero keeps the array non-empty for n = 1 (no coning term)
        self._coeffs = np.ascontiguousarray(np.r_[coning_coefficients(n), 0.0], dtype=float)
        self._mat_inc = np.ascontiguousarray(rate_poly_matrix_increments(n, 1.0), dtype=float)
        self._mat_rate = np.ascontiguousarray(rate_poly_matrix_rates(n, 1.0), dtype=float)
        self._rate_to_inc = _rate_integration_matrix(n)
        self._tab = (np.ascontiguousarray(method.c, dtype=float),
                     np.ascontiguousarray(method.a, dtype=float),
                     np.ascontiguousarray(method.b, dtype=float))
        self._kernel = nk.run_ned if cfg.nav_frame == "ned" else nk.run_eci
        self._state: np.ndarray | None = None
        self._buf = np.empty((0, 8))  # samples (t, gyro, accel, h_ext) short of an update
        self._vbuf = np.empty((0, 2))  # their external velocity (horizontal damping)

    def horizontal_gains(self) -> tuple[float, float]:
        """Gains ``(k_v [1/s], k_f [s])`` of the damped horizontal channels (zero when off).

        From ``horizontal_damping_gain``, else from the damping ratio ``zeta``:
        ``k_v = 2 zeta w_0`` (feedback), ``k_f = 2 zeta / w_0`` (forward), with
        ``w_0`` the Schuler frequency at the initial latitude and height.
        """
        cfg = self.config
        if cfg.horizontal_damping == "off":
            return 0.0, 0.0
        w_0 = earth.schuler_frequency(np.radians(self._pva0[0]), self._pva0[2])
        zeta = float(cfg.horizontal_damping_ratio)
        if cfg.horizontal_damping == "feedback":
            k = 2 * zeta * w_0 if cfg.horizontal_damping_gain is None else cfg.horizontal_damping_gain
            return float(k), 0.0
        k = 2 * zeta / w_0 if cfg.horizontal_damping_gain is None else cfg.horizontal_damping_gain
        return 0.0, float(k)

    # -- state ----------------------------------------------------------------
    def _init_state(self, t0: float, w0: np.ndarray | None, f0: np.ndarray | None
                    ) -> np.ndarray:
        lat, lon, alt, vn, ve, vd, r, p, h = self._pva0
        lat, lon, r, p, h = np.radians([lat, lon, r, p, h])
        s = np.zeros(nk.STATE_SIZE)
        s[nk.S_T] = t0
        s[nk.S_T0] = t0
        s[nk.S_HEXT_PREV] = np.nan
        s[nk.S_VEXT_PREV:nk.S_VEXT_PREV + 2] = np.nan
        s[nk.S_DVERR_PREV:nk.S_DVERR_PREV + 2] = np.nan
        q_nb = rot.quat_from_rph(r, p, h)
        if self.config.nav_frame == "ned":
            s[nk.S_POS:nk.S_POS + 3] = lat, lon, alt
            s[nk.S_VEL:nk.S_VEL + 3] = vn, ve, vd
            q = q_nb
        else:
            r_i, v_i = nk.ned_to_eci_nb(lat, lon, alt, vn, ve, vd, 0.0)
            s[nk.S_POS:nk.S_POS + 3] = r_i
            s[nk.S_VEL:nk.S_VEL + 3] = v_i
            s[nk.S_POS_PREV + 2] = alt  # the kernel keeps the last height here
            # ECI coincides with ECEF at t0: q_ib = q_en ⊗ q_nb
            q = rot.quat_mult(rot.quat_from_mat(earth.mat_en(lat, lon)), q_nb)
        s[nk.S_Q:nk.S_Q + 4] = q
        y_from_quat_nb(int(self._opts[nk.O_REP]), np.ascontiguousarray(q, dtype=float),
                       s[nk.S_Y:nk.S_Y + 9])
        if w0 is not None:
            s[nk.S_W_PREV:nk.S_W_PREV + 3] = w0
            s[nk.S_F_PREV:nk.S_F_PREV + 3] = f0
        return s

    def get_state(self) -> dict[str, Any]:
        """A copy of the full state (for checkpoints)."""
        return {"state": None if self._state is None else self._state.copy(),
                "buffer": self._buf.copy(), "v_buffer": self._vbuf.copy()}

    def set_state(self, saved: dict[str, Any]) -> None:
        """Restore a state saved by :meth:`get_state` of a navigator with the same config."""
        self._state = None if saved["state"] is None else np.array(saved["state"], dtype=float)
        self._buf = np.array(saved["buffer"], dtype=float).reshape(-1, 8)
        # checkpoints from before horizontal damping have no velocity buffer
        vbuf = saved.get("v_buffer")
        self._vbuf = (np.full((len(self._buf), 2), np.nan) if vbuf is None
                      else np.array(vbuf, dtype=float).reshape(-1, 2))

    @property
    def time(self) -> float | None:
        """Time of the last attitude update (None before the first sample)."""
        return None if self._state is None else float(self._state[nk.S_T])

    # -- processing -------------------------------------------------------------
    def process_arrays(self, t: ArrayLike, gyro: ArrayLike, accel: ArrayLike,
                       h_ext: ArrayLike | None = None, v_ext: ArrayLike | None = None
                       ) -> np.ndarray:
        """Process a chunk of samples; return raw output rows.

        Rows are ``t, lat, lon [rad], alt, VN, VE, VD, q_w, q_x, q_y, q_z,
        roll, pitch, heading [rad]`` (``q_nb``), one per completed attitude
        update. ``gyro``/``accel`` are increments or rates as ``kind`` says,
        shape (m, 3), body axes FRD. ``h_ext`` (m,) is the external height
        for ``altitude="damped"`` (NaN where none). ``v_ext`` (m, 2) is the
        external NED horizontal velocity ``VN, VE`` [m/s] for
        ``horizontal_damping`` (a row of NaN where none: that navigation
        interval is not corrected); a reference at a lower rate is brought to
        the sample times by :func:`resample_reference`.
        """
        # writable too: a read-only array would compile the kernels a second time
        t = np.require(t, dtype=float, requirements="CW").reshape(-1)
        gyro = np.require(gyro, dtype=float, requirements="CW").reshape(-1, 3)
        accel = np.require(accel, dtype=float, requirements="CW").reshape(-1, 3)
        if not (len(t) == len(gyro) == len(accel)):
            raise ValueError("t, gyro and accel must have the same number of rows")
        damped = self.config.altitude == "damped"
        if damped and h_ext is None:
            raise ValueError("altitude='damped' needs an external height h_ext")
        h = (np.ascontiguousarray(np.broadcast_to(np.asarray(h_ext, dtype=float), t.shape))
             if damped else None)
        hdamp = self.config.horizontal_damping != "off"
        if hdamp and v_ext is None:
            raise ValueError(f"horizontal_damping={self.config.horizontal_damping!r} needs an "
                             "external NED velocity reference v_ext (VN, VE per sample)")
        v = (np.ascontiguousarray(np.broadcast_to(np.asarray(v_ext, dtype=float),
                                                  (len(t), 2))) if hdamp else None)
        if self._state is None:
            if len(t) == 0:
                return np.empty((0, _OUT_COLS))
            rates = self.kind == "rates"
            self._state = self._init_state(t[0], gyro[0] if rates else None,
                                           accel[0] if rates else None)
            if h is not None:
                self._state[nk.S_HEXT_PREV] = h[0]
            if v is not None:
                self._state[nk.S_VEXT_PREV:nk.S_VEXT_PREV + 2] = v[0]
            t, gyro, accel = t[1:], gyro[1:], accel[1:]
            h = None if h is None else h[1:]
            v = None if v is None else v[1:]
        n = self._n
        parts = []
        if len(self._buf):
            # complete the attitude update begun in the previous chunk
            need = n - len(self._buf)
            head = np.column_stack([t[:need], gyro[:need], accel[:need],
                                    h[:need] if damped else np.full(min(need, len(t)), np.nan)])
            vhead = v[:need] if hdamp else np.full((min(need, len(t)), 2), np.nan)
            if len(t) < need:
                self._buf = np.vstack([self._buf, head])
                self._vbuf = np.vstack([self._vbuf, vhead])
                return np.empty((0, _OUT_COLS))
            b = np.vstack([self._buf, head])
            vb = np.vstack([self._vbuf, vhead])
            self._buf = np.empty((0, 8))
            self._vbuf = np.empty((0, 2))
            parts.append(self._run(np.ascontiguousarray(b[:, 0]), np.ascontiguousarray(b[:, 1:4]),
                                   np.ascontiguousarray(b[:, 4:7]),
                                   np.ascontiguousarray(b[:, 7]) if damped else None,
                                   np.ascontiguousarray(vb) if hdamp else None))
            t, gyro, accel = t[need:], gyro[need:], accel[need:]
            h = None if h is None else h[need:]
            v = None if v is None else v[need:]
        m = (len(t) // n) * n
        if m:
            parts.append(self._run(t[:m], gyro[:m], accel[:m], None if h is None else h[:m],
                                   None if v is None else v[:m]))
        if m < len(t):
            self._buf = np.column_stack([t[m:], gyro[m:], accel[m:],
                                         h[m:] if damped else np.full(len(t) - m, np.nan)])
            self._vbuf = v[m:].copy() if hdamp else np.full((len(t) - m, 2), np.nan)
        if not parts:
            return np.empty((0, _OUT_COLS))
        return parts[0] if len(parts) == 1 else np.vstack(parts)

    def _run(self, tt: np.ndarray, g: np.ndarray, a: np.ndarray, h: np.ndarray | None,
             v: np.ndarray | None = None) -> np.ndarray:
        """Run the kernel over whole attitude updates (contiguous arrays)."""
        n = self._n
        prev_t = self._state[nk.S_T]
        if not tt[0] > prev_t or np.any(tt[1:] <= tt[:-1]):
            k = int(np.argmax(np.r_[tt[0] <= prev_t, tt[1:] <= tt[:-1]]))
            raise InputError(f"time stamps must increase strictly: t = {tt[k]!r} follows "
                             f"{(prev_t if k == 0 else tt[k - 1])!r}")
        if self.kind == "rates":
            wr = g
            g, a = self._rates_to_increments(tt, g, a, prev_t)
        else:
            wr = _EMPTY3
        out = np.empty((len(tt) // n, _OUT_COLS))
        status = self._kernel(self._state, self._opts, self._params, tt, g, a, wr,
                              _EMPTY if h is None else h, _EMPTY2 if v is None else v,
                              self._coeffs, self._mat_inc,
                              self._mat_rate, *self._tab, out)
        if status < 0:
            k = -status - 1
            raise AlgorithmError(
                f"Euler-angle attitude algorithm failed at t = {tt[(k + 1) * n - 1]:.6f} s: "
                "pitch reached +-90 deg (gimbal lock); use attitude='quaternion' or 'rotvec'")
        return out

    def _rates_to_increments(self, t, w, f, t_prev):
        """Sub-interval increments of the rate polynomial of each attitude update."""
        n = self._n
        k = len(t) // n
        t_start = np.r_[t_prev, t[n - 1::n][:-1]]
        dt = (t[n - 1::n] - t_start) / n
        s = self._state
        w_prev = np.r_[s[None, nk.S_W_PREV:nk.S_W_PREV + 3], w[n - 1::n][:-1]]
        f_prev = np.r_[s[None, nk.S_F_PREV:nk.S_F_PREV + 3], f[n - 1::n][:-1]]
        s[nk.S_F_PREV:nk.S_F_PREV + 3] = f[-1]  # the kernel keeps S_W_PREV itself
        out = []
        for x, x0 in ((w, w_prev), (f, f_prev)):
            pts = np.concatenate([x0[:, None, :], x.reshape(k, n, 3)], axis=1)  # (k, n+1, 3)
            inc = np.einsum("mp,kpc->kmc", self._rate_to_inc, pts) * dt[:, None, None]
            out.append(np.ascontiguousarray(inc.reshape(-1, 3)))
        return out

    def process(self, imu: pd.DataFrame, h_ext: ArrayLike | None = None,
                v_ext: ArrayLike | pd.DataFrame | None = None) -> pd.DataFrame:
        """Process a chunk given as a DataFrame (increment or rate columns, index or column t).

        ``v_ext`` is an (m, 2) array of ``VN, VE`` per sample, or a DataFrame
        with columns ``VN, VE`` on its own time index (``t`` column or index),
        which is interpolated linearly to the sample times (see
        :func:`resample_reference`).
        """
        t, g, a = _imu_arrays(imu, self.kind)
        if isinstance(v_ext, pd.DataFrame):
            t_ref = (v_ext["t"].to_numpy(float) if "t" in v_ext.columns
                     else v_ext.index.to_numpy(float))
            v_ext = resample_reference(t, t_ref, v_ext[["VN", "VE"]].to_numpy(float))
        return trajectory_frame(self.process_arrays(t, g, a, h_ext, v_ext))


def resample_reference(t: ArrayLike, t_ref: ArrayLike, v_ref: ArrayLike,
                       method: str = "linear") -> np.ndarray:
    """An external velocity reference at the IMU sample times.

    Parameters
    ----------
    t
        IMU sample times (m,).
    t_ref, v_ref
        Reference times (k,), increasing, and values (k, 2) (``VN, VE``), e.g.
        GNSS or Doppler velocity at 1-10 Hz.
    method
        ``"linear"`` (interpolation between reference samples) or ``"hold"``
        (the last reference sample, zero-order hold).

    Returns
    -------
    ndarray (m, 2)
        NaN before the first reference sample (and, for ``"linear"``, after the
        last one), where the damped loop then runs open.
    """
    _choice("method", method, ("linear", "hold"))
    t = np.asarray(t, dtype=float).reshape(-1)
    t_ref = np.asarray(t_ref, dtype=float).reshape(-1)
    v_ref = np.asarray(v_ref, dtype=float).reshape(len(t_ref), -1)
    if len(t_ref) == 0:
        return np.full((len(t), v_ref.shape[1]), np.nan)
    if np.any(np.diff(t_ref) <= 0):
        raise ValueError("reference times t_ref must increase strictly")
    if method == "linear":
        out = np.column_stack([np.interp(t, t_ref, v_ref[:, c], left=np.nan, right=np.nan)
                               for c in range(v_ref.shape[1])])
    else:
        k = np.searchsorted(t_ref, t, side="right") - 1
        out = v_ref[np.clip(k, 0, None)].astype(float)
        out[k < 0] = np.nan
    return out


def _rate_integration_matrix(n: int) -> np.ndarray:
    """(n, n+1) matrix: integrals over unit sub-intervals of the Lagrange
    polynomial through n + 1 equally spaced unit-step samples."""
    m_rate = rate_poly_matrix_rates(n, 1.0)  # coefficients from samples
    j = np.arange(n + 1)
    lo = np.arange(n)[:, None]
    g = ((lo + 1.0) ** (j + 1) - lo ** (j + 1.0)) / (j + 1)
    return g @ m_rate


def _pva_array(pva) -> np.ndarray:
    if isinstance(pva, dict):
        missing = [c for c in PVA_COLUMNS if c not in pva]
        if missing:
            raise ValueError(f"initial state misses {', '.join(missing)}")
        arr = np.array([pva[c] for c in PVA_COLUMNS], dtype=float)
    elif isinstance(pva, pd.Series):
        arr = pva[PVA_COLUMNS].to_numpy(dtype=float)
    else:
        arr = np.asarray(pva, dtype=float).reshape(-1)
        if arr.shape != (9,):
            raise ValueError("initial state needs 9 values: " + ", ".join(PVA_COLUMNS))
    if not np.all(np.isfinite(arr)):
        raise ValueError("initial state has a non-finite value")
    if not -90 <= arr[0] <= 90 or not -90 <= arr[7] <= 90:
        raise ValueError("initial lat and pitch must be within [-90, 90] deg")
    return arr


def _imu_arrays(imu: pd.DataFrame, kind: str):
    """``(t, gyro, accel)`` of an IMU frame: one copy of each into contiguous arrays."""
    cols = (["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"] if kind == "increments"
            else ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    missing = [c for c in cols if c not in imu.columns]
    if missing:
        raise ValueError(f"IMU frame misses columns {', '.join(missing)} for {kind} input")
    t = imu["t"].to_numpy(float) if "t" in imu.columns else imu.index.to_numpy(float)
    x = np.empty((2, len(imu), 3))
    for j, c in enumerate(cols):
        x[j // 3, :, j % 3] = imu[c].to_numpy(float)
    return t, x[0], x[1]


#: Raw kernel column (``process_arrays`` rows) of each column of TRAJECTORY_COLUMNS,
#: and the frame columns that are angles converted to degrees.
_FRAME_SOURCE = np.array([1, 2, 3, 4, 5, 6, 11, 12, 13, 7, 8, 9, 10])
_FRAME_DEGREES = (0, 1, 6, 7, 8)
_BLOCK_ROWS = 4096            # rows transposed at a time (cache-sized)


def _frame_from_block(block: np.ndarray, t: np.ndarray) -> pd.DataFrame:
    """The trajectory DataFrame over ``block`` (13, n) without a copy: one float block,
    every column contiguous."""
    return pd.DataFrame(block.T, columns=TRAJECTORY_COLUMNS, index=pd.Index(t, name="t"),
                        copy=False)


def _fill_block(block: np.ndarray, out: np.ndarray) -> None:
    """``block[:, :]`` (13, m) = the raw rows ``out`` (m, 14) in frame columns and units."""
    for lo in range(0, len(out), _BLOCK_ROWS):       # transposed in cache-sized pieces
        block[:, lo:lo + _BLOCK_ROWS] = out[lo:lo + _BLOCK_ROWS].T[_FRAME_SOURCE]
    for i in _FRAME_DEGREES:
        np.degrees(block[i], out=block[i])
    h = block[8]
    np.mod(h, 360.0, out=h)
    h[h >= 360.0] = 0.0                  # -1e-15 % 360 rounds to 360.0 itself


def _raw_rows(out) -> np.ndarray:
    """Navigator rows as a float 2-D array (a flat empty array: no rows)."""
    out = np.asarray(out, dtype=float)
    return out if out.ndim == 2 else out.reshape(-1, _OUT_COLS)


def trajectory_frame(out: np.ndarray) -> pd.DataFrame:
    """Raw navigator rows to a trajectory DataFrame (degrees, heading in [0, 360)).

    The frame is built over one (13, n) array (no consolidation copy; each column
    contiguous)."""
    out = _raw_rows(out)
    block = np.empty((len(TRAJECTORY_COLUMNS), len(out)))
    _fill_block(block, out)
    return _frame_from_block(block, out[:, 0].copy())


def _heading_360(h: np.ndarray) -> np.ndarray:
    """Heading in [0, 360): ``-1e-15 % 360`` rounds to 360.0 itself."""
    h = np.mod(h, 360.0)
    return np.where(h >= 360.0, 0.0, h)


def navigate(imu: pd.DataFrame, pva: ArrayLike | dict, config: NavigatorConfig | None = None,
             kind: str | None = None, h_ext: ArrayLike | None = None,
             v_ext: ArrayLike | pd.DataFrame | None = None) -> pd.DataFrame:
    """Integrate a whole IMU record; the trajectory at every attitude update.

    ``kind`` is inferred from the columns when omitted. The first row is the
    initial time (and state ``pva``); it is included in the output. ``h_ext``
    and ``v_ext`` are the external height and horizontal velocity of the
    damped channels (see :meth:`Navigator.process`).

    The frame is built over one array holding the initial row and the
    navigator's rows (no concatenation or consolidation copies).
    """
    if kind is None:
        kind = "increments" if "dtheta_x" in imu.columns else "rates"
    nav = Navigator(pva, config, kind)
    t, g, a = _imu_arrays(imu, kind)
    if isinstance(v_ext, pd.DataFrame):
        t_ref = (v_ext["t"].to_numpy(float) if "t" in v_ext.columns
                 else v_ext.index.to_numpy(float))
        v_ext = resample_reference(t, t_ref, v_ext[["VN", "VE"]].to_numpy(float))
    rows = nav.process_arrays(t, g, a, h_ext, v_ext)
    t0 = imu["t"].iloc[0] if "t" in imu.columns else imu.index[0]
    return trajectory_with_initial(pva, t0, rows)


def trajectory_with_initial(pva, t0: float, rows: np.ndarray) -> pd.DataFrame:
    """``pd.concat([initial_row(pva, t0), trajectory_frame(rows)])`` built in one array."""
    rows = _raw_rows(rows)
    block = np.empty((len(TRAJECTORY_COLUMNS), len(rows) + 1))
    block[:, 0] = _initial_values(pva)
    _fill_block(block[:, 1:], rows)
    t = np.empty(len(rows) + 1)
    t[0] = float(t0)
    t[1:] = rows[:, 0]
    return _frame_from_block(block, t)


def prepend_initial(pva, t0: float, traj: pd.DataFrame) -> pd.DataFrame:
    """``pd.concat([initial_row(pva, t0), traj])`` for a trajectory frame ``traj`` with
    the columns of :data:`TRAJECTORY_COLUMNS`, built in one array."""
    if list(traj.columns) != TRAJECTORY_COLUMNS or traj.index.name != "t" or \
            any(d != np.float64 for d in traj.dtypes):
        return pd.concat([initial_row(pva, t0), traj])
    block = np.empty((len(TRAJECTORY_COLUMNS), len(traj) + 1))
    block[:, 0] = _initial_values(pva)
    for i, c in enumerate(TRAJECTORY_COLUMNS):
        block[i, 1:] = traj[c].to_numpy()
    t = np.empty(len(traj) + 1)
    t[0] = float(t0)
    t[1:] = traj.index.to_numpy(float)
    return _frame_from_block(block, t)


def _initial_values(pva) -> np.ndarray:
    """The initial state in the order of TRAJECTORY_COLUMNS (degrees, q_nb)."""
    arr = _pva_array(pva)
    q = rot.quat_from_rph(*np.radians(arr[6:9]))
    values = np.empty(len(TRAJECTORY_COLUMNS))
    values[:9] = arr
    values[8] = float(_heading_360(np.array(arr[8])))
    values[9:] = q
    return values


def initial_row(pva, t0: float) -> pd.DataFrame:
    """The initial state as a one-row trajectory frame."""
    return _frame_from_block(_initial_values(pva)[:, None].copy(), np.array([float(t0)]))
