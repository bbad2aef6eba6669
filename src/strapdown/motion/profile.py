"""Trajectory profiles built from segments, with exact ideal IMU output.

A :class:`Profile` is a vehicle trajectory given by a start state and a list
of segments (hold, accelerate, cruise, turn, climb, descend, roll, pitch,
waypoints, with coning, sculling or vibration superposed). Everything is
analytic except the geodetic position, which is integrated to round-off; the
ideal IMU output (rates or increments over sample intervals) follows by
inverse strapdown from the analytic kinematics, not from finite differences.
It has the interface of :class:`~strapdown.motion.analytic_motion.AnalyticMotion`
(it is a subclass): :meth:`~Profile.trajectory`, :meth:`~Profile.imu_rates`,
:meth:`~Profile.imu_increments`, :meth:`~Profile.pva`, ECEF/ECI truth, plus
:attr:`~Profile.duration`, :meth:`~Profile.sample_times`,
:meth:`~Profile.kinematics` and :attr:`~Profile.segment_times`.

The pieces of a profile, each in its own module:

- :mod:`strapdown.motion.segments`: :class:`~strapdown.motion.segments.Start`, the
  segment types (:class:`~strapdown.motion.segments.Hold`, ...,
  :class:`~strapdown.motion.segments.Waypoints`) and the superposed vibrations, with
  every key;
- :mod:`strapdown.motion.profile_config`: the TOML ``[trajectory]`` table and the
  segment schemas;
- :mod:`strapdown.motion.profile_builder`: segments to channel ramps and vibration
  events (limits checked, waypoint legs solved);
- :mod:`strapdown.motion.profile_model`: the kinematic model, its compilation to
  polynomial pieces and the Chebyshev position cells;
- :mod:`strapdown.motion.profile_benchmark`: the synthesis benchmark.

Ideal IMU (inverse strapdown)
-----------------------------
With ``w_ie_n = RATE [cos lat, 0, -sin lat]`` and the transport rate
``w_en_n = [VE/(R_N + h), -VN/(R_M + h), -VE tan(lat)/(R_N + h)]`` at the true
position (Groves 2nd ed., eq. 2.123, 5.44; Savage 2nd ed., sec. 4.1-4.4)::

    w_nb_b = [droll - dyaw sin(pitch),
              dpitch cos(roll) + dyaw sin(roll) cos(pitch),
              -dpitch sin(roll) + dyaw cos(roll) cos(pitch)]
    w_ib_b = w_nb_b + mat_bn (w_ie_n + w_en_n)
    f_b    = mat_bn (dv_n/dt + (2 w_ie_n + w_en_n) x v_n - g_n)

with ``g_n`` chosen by ``gravity=`` as in :mod:`strapdown.motion.analytic_motion`:
``"somigliana"`` (``[0, 0, normal_gravity(lat, h)]``, what a NED navigator
uses) or ``"j2"`` (J2 gravitation plus centrifugal, for ECI navigators).
Increments ``dtheta_k = int w_ib_b dt`` and ``dv_k = int f_b dt`` over
``(t_{k-1}, t_k]`` are computed by Gauss-Legendre quadrature of these analytic
integrands; sample intervals are split at piece boundaries (so every
quadrature sees a smooth integrand), and each piece gets the fewest nodes ``n``
(2-8, more sub-intervals beyond) with ``(n!)^4 / ((2n+1) ((2n)!)^3) (W h)^(2n)
<= 1e-19``, ``W`` the piece's bandwidth (rotation rates, polynomial
time-scale ``6 / piece length`` and vibration ``(2 + 2 sum A) W``) and ``h``
the longest sample interval. The same equations in ECEF form (the base
class's generic quadrature over the ECEF hooks) are available with
``method="quadrature"``.

Position: ``lat' = VN/(R_M + h)``, ``lon' = VE/((R_N + h) cos lat)``,
``h' = -VD`` are integrated on cells inside the pieces (at most 20 s, and
``10 / W``) by Chebyshev spectral integration (degree 24 at Chebyshev-Lobatto
points, Picard iteration on the radii, converged to 1e-17 rad); a cell whose
integrands' last Chebyshev coefficients exceed 5e-14 of the largest (plus the
noise ``4 eps W |t|`` of float64 times) is halved. The result agrees with an
independent DOP853 solution to ~1e-9 m, the resolution of a float64 latitude
(0.7 nm). Long pieces are split at 100 s and the heading is reduced to
(-pi, pi] at each piece so that trigonometric arguments stay small.

Errors (:class:`~strapdown.errors.InputError` with ``column`` like
``segments[3].radius``; :class:`~strapdown.config.ConfigError` from TOML) name
the segment and key, e.g. ``f.toml, line 22, key 'trajectory.segments[3].radius':
radius 50 m at speed 30 m/s needs a lateral acceleration of 18 m/s^2 (1.84 g)
above max_lateral_acceleration 9.807 m/s^2 (1 g); use a radius >= 91.7745 m``.

Public names: :class:`Profile`, :func:`load_profile`.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from .. import config as _config
from .. import earth
from ..config import ConfigError
from ..config.files import _line_of, key_lines, read_toml
from ..config.units import G0
from ..errors import InputError
from . import _profile_kernels as pk
from .analytic_motion import _GL_NODES, AnalyticMotion, _gravity_model, _m_v, _time
from .columns import INCREMENT_COLUMNS, RATE_COLUMNS, TRAJECTORY_COLUMNS
from .profile_builder import _Builder, _segment_dict
from .profile_config import (_COMMON, _MODIFIER_SCHEMAS, BANK_MODES, SEGMENT_SCHEMAS,
                             TRAJECTORY_SCHEMA, VEHICLES, _fail, _num, _SpecError)
from .profile_model import _GLW, _GLX, _compile, _integrate, _PositionError, _rules, pk_find
from .segments import SEGMENT_TYPES, Start

__all__ = ["Profile", "load_profile"]

_DEFAULT_LIMITS = {"aircraft": (2.0 * G0, G0, "coordinated"), "car": (G0, G0, "none")}


# ======================================================================================
# the profile
# ======================================================================================
_STATE_COLS = 18
_MEMO_MAX = 1 << 18


class Profile(AnalyticMotion):
    """A trajectory from a start state and segments, with exact ideal IMU output.

    See :mod:`strapdown.motion.profile_model` for the kinematic model,
    :mod:`strapdown.motion.segments` for the segment types and their keys, and the
    module docstring for the IMU equations and the accuracy.

    Parameters
    ----------
    start
        :class:`Start` (radians, SI).
    segments
        Segment objects (:class:`Hold`, :class:`Turn`, ...) or mappings with a
        ``type`` and the keys in SI units and radians.
    vehicle
        ``"aircraft"`` (coordinated bank, 2 g lateral limit) or ``"car"`` (no
        bank, 1 g lateral limit).
    bank
        ``"coordinated"`` (roll ``atan(u r / g0)`` in turns) or ``"none"``;
        default by ``vehicle``.
    max_lateral_acceleration, max_acceleration
        Limits [m/s^2] of ``u^2 / radius`` in turns and of the peak longitudinal
        and vertical acceleration; defaults by vehicle (car 1 g and 1 g,
        aircraft 2 g and 1 g).
    ground_altitude
        Lowest allowed altitude [m].
    transition
        Default ramp time [s] of turns, climbs and manoeuvres.

    Raises
    ------
    InputError
        With ``column`` naming the segment and key, e.g. ``segments[3].radius``.
    """

    def __init__(self, start: Start, segments: Sequence[Any], *, vehicle: str = "aircraft",
                 bank: str | None = None, max_lateral_acceleration: float | None = None,
                 max_acceleration: float | None = None, ground_altitude: float = 0.0,
                 transition: float = 2.0) -> None:
        try:
            self._setup(start, segments, vehicle, bank, max_lateral_acceleration,
                        max_acceleration, ground_altitude, transition)
        except _SpecError as exc:
            raise InputError(exc.message, column=exc.path) from None

    # ---- construction ---------------------------------------------------------------
    def _setup(self, start, segments, vehicle, bank, max_lat, max_acc, ground, transition):
        if vehicle not in VEHICLES:
            _fail("vehicle", f"vehicle must be one of {', '.join(VEHICLES)}, got {vehicle!r}")
        d_lat, d_acc, d_bank = _DEFAULT_LIMITS[vehicle]
        bank = d_bank if bank is None else bank
        if bank not in BANK_MODES:
            _fail("bank", f"bank must be one of {', '.join(BANK_MODES)}, got {bank!r}")
        opts = {"max_lateral_acceleration": max_lat, "max_acceleration": max_acc,
                "ground_altitude": ground, "transition": transition}
        max_lat = d_lat if max_lat is None else _num(opts, "max_lateral_acceleration",
                                                     positive=True)
        max_acc = d_acc if max_acc is None else _num(opts, "max_acceleration", positive=True)
        ground = _num(opts, "ground_altitude", required=True)
        transition = _num(opts, "transition", required=True, positive=True)
        if not isinstance(start, Start):
            _fail("start", f"expected a Start, got {type(start).__name__}")
        sd = dataclasses.asdict(start)
        for key in ("lat", "lon", "alt", "speed", "heading", "time"):
            _num(sd, key, required=True, prefix="start.")
        if abs(start.lat) > math.radians(89.0):
            _fail("start.lat", f"latitude {math.degrees(start.lat):g} deg beyond +-89 deg "
                               "(radians expected; use Start.from_deg for degrees)")
        if start.speed < 0:
            _fail("start.speed", f"speed must be >= 0, got {start.speed:g} m/s")
        if start.alt < ground - 1e-9:
            _fail("start.alt", f"altitude {start.alt:g} m is below ground_altitude {ground:g} m")
        from ..io.plausibility import ALT_RANGE
        if start.alt > ALT_RANGE[1]:     # the normal gravity and the Earth model end there
            _fail("start.alt", f"altitude {start.alt:g} m above {ALT_RANGE[1]:g} m; expected a "
                               "height near the Earth's surface")
        if isinstance(segments, (str, bytes, Mapping)) or not isinstance(segments, Sequence):
            _fail("segments", "expected a list of segments")
        if not segments:
            _fail("segments", "at least one segment is needed")
        self.start = start
        self.segments = tuple(segments)
        self.vehicle, self.bank = vehicle, bank
        self.max_lateral_acceleration, self.max_acceleration = max_lat, max_acc
        self.ground_altitude, self.transition = ground, transition
        opt = np.array([1.0 if bank == "coordinated" else 0.0, G0])
        b = _Builder(start, opt, max_lat, max_acc, ground, transition)
        for i, seg in enumerate(segments):
            try:
                b.add(i, _segment_dict(seg, i))
            except _SpecError as exc:
                if exc.path.startswith("segments["):
                    raise
                raise _SpecError(f"segments[{i}].{exc.path}", exc.message) from None
        model = _compile(start.time, b.t, start.speed, start.heading, b.ramps, b.events, opt)
        try:
            _integrate(model, start.lat, start.lon, start.alt)
        except _PositionError as exc:
            seg = next((sp for sp in b.spans if sp[3] <= exc.t <= sp[4]), b.spans[-1])
            _fail(f"segments[{seg[0]}]", f"{exc.message} (at t = {exc.t:.6g} s)")
        self._model = model
        self._spans = b.spans
        self._legs = b.legs
        self.t_start = float(start.time)
        self.t_end = float(b.t)
        self._memo: tuple | None = None

    @classmethod
    def from_config(cls, table: Mapping[str, Any], source: str | None = None, *,
                    prefix: str = "trajectory") -> "Profile":
        """Build from a ``[trajectory]`` table (parsed TOML, quantities with units).

        Parameters
        ----------
        table
            The contents of the ``[trajectory]`` table: see
            :data:`TRAJECTORY_SCHEMA`, :data:`SEGMENT_SCHEMAS` and the module docstring.
        source
            File name for messages.
        prefix
            Dotted key of ``table`` in the configuration (for messages).

        Raises
        ------
        ConfigError
            Naming the key, e.g. ``trajectory.segments[3].radius``.
        """
        cfg = _config.validate(table, TRAJECTORY_SCHEMA, source, prefix=prefix)
        segs = []
        for i, raw in enumerate(cfg["segments"]):
            p = f"{prefix}.segments[{i}]"
            if not isinstance(raw, Mapping):
                raise ConfigError(f"expected a table, got {raw!r}", file=source, key=p)
            if "type" not in raw:
                raise ConfigError(f"missing required key 'type' (one of "
                                  f"{', '.join(SEGMENT_TYPES)})", file=source, key=f"{p}.type")
            _config.validate({"type": raw["type"]}, {"type": _COMMON["type"]}, source, prefix=p)
            seg = _config.validate(raw, SEGMENT_SCHEMAS[raw["type"]], source, prefix=p)
            for name, schema in _MODIFIER_SCHEMAS.items():
                if seg.get(name) is not None:
                    seg[name] = _config.validate(seg[name], schema, source, prefix=f"{p}.{name}")
            segs.append(seg)
        obj = cls.__new__(cls)
        try:
            obj._setup(Start(**cfg["start"]), segs, cfg["vehicle"], cfg["bank"],
                       cfg["max_lateral_acceleration"], cfg["max_acceleration"],
                       cfg["ground_altitude"], cfg["transition"])
        except _SpecError as exc:
            raise ConfigError(exc.message, file=source, key=f"{prefix}.{exc.path}") from None
        return obj

    # ---- time span ------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Length of the profile [s]."""
        return self.t_end - self.t_start

    def sample_times(self, rate: float) -> NDArray:
        """Uniform times ``t_start + k / rate`` [s] from the start up to the end (inclusive
        when the duration is a whole number of samples)."""
        rate = float(rate)
        if not (math.isfinite(rate) and rate > 0):
            raise InputError(f"rate must be > 0, got {rate!r}", column="rate")
        n = int(math.floor(self.duration * rate * (1.0 + 1e-13) + 1e-9))
        return self.t_start + np.arange(n + 1) / rate

    @property
    def segment_times(self) -> pd.DataFrame:
        """Start and end time [s] of every segment (index: segment number)."""
        return pd.DataFrame([{"type": s[1], "label": s[2], "t_start": s[3], "t_end": s[4]}
                             for s in self._spans],
                            index=pd.Index([s[0] for s in self._spans], name="segment"))

    @property
    def waypoint_times(self) -> pd.DataFrame:
        """Time [s] at which each waypoint is passed, with the waypoint (``lat, lon``
        [deg], ``alt`` [m]); columns ``segment, point, t, lat, lon, alt``."""
        return pd.DataFrame([{"segment": g[0], "point": g[1], "t": g[2],
                              "lat": math.degrees(g[3]), "lon": math.degrees(g[4]),
                              "alt": g[5]} for g in self._legs],
                            columns=["segment", "point", "t", "lat", "lon", "alt"])

    @property
    def n_pieces(self) -> int:
        """Number of polynomial pieces."""
        return len(self._model.pt) - 1

    @property
    def n_cells(self) -> int:
        """Number of position-integration cells."""
        return len(self._model.ct) - 1

    @classmethod
    def from_deg(cls, *args, **kwargs):
        """Not available: give the start with :meth:`Start.from_deg` and segment angles
        in radians (or use :meth:`from_config` with units)."""
        raise TypeError("Profile has no from_deg; use Start.from_deg and math.radians for "
                        "segment angles, or Profile.from_config with units")

    def initial_state(self, t0: float | None = None) -> dict[str, float]:
        """Position, velocity and attitude at ``t0`` (default: the profile's start), as
        :meth:`AnalyticMotion.initial_state`."""
        return super().initial_state(self.t_start if t0 is None else t0)

    def pva(self, t0: float | None = None) -> dict[str, float]:
        """Alias of :meth:`initial_state`."""
        return self.initial_state(t0)

    def init_arg(self, t0: float | None = None) -> str:
        """:meth:`initial_state` as the ``--init`` argument of ``strapdown navigate``."""
        return super().init_arg(self.t_start if t0 is None else t0)

    def _check_span(self, t: NDArray) -> None:
        if t.size and (t.min() < self.t_start - 1e-9 or t.max() > self.t_end + 1e-9):
            raise InputError(f"times must lie in the profile's span [{self.t_start:g}, "
                             f"{self.t_end:g}] s, got [{t.min():g}, {t.max():g}]", column="t")

    # ---- state ----------------------------------------------------------------------
    def _state(self, t: NDArray) -> NDArray:
        memo = self._memo
        if memo is not None and memo[0].shape == t.shape and np.array_equal(memo[0], t):
            return memo[1]
        self._check_span(t)
        out = np.empty((t.size, _STATE_COLS))
        pk.state(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                 *self._model.cells)
        # the ECEF hooks are called in turn on the same nodes: keep the last (small) one
        self._memo = (t.copy(), out) if t.size <= _MEMO_MAX else None
        return out

    def kinematics(self, t: ArrayLike) -> pd.DataFrame:
        """Analytic truth at ``t`` in SI units and radians (for checks and plots).

        Columns: ``lat, lon`` [rad], ``alt`` [m], ``VN, VE, VD`` [m/s], ``AN, AE, AD``
        (``dv_n/dt``, m/s^2), ``roll, pitch, yaw`` [rad; yaw continuous, not wrapped],
        ``w_nb_x, w_nb_y, w_nb_z`` (body rate relative to NED, rad/s), ``speed``
        (horizontal, m/s), ``turn_rate`` (``dpsi/dt`` of the track, rad/s),
        ``climb_rate`` (m/s, up; without vibration).
        """
        t = _time(t)
        st = self._state(t).copy()
        st[:, 11] += self._model.psi_off[pk_find(self._model.pt, t)]
        cols = ["lat", "lon", "alt", "VN", "VE", "VD", "AN", "AE", "AD", "roll", "pitch", "yaw",
                "w_nb_x", "w_nb_y", "w_nb_z", "speed", "turn_rate", "climb_rate"]
        return pd.DataFrame(st, index=pd.Index(t, name="t"), columns=cols)

    # ---- AnalyticMotion hooks (ECEF form) ----------------------------------------------
    @property
    def _bandwidth(self) -> float:
        return float(self._model.bw.max())

    def _mat_nb(self, st: NDArray) -> NDArray:
        return _euler_mat(st[:, 9], st[:, 10], st[:, 11])

    def _pos_e(self, t):
        st = self._state(t)
        return earth.lla_to_ecef(st[:, 0], st[:, 1], st[:, 2])

    def _vel_e(self, t):
        st = self._state(t)
        return _m_v(earth.mat_en(st[:, 0], st[:, 1]), st[:, 3:6])

    def _acc_e(self, t):
        # a_e = mat_en (dv_n/dt + w_en_n x v_n)
        st = self._state(t)
        w_en = earth.transport_rate_n(st[:, 0], st[:, 2], st[:, 3], st[:, 4])
        return _m_v(earth.mat_en(st[:, 0], st[:, 1]), st[:, 6:9] + np.cross(w_en, st[:, 3:6]))

    def _mat_eb(self, t):
        st = self._state(t)
        return earth.mat_en(st[:, 0], st[:, 1]) @ self._mat_nb(st)

    def _w_eb_b(self, t):
        # w_eb_b = w_nb_b + mat_bn w_en_n
        st = self._state(t)
        w_en = earth.transport_rate_n(st[:, 0], st[:, 2], st[:, 3], st[:, 4])
        return st[:, 12:15] + np.einsum("nji,nj->ni", self._mat_nb(st), w_en)

    def _nav_array(self, t: NDArray) -> NDArray:
        """Navigation truth, shape (13, n): one row per :data:`TRAJECTORY_COLUMNS`."""
        self._check_span(t)
        out = np.empty((pk.NAV_COLS, t.size))
        pk.navigation(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                      *self._model.cells)
        return out

    def _nav(self, t):
        return dict(zip(TRAJECTORY_COLUMNS, self._nav_array(t)))

    def trajectory(self, t: ArrayLike) -> pd.DataFrame:
        """True navigation state at ``t`` (see :meth:`AnalyticMotion.trajectory`): the
        integrated geodetic position, ``v_n`` and the attitude of the model, from one
        numba kernel writing straight into the frame's columns."""
        t = _time(t)
        return pd.DataFrame(self._nav_array(t).T, index=pd.Index(t, name="t"),
                            columns=TRAJECTORY_COLUMNS, copy=False)

    # ---- sensors (NED form, numba) ------------------------------------------------------
    def _rates_array(self, t: NDArray, gravity: str) -> NDArray:
        """``w_ib_b`` and ``f_b`` at ``t``, shape (n, 6)."""
        self._check_span(t)
        out = np.empty((t.size, 6))
        pk.rates(np.ascontiguousarray(t, dtype=float), out, *self._model.arrays,
                 *self._model.cells, _GRAV[gravity])
        return out

    def _rates(self, t: NDArray, gravity: str) -> tuple[NDArray, NDArray]:
        out = self._rates_array(t, gravity)
        return out[:, :3], out[:, 3:]

    def imu_rates(self, t: ArrayLike, gravity: str = "somigliana") -> pd.DataFrame:
        """Ideal IMU rate samples at ``t`` (see :meth:`AnalyticMotion.imu_rates`), from one
        numba kernel writing straight into the frame."""
        t = _time(t)
        out = self._rates_array(t, _gravity_model(gravity))
        return pd.DataFrame(out, index=pd.Index(t, name="t"), columns=RATE_COLUMNS, copy=False)

    def imu_increments(self, t: ArrayLike, gravity: str = "somigliana", *,
                       method: str = "auto", nodes: int = _GL_NODES) -> pd.DataFrame:
        """Exact ideal IMU increments over ``(t_{k-1}, t_k]``.

        ``dtheta_k = int w_ib_b dt``, ``dv_k = int f_b dt`` of the NED-form
        integrands (module docstring) by Gauss-Legendre quadrature, the sample
        intervals split at the pieces' boundaries and the nodes per piece chosen
        from its bandwidth (at most ``nodes`` per sub-interval). Parallel numba
        kernel writing straight into the output frame.

        Parameters
        ----------
        t
            Strictly increasing times [s] inside the profile's span.
        gravity
            ``"somigliana"`` (NED navigators) or ``"j2"`` (ECI navigators).
        method
            ``"auto"`` (this fast path) or ``"quadrature"`` (the base class's generic
            ECEF-form quadrature with ``nodes`` per sub-interval; slow, for checks).
        nodes
            Maximum (``"auto"``) or fixed (``"quadrature"``) nodes per sub-interval.

        Returns
        -------
        DataFrame indexed by ``t`` with ``dtheta_x, dtheta_y, dtheta_z`` [rad] and
        ``dv_x, dv_y, dv_z`` [m/s]; the first row is zero.
        """
        if method == "quadrature":
            t = _time(t, increasing=True)
            self._check_span(t)
            return super().imu_increments(t, gravity, method=method, nodes=nodes)
        if method != "auto":
            raise InputError(f"method must be 'auto' or 'quadrature', got {method!r}",
                             column="method")
        gravity = _gravity_model(gravity)
        t = _time(t)
        h_min, h_max = pk.step_range(t)        # one pass, no temporary
        if not h_min > 0.0:
            raise InputError("time must be strictly increasing", column="t")
        self._check_span(t)
        out = self._increments_array(t, gravity, int(nodes), h_max)
        return pd.DataFrame(out, index=pd.Index(t, name="t", copy=False),
                            columns=INCREMENT_COLUMNS, copy=False)

    def _increments_array(self, t: NDArray, gravity: str, nodes: int, h: float) -> NDArray:
        """Increments at the strictly increasing ``t`` of longest step ``h``, (n, 6)."""
        out = np.empty((t.size, 6))
        if t.size < 2:
            out[:] = 0.0
            return out
        rn, rm = _rules(self._model.bw, h, nodes)
        pk.increments(t, out, *self._model.arrays, *self._model.cells, rn, rm, _GLX, _GLW,
                      _GRAV[gravity])
        return out


