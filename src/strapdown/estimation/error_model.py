"""Phi-angle INS error model in the NED frame (linearized error dynamics).

Error-state definitions (all errors are *estimated minus true*):

``dr_n`` [m]
    Position error resolved in NED at the true point:
    ``dr_N = (lat_est - lat)(R_M + h)``, ``dr_E = (lon_est - lon)(R_N + h) cos lat``,
    ``dr_D = -(h_est - h)``.
``dv_n`` [m/s]
    ``v_n_est - v_n``.
``phi`` [rad]
    Attitude error: the small rotation, resolved in NED, with

    ``C_nb_est = (I - [phi x]) C_nb_true``  (equivalently ``C_nb_true = R(phi) C_nb_est``),

    i.e. ``phi`` is the rotation that takes the computed NED frame onto the
    true one (the phi angle of Titterton & Weston 2nd ed., sec. 12.2, and of
    Savage, *Strapdown Analytics* 2nd ed., ch. 12). This is the *negative* of
    Groves' attitude error ``delta psi_nb^n`` (Groves 2nd ed., sec. 14.2:
    ``C_est ~ (I + [dpsi x]) C``).
sensor errors
    Measured minus true: ``w_ib_b_meas = (I + diag(s_g)) w_ib_b + b_g``,
    ``f_b_meas = (I + diag(s_a)) f_b + b_a`` (white noise added on top).

Continuous error dynamics (first order; derived from the NED mechanization,
Titterton & Weston 2nd ed. ch. 12, Groves eq. 14.64-14.71 with the sign of
``phi`` reversed), with ``C = C_nb``, ``f_n = C f_b``,
``w_in = w_ie + w_en`` and ``dlat = dr_N/(R_M+h)``, ``dh = -dr_D``:

- position (curvilinear rates ``lat' = v_N/(R_M+h)``, ``lon' = v_E/((R_N+h) cos lat)``,
  ``h' = -v_D``, differentiated with the metric factors):

  ``dr_N' = dv_N - v_D dr_N/(R_M+h) + v_N dr_D/(R_M+h)``

  ``dr_E' = dv_E + v_E tan(lat) dr_N/(R_M+h) + v_E dr_D/(R_N+h)
  - (v_D/(R_N+h) + v_N tan(lat)/(R_M+h)) dr_E``

  ``dr_D' = dv_D``

- velocity: ``dv' = f_n x phi + C db_f - (2 w_ie + w_en) x dv - (2 dw_ie + dw_en) x v + dg``
  where ``db_f = b_a + diag(f_b) s_a``, ``dg = [dg/dlat dlat, 0, dg/dh dh]`` from the
  navigator's normal gravity (the vertical gradient ``~ -2 g / R`` makes the free
  vertical channel unstable, ``dr_D'' = (2 g/R) dr_D``);
- attitude: ``phi' = -w_in x phi + dw_in - C db_w``, ``db_w = b_g + diag(w_ib_b) s_g``;
- sensor states: random constant (``x' = 0``), random walk (``x' = w``) or
  first-order Gauss-Markov (``x' = -x / tau + w``); scale factors random constants
  (optionally with a random-walk driver).

``dw_ie = [-Omega sin(lat), 0, -Omega cos(lat)] dlat`` and ``dw_en`` the
differential of the transport rate ``[v_E/(R_N+h), -v_N/(R_M+h), -v_E tan(lat)/(R_N+h)]``
with respect to ``dlat, dh, dv`` (the latitude derivative of the radii of
curvature, of relative size ``e^2``, is neglected).

Noise input ``w = [w_g (3), w_a (3), w_bg (3), w_ba (3) (, w_sg (3), w_sa (3))]``,
``x' = F x + G w``, ``E[w w^T] = Qc delta(t)``; ``phi`` is driven by ``-C w_g``
(angle random walk), ``dv`` by ``C w_a`` (velocity random walk).

Optional states (random constants, appended after the 15/21): sensor-axis
misalignment (off-diagonal couplings ``M_g``, ``M_a``, 6 each:
``phi' -= C M_g w_ib_b``, ``dv' += C M_a f_b``), the GNSS lever-arm error (3) and
the GNSS latency error (1), which enter the measurements only
(:meth:`ErrorModel.H_position`, :meth:`ErrorModel.H_velocity`).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any, Mapping

import numpy as np
import pandas as pd
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from .. import earth
from .. import rotation as rot
from ._pipeline_kernels import _compensate_nb
from ._propagation_kernels import _fill_F_nb

__all__ = ["ErrorModel", "ErrorModelNoise", "BIAS_MODELS", "nav_state_error"]

BIAS_MODELS = ("constant", "random_walk", "gauss_markov")
_INC_GYRO = ["dtheta_x", "dtheta_y", "dtheta_z"]
_INC_ACC = ["dv_x", "dv_y", "dv_z"]


def _skew(v: ArrayLike) -> NDArray:
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class ErrorModelNoise:
    """White-noise spectral densities (square roots of the PSDs), SI units.

    Parameters
    ----------
    arw
        Gyro angle random walk [rad/sqrt(s)] (white rate noise density).
    vrw
        Accelerometer velocity random walk [m/s/sqrt(s)].
    gyro_bias
        ``random_walk``: rate random walk density [rad/s/sqrt(s)];
        ``gauss_markov``: steady-state standard deviation [rad/s] (the driving
        PSD is ``2 sigma^2 / tau``); ignored for ``constant``.
    accel_bias
        As ``gyro_bias`` for the accelerometers [m/s^2/sqrt(s)] or [m/s^2].
    gyro_scale, accel_scale
        Random-walk densities of the scale factors [1/sqrt(s)] (default 0:
        random constants).
    """

    arw: float = 0.0
    vrw: float = 0.0
    gyro_bias: float = 0.0
    accel_bias: float = 0.0
    gyro_scale: float = 0.0
    accel_scale: float = 0.0

    @classmethod
    def coerce(cls, noise: ErrorModelNoise | Mapping[str, float] | None) -> ErrorModelNoise:
        if noise is None:
            return cls()
        if isinstance(noise, cls):
            return noise
        known = {f.name for f in fields(cls)}
        bad = set(noise) - known
        if bad:
            raise ValueError(f"unknown noise keys {sorted(bad)}; expected {sorted(known)}")
        return cls(**{k: float(v) for k, v in noise.items()})


def _nav_parts(nav_state: Any) -> tuple[float, float, float, NDArray, NDArray]:
    """``lat, lon, h, v_n, C_nb`` from a navigator-layout array or a mapping.

    Arrays use the navigator layout (state vector or output row): index 0 time,
    1-3 ``lat, lon`` [rad], ``alt``, 4-6 ``v_n``, 7-10 ``q_nb``. Mappings have
    ``lat, lon`` [rad], ``alt``, ``v_n`` (3) and ``q_nb`` (4) or ``mat_nb`` (3, 3).
    """
    if isinstance(nav_state, Mapping):
        lat, lon, h = (float(nav_state[k]) for k in ("lat", "lon", "alt"))
        v = np.asarray(nav_state["v_n"], dtype=float).reshape(3)
        if "mat_nb" in nav_state:
            c = np.asarray(nav_state["mat_nb"], dtype=float).reshape(3, 3)
        else:
            c = rot.mat_from_quat(np.asarray(nav_state["q_nb"], dtype=float))
        return lat, lon, h, v, c
    s = np.asarray(nav_state, dtype=float).reshape(-1)
    if s.size < 11:
        raise ValueError("nav_state array needs the navigator layout "
                         "[t, lat, lon, alt, VN, VE, VD, q_w, q_x, q_y, q_z, ...]")
    return (float(s[1]), float(s[2]), float(s[3]), s[4:7].copy(),
            rot.mat_from_quat(rot.quat_normalize(s[7:11])))


class ErrorModel:
    """Linear phi-angle error model of a NED strapdown navigator.

    Parameters
    ----------
    states
        15 (position, velocity, attitude, gyro bias, accel bias) or 21 (plus
        gyro and accelerometer scale factors).
    gyro_bias, accel_bias
        ``"random_walk"`` (default), ``"constant"`` or ``"gauss_markov"``.
    tau
        Gauss-Markov correlation time [s] for both biases; ``gyro_tau`` /
        ``accel_tau`` override it per sensor.
    noise
        :class:`ErrorModelNoise` or a mapping of its fields.
    dt_cov
        Default covariance-propagation interval [s] of :meth:`transition`.
    misalignment
        12 more states (random constants): the off-diagonal couplings ``m_ab``
        (``a != b``, order ``xy, xz, yx, yz, zx, zy``) of the gyro and then of
        the accelerometer triad, ``w_meas = (I + diag(s_g) + M_g) w + b_g``
        (sensor-axis misalignment / cross-coupling; the thesis's angles
        ``alpha_i, beta_i`` to first order). ``phi' -= C M_g w``, ``dv' += C M_a f``.
    lever_arm
        3 more states: the error of the GNSS lever arm used [m] (body axes).
    latency
        1 more state: the error of the GNSS time-tag latency used [s] (the fix
        at ``t`` is the antenna's state at ``t - tau``).

    Attributes
    ----------
    n : int
        Number of states.
    index : dict[str, slice]
        State blocks: ``pos, vel, att, gyro_bias, accel_bias`` (and
        ``gyro_scale, accel_scale`` for 21 states), then the optional
        ``gyro_misalignment, accel_misalignment`` (6 each), ``lever_arm`` (3),
        ``latency`` (1).
    ncore : int
        15 or 21 (the states before the optional blocks).
    noise_index : dict[str, slice]
        Blocks of the white-noise vector ``w`` of :meth:`G` / :meth:`Qc`.
    """

    def __init__(self, states: int = 15, gyro_bias: str = "random_walk",
                 accel_bias: str = "random_walk", tau: float | None = None, *,
                 gyro_tau: float | None = None, accel_tau: float | None = None,
                 noise: ErrorModelNoise | Mapping[str, float] | None = None,
                 dt_cov: float = 1.0, misalignment: bool = False, lever_arm: bool = False,
                 latency: bool = False) -> None:
        if states not in (15, 21):
            raise ValueError(f"states must be 15 or 21, got {states!r}")
        for name, val in (("gyro_bias", gyro_bias), ("accel_bias", accel_bias)):
            if val not in BIAS_MODELS:
                raise ValueError(f"{name} must be one of {BIAS_MODELS}, got {val!r}")
        self.states = states
        self.misalignment, self.lever_arm, self.latency = (bool(misalignment), bool(lever_arm),
                                                           bool(latency))
        self.gyro_bias = gyro_bias
        self.accel_bias = accel_bias
        self.gyro_tau = gyro_tau if gyro_tau is not None else tau
        self.accel_tau = accel_tau if accel_tau is not None else tau
        for model, t, name in ((gyro_bias, self.gyro_tau, "gyro"),
                               (accel_bias, self.accel_tau, "accel")):
            if model == "gauss_markov" and not (t is not None and t > 0):
                raise ValueError(f"gauss_markov {name} bias needs tau > 0")
        self.noise = ErrorModelNoise.coerce(noise)
        if not dt_cov > 0:
            raise ValueError("dt_cov must be > 0")
        self.dt_cov = float(dt_cov)
        names = ["pos", "vel", "att", "gyro_bias", "accel_bias"]
        wnames = ["gyro", "accel", "gyro_bias", "accel_bias"]
        if states == 21:
            names += ["gyro_scale", "accel_scale"]
            wnames += ["gyro_scale", "accel_scale"]
        self.index = {k: slice(3 * i, 3 * i + 3) for i, k in enumerate(names)}
        self.noise_index = {k: slice(3 * i, 3 * i + 3) for i, k in enumerate(wnames)}
        self.ncore = 3 * len(names)
        k = self.ncore
        for name, size, on in (("gyro_misalignment", 6, misalignment),
                               ("accel_misalignment", 6, misalignment),
                               ("lever_arm", 3, lever_arm), ("latency", 1, latency)):
            if on:
                self.index[name] = slice(k, k + size)
                k += size
        self.n = k
        self.n_noise = 3 * len(wnames)
        self.i_mis = self.ncore if misalignment else -1

    # -- continuous model ---------------------------------------------------------
    def F(self, nav_state: Any, f_b: ArrayLike, w_ib_b: ArrayLike) -> NDArray:
        """Continuous system matrix ``F`` (n, n) at a navigation solution.

        Parameters
        ----------
        nav_state
            Navigator-layout array (``[t, lat, lon, alt, v_n, q_nb, ...]``, rad) or
            mapping (see module docs).
        f_b, w_ib_b
            Specific force [m/s^2] and angular rate [rad/s] in body axes (the
            compensated sensor output over the interval, e.g. ``dv / dt``).
        """
        lat, lon, h, v, c = _nav_parts(nav_state)
        row = np.r_[0.0, lat, lon, h, v, rot.quat_from_mat(c)]
        F = np.empty((self.n, self.n))
        # one implementation of the equations (module notes), shared with the
        # integration's covariance kernel
        _fill_F_nb(F, row, np.ascontiguousarray(f_b, dtype=float).reshape(3),
                   np.ascontiguousarray(w_ib_b, dtype=float).reshape(3), self.ncore, self.i_mis,
                   self.gyro_tau if self.gyro_bias == "gauss_markov" else 0.0,
                   self.accel_tau if self.accel_bias == "gauss_markov" else 0.0)
        return F

    def G(self, nav_state: Any, f_b: ArrayLike | None = None,
          w_ib_b: ArrayLike | None = None) -> NDArray:
        """Noise input matrix ``G`` (n, n_noise); ``f_b``, ``w_ib_b`` are unused."""
        c = _nav_parts(nav_state)[4]
        G = np.zeros((self.n, self.n_noise))
        wi = self.noise_index
        G[self.index["att"], wi["gyro"]] = -c
        G[self.index["vel"], wi["accel"]] = c
        G[self.index["gyro_bias"], wi["gyro_bias"]] = np.eye(3)
        G[self.index["accel_bias"], wi["accel_bias"]] = np.eye(3)
        if self.states == 21:
            G[self.index["gyro_scale"], wi["gyro_scale"]] = np.eye(3)
            G[self.index["accel_scale"], wi["accel_scale"]] = np.eye(3)
        return G

    def Qc(self) -> NDArray:
        """Diagonal white-noise PSD matrix ``Qc`` (n_noise, n_noise) from :attr:`noise`."""
        nz = self.noise

        def bias_psd(model, value, tau):
            if model == "constant":
                return 0.0
            if model == "random_walk":
                return value ** 2
            return 2.0 * value ** 2 / tau

        q = [nz.arw ** 2, nz.vrw ** 2,
             bias_psd(self.gyro_bias, nz.gyro_bias, self.gyro_tau),
             bias_psd(self.accel_bias, nz.accel_bias, self.accel_tau)]
        if self.states == 21:
            q += [nz.gyro_scale ** 2, nz.accel_scale ** 2]
        return np.diag(np.repeat(q, 3))

    # -- discretization --------------------------------------------------------------
    @staticmethod
    def discretize(F: ArrayLike, G: ArrayLike, Qc: ArrayLike, dt: float,
                   method: str = "van_loan") -> tuple[NDArray, NDArray]:
        """Discrete transition ``Phi`` and process noise ``Qd`` over ``dt`` (F held constant).

        ``"van_loan"`` (C. F. Van Loan, IEEE TAC 23(3), 1978): with
        ``M = [[-F, G Qc G^T], [0, F^T]] dt``, ``expm(M) = [[., B12], [0, B22]]``,
        ``Phi = B22^T`` and ``Qd = Phi B12`` (exact for constant F).
        ``"series"``: ``Phi = I + F dt + (F dt)^2 / 2`` and
        ``Qd = (Phi G Qc G^T Phi^T + G Qc G^T) dt / 2`` (truncated power series and
        trapezoidal noise integral; cheap, good while ``|F| dt << 1``: it misses
        the ``O(dt^3)`` terms, e.g. position variance ``q dt^3 / 3`` becomes ``q dt^3 / 2``).
        """
        F = np.asarray(F, dtype=float)
        G = np.asarray(G, dtype=float)
        Qc = np.asarray(Qc, dtype=float)
        n = F.shape[0]
        gqg = G @ Qc @ G.T
        gqg = 0.5 * (gqg + gqg.T)
        if method == "van_loan":
            m = np.zeros((2 * n, 2 * n))
            m[:n, :n] = -F
            m[:n, n:] = gqg
            m[n:, n:] = F.T
            b = scipy.linalg.expm(m * dt)
            phi = b[n:, n:].T
            qd = phi @ b[:n, n:]
        elif method == "series":
            fd = F * dt
            phi = np.eye(n) + fd + 0.5 * fd @ fd
            qd = 0.5 * (phi @ gqg @ phi.T + gqg) * dt
        else:
            raise ValueError(f"method must be 'van_loan' or 'series', got {method!r}")
        return phi, 0.5 * (qd + qd.T)

    def transition(self, nav_state: Any, f_b: ArrayLike, w_ib_b: ArrayLike,
                   dt: float | None = None, method: str = "van_loan"
                   ) -> tuple[NDArray, NDArray]:
        """``(Phi, Qd)`` over ``dt`` (default :attr:`dt_cov`) at a navigation solution."""
        dt = self.dt_cov if dt is None else float(dt)
        return self.discretize(self.F(nav_state, f_b, w_ib_b), self.G(nav_state),
                               self.Qc(), dt, method)

    # -- measurements --------------------------------------------------------------
    def H_position(self, lever_arm: ArrayLike, C_nb: ArrayLike,
                   v_n: ArrayLike | None = None) -> NDArray:
        """Measurement matrix (3, n) of a GNSS position difference in metres NED.

        ``z = p_ant_ins - p_gnss`` resolved in NED [m], with the INS-predicted
        antenna position ``p_imu + C_nb_est l_b`` (``l_b`` the lever arm in body
        axes). With ``C_nb_est = (I - [phi x]) C_nb``:
        ``z = dr_n + [(C_nb l_b) x] phi + noise``. Optional states: lever-arm
        error ``dl`` enters as ``C_nb dl``; with the INS antenna position taken
        at ``t - tau_used`` (latency), its error ``dtau`` enters as ``-v_n dtau``
        (``v_n`` needed then).
        """
        c = np.asarray(C_nb, dtype=float).reshape(3, 3)
        lb = np.asarray(lever_arm, dtype=float).reshape(3)
        H = np.zeros((3, self.n))
        H[:, self.index["pos"]] = np.eye(3)
        H[:, self.index["att"]] = _skew(c @ lb)
        if self.lever_arm:
            H[:, self.index["lever_arm"]] = c
        if self.latency:
            if v_n is None:
                raise ValueError("H_position with a latency state needs v_n")
            H[:, self.index["latency"]] = -np.asarray(v_n, dtype=float).reshape(3, 1)
        return H

    def H_velocity(self, lever_arm: ArrayLike, C_nb: ArrayLike,
                   w_ib_b: ArrayLike | None = None, lat: float | None = None,
                   a_n: ArrayLike | None = None) -> NDArray:
        """Measurement matrix (3, n) of a GNSS velocity difference (NED, m/s).

        Antenna velocity ``v_ant = v_n + C_nb (w_ib_b x l_b) - w_ie_n x (C_nb l_b)``
        (the lever-arm terms of Groves 2nd ed., ch. 14). Error of the INS prediction,
        first order:
        ``dv_n + ([(C (w x l)) x] - [w_ie x][(C l) x]) phi - C [l x] db_w``,
        ``db_w = b_g (+ diag(w_ib_b) s_g)``. ``w_ib_b`` and ``lat`` [rad] default to
        zero (lever-arm rotation terms dropped). Optional states: lever-arm error
        ``dl``: ``(C [w x] - [w_ie x] C) dl``; latency error: ``-a_n dtau``
        (``a_n`` the NED acceleration, needed then).
        """
        c = np.asarray(C_nb, dtype=float).reshape(3, 3)
        lb = np.asarray(lever_arm, dtype=float).reshape(3)
        w = np.zeros(3) if w_ib_b is None else np.asarray(w_ib_b, dtype=float).reshape(3)
        w_ie = np.zeros(3) if lat is None else earth.RATE * np.array(
            [np.cos(lat), 0.0, -np.sin(lat)])
        H = np.zeros((3, self.n))
        H[:, self.index["vel"]] = np.eye(3)
        H[:, self.index["att"]] = _skew(c @ np.cross(w, lb)) - _skew(w_ie) @ _skew(c @ lb)
        H[:, self.index["gyro_bias"]] = -c @ _skew(lb)
        if self.states == 21:
            H[:, self.index["gyro_scale"]] = -c @ _skew(lb) @ np.diag(w)
        if self.misalignment:
            H[:, self.index["gyro_misalignment"]] = -c @ _skew(lb) @ _coupling_columns(w)
        if self.lever_arm:
            H[:, self.index["lever_arm"]] = c @ _skew(w) - _skew(w_ie) @ c
        if self.latency:
            if a_n is None:
                raise ValueError("H_velocity with a latency state needs a_n")
            H[:, self.index["latency"]] = -np.asarray(a_n, dtype=float).reshape(3, 1)
        return H

    def H_body_velocity(self, C_nb: ArrayLike, v_n: ArrayLike, lever_arm: ArrayLike = (0, 0, 0),
                        w_ib_b: ArrayLike | None = None) -> NDArray:
        """Measurement matrix (3, n) of a body-frame velocity difference (odometer, NHC).

        The INS-predicted velocity of a point at ``l_b`` (body axes, e.g. the
        wheel contact point) resolved in body axes,
        ``v_b = C_bn v_n + w_eb_b x l_b``, ``w_eb_b ~ w_ib_b - C_bn w_ie_n``,
        has, with ``C_bn_est = C_bn (I + [phi x])`` and the residual gyro error
        ``db_w = b_g (+ diag(w_ib_b) s_g)``, the first-order error
        (Groves 2nd ed. sec. 16.2.2 (odometer), sec. 15.4.2 (non-holonomic
        constraint), with its attitude-error sign reversed):

        ``dv_b = C_bn dv_n - C_bn [v_n x] phi - [l_b x] db_w``

        (the earth-rate lever-arm term ``C_bn [phi x] w_ie x l``, below
        ``1e-4 |l| |phi|`` m/s, is neglected). Row 0 is the forward
        (odometer) component, rows 1-2 the lateral and vertical components a
        land vehicle's non-holonomic constraint sets to zero.
        """
        c_bn = np.asarray(C_nb, dtype=float).reshape(3, 3).T
        v = np.asarray(v_n, dtype=float).reshape(3)
        lb = np.asarray(lever_arm, dtype=float).reshape(3)
        w = np.zeros(3) if w_ib_b is None else np.asarray(w_ib_b, dtype=float).reshape(3)
        H = np.zeros((3, self.n))
        H[:, self.index["vel"]] = c_bn
        H[:, self.index["att"]] = -c_bn @ _skew(v)
        H[:, self.index["gyro_bias"]] = -_skew(lb)
        if self.states == 21:
            H[:, self.index["gyro_scale"]] = -_skew(lb) @ np.diag(w)
        if self.misalignment:
            H[:, self.index["gyro_misalignment"]] = -_skew(lb) @ _coupling_columns(w)
        return H

    # -- closed-loop correction ---------------------------------------------------------
    def correct(self, nav_state: Any, dx: ArrayLike) -> Any:
        """Remove the estimated navigation error ``dx`` from a navigation state.

        ``nav_state`` is a navigator-layout array (state vector or output row:
        ``[t, lat, lon, alt, v_n, q_nb, ...]``) or a mapping with ``lat, lon, alt``
        [rad, rad, m], ``v_n`` and ``q_nb``; a corrected copy of the same kind is
        returned. With the error definitions of this module (estimate minus truth):

        ``lat -= dr_N/(R_M+h)``, ``lon -= dr_E/((R_N+h) cos lat)``, ``h += dr_D``,
        ``v_n -= dv_n``, ``q_nb = q(phi) ⊗ q_nb`` (``C_nb = R(phi) C_nb_est``).

        For an array of a navigator's full state use :meth:`correct_navigator`,
        which also refreshes the attitude representation and the previous
        position/velocity used by the position integration. The sensor part of
        ``dx`` is applied by :meth:`compensate`.
        """
        dx = np.asarray(dx, dtype=float).reshape(-1)
        if dx.size != self.n:
            raise ValueError(f"dx must have {self.n} elements")
        if isinstance(nav_state, Mapping):
            lat, lon, h = (float(nav_state[k]) for k in ("lat", "lon", "alt"))
            pos = _correct_position(lat, lon, h, dx[self.index["pos"]])
            out = dict(nav_state)
            out["lat"], out["lon"], out["alt"] = pos
            out["v_n"] = np.asarray(nav_state["v_n"], dtype=float) - dx[self.index["vel"]]
            out["q_nb"] = _correct_quat(np.asarray(nav_state["q_nb"], dtype=float),
                                        dx[self.index["att"]])
            out.pop("mat_nb", None)
            return out
        s = np.array(nav_state, dtype=float).reshape(-1)
        s[1:4] = _correct_position(s[1], s[2], s[3], dx[self.index["pos"]])
        s[4:7] -= dx[self.index["vel"]]
        s[7:11] = _correct_quat(s[7:11], dx[self.index["att"]])
        if s.size == 14:  # navigator output row: refresh roll, pitch, heading
            s[11:14] = rot.rph_from_quat(s[7:11])
        return s

    def correct_navigator(self, navigator: Any, dx: ArrayLike) -> None:
        """Apply :meth:`correct` in place to a running NED :class:`Navigator`.

        Corrects position, velocity and ``q_nb``, refreshes the attitude
        parameters of the navigator's representation, and shifts the stored
        previous position/velocity by the same amounts so the velocity-parabola
        position integration stays consistent. (Predictor-corrector derivative
        histories are not corrected.)
        """
        from ..mechanization import _nav_kernels as nk
        from ..mechanization._attitude_kernels import y_from_quat_nb
        if navigator.config.nav_frame != "ned":
            raise ValueError("correct_navigator needs a NED navigator")
        s = navigator._state
        if s is None:
            raise ValueError("the navigator has not started (no sample processed)")
        new = self.correct(s[:11], dx)
        d_pos = new[1:4] - s[nk.S_POS:nk.S_POS + 3]
        d_vel = new[4:7] - s[nk.S_VEL:nk.S_VEL + 3]
        s[nk.S_POS:nk.S_POS + 3] = new[1:4]
        s[nk.S_VEL:nk.S_VEL + 3] = new[4:7]
        s[nk.S_POS_PREV:nk.S_POS_PREV + 3] += d_pos
        s[nk.S_VEL_PREV:nk.S_VEL_PREV + 3] += d_vel
        s[nk.S_Q:nk.S_Q + 4] = new[7:11]
        y_from_quat_nb(int(navigator._opts[nk.O_REP]), np.ascontiguousarray(new[7:11]),
                       s[nk.S_Y:nk.S_Y + 9])

    # -- sensor compensation -------------------------------------------------------------
    def compensate_arrays(self, dtheta: ArrayLike, dv: ArrayLike, dt: ArrayLike,
                          dx: ArrayLike) -> tuple[NDArray, NDArray]:
        """Remove biases, scale factors and misalignments of ``dx`` from increments (m, 3).

        Inverts the sensor model: ``dtheta = (I + diag(s_g) + M_g)^-1 (dtheta_meas
        - b_g dt)``, the same for ``dv``; ``dt`` (m,) the sample intervals
        (:func:`._pipeline_kernels._compensate_nb`).
        """
        dx = np.ascontiguousarray(dx, dtype=float).reshape(-1)
        if dx.size != self.n:
            raise ValueError(f"dx must have {self.n} elements")
        g = np.ascontiguousarray(dtheta, dtype=float).reshape(-1, 3)
        a = np.ascontiguousarray(dv, dtype=float).reshape(-1, 3)
        dt = np.ascontiguousarray(np.broadcast_to(np.asarray(dt, dtype=float).reshape(-1),
                                                  len(g)))
        g_out, a_out = np.empty_like(g), np.empty_like(a)
        _compensate_nb(g, a, dt, dx, self.ncore, self.i_mis, g_out, a_out)
        return g_out, a_out

    def compensate(self, imu_increments: pd.DataFrame, dx: ArrayLike) -> pd.DataFrame:
        """:meth:`compensate_arrays` on an increments DataFrame (index or column ``t``).

        The first row (the initial time; its increment unused) gets ``dt = 0``.
        """
        imu = imu_increments
        t = imu["t"].to_numpy(float) if "t" in imu.columns else imu.index.to_numpy(float)
        dt = np.r_[0.0, np.diff(t)]
        g, a = self.compensate_arrays(imu[_INC_GYRO].to_numpy(float),
                                      imu[_INC_ACC].to_numpy(float), dt, dx)
        out = imu.copy()
        out[_INC_GYRO] = g
        out[_INC_ACC] = a
        return out


#: (row, column) of the off-diagonal couplings m_ab in the misalignment state order
COUPLING_PAIRS = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))


def _coupling_columns(w: ArrayLike) -> NDArray:
    """(3, 6) Jacobian of ``M w`` with respect to the six couplings."""
    w = np.asarray(w, dtype=float).reshape(3)
    J = np.zeros((3, 6))
    for k, (a, b) in enumerate(COUPLING_PAIRS):
        J[a, k] = w[b]
    return J


def _correct_position(lat: float, lon: float, h: float, dr: NDArray) -> tuple[float, ...]:
    r_m, r_n = (float(x) for x in earth.radii_of_curvature(lat))
    lat_c = lat - dr[0] / (r_m + h)
    # the east error is resolved at the true point: use the corrected latitude
    r_m, r_n = (float(x) for x in earth.radii_of_curvature(lat_c))
    h_c = h + dr[2]
    return lat_c, lon - dr[1] / ((r_n + h_c) * np.cos(lat_c)), h_c


def _correct_quat(q_est: NDArray, phi: NDArray) -> NDArray:
    return rot.quat_normalize(rot.quat_mult(rot.quat_from_rotvec(phi), q_est))


def nav_state_error(lat_est: ArrayLike, lon_est: ArrayLike, alt_est: ArrayLike,
                    v_est: ArrayLike, q_est: ArrayLike, lat: ArrayLike, lon: ArrayLike,
                    alt: ArrayLike, v: ArrayLike, q: ArrayLike) -> NDArray:
    """Navigation error ``[dr_n, dv_n, phi]`` (..., 9) of an estimate, in this module's
    definitions (angles in rad; ``phi = -rotvec(C_est C_true^T)``)."""
    lat = np.asarray(lat, dtype=float)
    alt = np.asarray(alt, dtype=float)
    r_m, r_n = earth.radii_of_curvature(lat)
    dlon = (np.asarray(lon_est) - lon + np.pi) % (2 * np.pi) - np.pi
    dr = np.stack([(np.asarray(lat_est) - lat) * (r_m + alt),
                   dlon * (r_n + alt) * np.cos(lat), -(np.asarray(alt_est) - alt)], axis=-1)
    dv = np.asarray(v_est, dtype=float) - np.asarray(v, dtype=float)
    dq = rot.quat_mult(np.asarray(q_est, dtype=float), rot.quat_conj(np.asarray(q, dtype=float)))
    phi = -rot.rotvec_from_quat(rot.quat_normalize(dq))
    return np.concatenate([dr, dv, phi], axis=-1)