_GRAV = {"somigliana": pk.GRAV_SOMIGLIANA, "j2": pk.GRAV_J2}


def _euler_mat(roll: NDArray, pitch: NDArray, yaw: NDArray) -> NDArray:
    """``Rz(yaw) Ry(pitch) Rx(roll)``, shape (n, 3, 3)."""
    sf, cf = np.sin(roll), np.cos(roll)
    st, ct = np.sin(pitch), np.cos(pitch)
    sy, cy = np.sin(yaw), np.cos(yaw)
    m = np.empty(roll.shape + (3, 3))
    m[:, 0, 0], m[:, 0, 1], m[:, 0, 2] = ct * cy, -cf * sy + sf * st * cy, sf * sy + cf * st * cy
    m[:, 1, 0], m[:, 1, 1], m[:, 1, 2] = ct * sy, cf * cy + sf * st * sy, -sf * cy + cf * st * sy
    m[:, 2, 0], m[:, 2, 1], m[:, 2, 2] = -st, sf * ct, cf * ct
    return m


def load_profile(path: str | Path, table: str = "trajectory") -> Profile:
    """Read a TOML file and build the :class:`Profile` of its ``[trajectory]`` table.

    Errors are :class:`~strapdown.config.ConfigError` naming the file, the line of
    the key where it can be found, and the dotted key.
    """
    name = str(path)
    # missing, unreadable, not UTF-8, invalid TOML (with its line): names the file
    data, text = read_toml(path)
    if not isinstance(data.get(table), Mapping):
        raise ConfigError(f"no [{table}] table", file=name, key=table)
    try:
        return Profile.from_config(data[table], name, prefix=table)
    except ConfigError as exc:
        if exc.row is None and exc.key:
            raise ConfigError(exc.message, file=exc.file, key=exc.key,
                              row=_line_of(exc.key, key_lines(text))) from None
        raise

