"""Loosely coupled INS/GNSS integration (closed or open loop) with an error-state filter.

Structure (Groves 2nd ed., ch. 14.1-14.2; Titterton & Weston 2nd ed., ch. 14;
thesis ch. 3):

- the :class:`~strapdown.mechanization.navigator.Navigator` runs over the IMU
  increments *in chunks* between measurement epochs (one kernel call per chunk,
  no Python per sample); the increments of each chunk are first compensated
  with the accumulated sensor-error estimates (:meth:`ErrorModel.compensate_arrays`);
- the error covariance is propagated over covariance intervals of
  ``cov_samples = round(dt_cov * f_imu)`` IMU samples (the last interval before
  an epoch is shorter) by a numba kernel (:func:`_propagate_nb`): per interval
  the phi-angle model ``F`` of :class:`ErrorModel` at the navigator's output
  row at the interval end, with the mean compensated specific force
  ``sum dv / T`` and rate ``sum dtheta / T`` over the interval, is discretized
  as ``Phi = I + F T + (F T)^2 / 2`` (second-order series) and
  ``Q = (Phi (D/2) Phi^T + D/2)`` with ``D = G Qc G^T T`` (trapezoid; ``D`` is
  diagonal because the white-noise densities are the same on the three axes).
  The products over the intervals of one chunk, ``Phi_k = prod Phi`` and
  ``Q_k = sum`` (propagated), are handed to the filter's ``predict(Phi_k, Q_k)``
  once per chunk, so every filter of :mod:`.filters` (including the adaptive
  ones, whose ``predict`` adapts Q) sees one prediction per measurement epoch;
- at each GNSS epoch ``t_g`` the navigator has run to its last completed
  attitude update ``t_n <= t_g`` (``t_g - t_n`` is below one attitude-update
  interval, ``coning_samples / f_imu``, or larger when the GNSS epochs fall
  between IMU samples); the INS antenna state is carried to ``t_g`` (minus the
  latency used) with the INS acceleration ``a_n = C_nb f_b + g_n``:
  ``p_ant = p(t_n) + v dt + a_n dt^2 / 2 + C_nb l_b``, ``v_ant = v(t_n) + a_n dt
  + ...`` (the Kingston drive, GNSS at whole seconds, IMU at .09, .19, ...: with
  2-sample updates ``dt = 0.11 s``, and without the velocity term the 60 s
  outage drift doubled). The covariance is propagated to the last IMU sample
  ``<= t_g`` (not to ``t_g``; the remainder is < 1 IMU sample);
- measurements (Groves eq. 14.x, :meth:`ErrorModel.H_position`,
  :meth:`ErrorModel.H_velocity`): ``z_r = p_ant_ins - p_gnss`` in NED metres at the
  INS point, ``z_v = v_ant_ins - v_gnss``; each is a separate update (its own
  χ² gate); optional barometric height ``z_h = h_ins - h_baro`` (``H = -e_D``);
- closed loop (``feedback="closed"``): after each accepted update the position,
  velocity and attitude estimate corrects the navigator
  (:meth:`ErrorModel.correct_navigator`), the sensor part is added to the
  accumulated sensor-error estimate used to compensate the following
  increments, and the filter state is reset to zero. Open loop
  (``feedback="open"``): the navigator runs free, uncompensated; the filter state
  carries the whole error; the ``epochs`` output is the INS minus the estimated
  error (the linear model is valid only while the free-inertial error is small).

Filters: ``"kf"`` runs its predict/update through the numba kernels of
:mod:`._integration_kernels` (same equations as :class:`KalmanFilter`: Joseph
form, Cholesky of ``S``, χ² gate, eigenvalue repair with a warning); the other
filters go through their classes. ``"jazwinski"`` gets the noise-input matrix
``G = Q_k^{1/2}`` with ``Q₀ = I`` (q̂ scales the per-epoch process noise);
``"adaptive"`` is ``AdaptiveKalmanFilter(mode="q")``.

Smoothing (``IntegrationConfig(smooth=True)``): fixed-interval RTS over the
epochs, with the closed-loop feedback treated as a known input (see
:func:`_smooth_epochs`); result in :attr:`IntegrationResult.smoothed`.

Gated measurements are *reported* (``rejected`` frame and the ``accepted``
column of ``innovations``), never silently dropped.

Aids: GNSS position, GNSS velocity (when the GNSS frame has ``VN, VE, VD``),
barometric height (``baro`` frame with ``alt`` and ``sigma_alt``), zero-velocity
updates (``zupt`` frame of standstill epochs, ``z = v_n``), odometer forward speed
and the land-vehicle non-holonomic constraint (lateral and vertical velocity of
the wheel point zero, every ``nhc_interval``), both through
:meth:`ErrorModel.H_body_velocity` (Groves 2nd ed. ch. 15-16). The odometer scale
factor is not a state: its error goes into ``sigma_speed`` (or calibrate it out
first).
"""
from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy.stats import chi2

from .. import rotation as rot
from ..earth import RATE as EARTH_RATE
from .._earth_kernels import radii_of_curvature_nb
from ..errors import InputError
from ..mechanization import _nav_kernels as nk
from ..mechanization.navigator import Navigator, NavigatorConfig, trajectory_frame
from ._integration_kernels import (_acceleration_n_nb, _correct_nb, _gnss_meas_nb,
                                   _intervals_nb, _kf_predict_nb, _kf_update_nb, _propagate_nb)
from .error_model import ErrorModel
from .filters import (AdaptiveKalmanFilter, FilterDivergenceError, JazwinskiFilter,
                      KalmanFilter, SequentialKalmanFilter, SetMembershipFilter)

__all__ = ["IntegrationConfig", "IntegrationResult", "integrate", "STATE_NAMES",
           "benchmark_integration"]

FILTERS = ("kf", "sequential", "adaptive", "jazwinski", "set-membership")
STATE_NAMES = (["pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "att_n", "att_e", "att_d",
                "bg_x", "bg_y", "bg_z", "ba_x", "ba_y", "ba_z"],
               ["sg_x", "sg_y", "sg_z", "sa_x", "sa_y", "sa_z"])


_PAIRS = ("xy", "xz", "yx", "yz", "zx", "zy")
#: Names of the optional states (:class:`ErrorModel` ``misalignment``, ``lever_arm``,
#: ``latency``): gyro and accelerometer couplings, lever-arm error, latency error.
OPTIONAL_STATE_NAMES = {"misalignment": [f"mg_{p}" for p in _PAIRS] + [f"ma_{p}" for p in _PAIRS],
                        "lever_arm": ["dl_x", "dl_y", "dl_z"], "latency": ["dtau"]}


def state_names(model: ErrorModel) -> list[str]:
    """Names of the states of an :class:`ErrorModel`, in state order."""
    names = STATE_NAMES[0] + (STATE_NAMES[1] if model.ncore == 21 else [])
    for key in ("misalignment", "lever_arm", "latency"):
        if getattr(model, key):
            names += OPTIONAL_STATE_NAMES[key]
    return names


@dataclass(frozen=True)
class IntegrationConfig:
    """Options of :func:`integrate` (SI units, radians).

    Parameters
    ----------
    states
        15 (position, velocity, attitude, gyro and accelerometer bias) or 21
        (plus scale factors).
    filter
        ``"kf"``, ``"sequential"``, ``"adaptive"``, ``"jazwinski"`` or
        ``"set-membership"`` (then σ outputs are the semi-axes of the bounding
        ellipsoid, not standard deviations; bounds are ``chi2(p, m)`` times
        the covariances given here, ``p = gate_probability`` or 0.9973; the
        trace criterion is weighted by the initial σ so that it is unit-free).
        ``"adaptive"``: :class:`AdaptiveKalmanFilter` ``mode="q"`` (window 20
        epochs, ``Q̂`` from the per-epoch state corrections raises the diagonal
        of the nominal per-epoch ``Q_k`` where it exceeds it; the ``"scale"``
        fading factor on the whole ``P`` diverged on the test drive).
        ``"jazwinski"``: :class:`JazwinskiFilter` with the noise-input matrix
        ``G = Q_k^{1/2}`` (eigen square root of the accumulated per-epoch
        ``Q_k``) and ``Q₀ = I``, so ``P⁻ = Φ P Φᵀ + (1 + q̂) Q_k``: q̂ estimates
        a missing *scale* of the process noise instead of adding ``q̂ I`` to
        states of very different units; ``significance=1`` (q̂ from the excess
        of the innovations beyond one standard deviation of their window sum:
        on the test drive with the correct noise the plain ML q̂, driven by the
        scatter of consistent innovations, inflated all of Q and gave a 1.8°
        heading RMS instead of the KF's 0.07°; with it 0.5°, still consistent
        with Q 100x too small).
    dt_cov
        Covariance-propagation interval [s] (rounded to whole IMU samples, at
        least one).
    sigma_pos, sigma_vel, sigma_att
        Initial σ of the position [m], velocity [m/s] and attitude [rad]
        errors, per axis (scalar or 3 values: N, E, D).
    sigma_gyro_bias, sigma_accel_bias, sigma_gyro_scale, sigma_accel_scale
        Initial σ of the sensor errors [rad/s, m/s^2, -, -].
    arw, vrw
        Angle [rad/sqrt(s)] and velocity [m/s/sqrt(s)] random walk.
    gyro_bias_instability, accel_bias_instability
        Bias driving term: random-walk density [unit/sqrt(s)] for
        ``bias_model="random_walk"``, steady-state σ for ``"gauss_markov"``.
    bias_model, bias_tau
        ``"random_walk"``, ``"constant"`` or ``"gauss_markov"`` (correlation time
        ``bias_tau`` [s]).
    lever_arm
        GNSS antenna position in body axes (FRD) from the IMU [m].
    gate_probability
        χ² gate probability (None: no gate).
    feedback
        ``"closed"`` or ``"open"``.
    coning_samples
        Navigator samples per attitude update.
    output_every
        Trajectory output every this many attitude updates.
    zupt_sigma
        σ [m/s] per axis of a zero-velocity update when the ``zupt`` frame
        has no ``sigma_v`` column.
    odometer_sigma
        σ [m/s] of an odometer speed when the ``odometer`` frame has no
        ``sigma_speed`` column.
    wheel_lever_arm
        Body axes (FRD) position of the vehicle point whose forward speed the
        odometer measures and whose lateral and vertical velocities the
        non-holonomic constraint sets to zero (rear-axle centre on the ground)
        [m].
    vehicle_mounting
        Roll, pitch, heading [rad] of the IMU body axes relative to the vehicle
        axes (``mat_bv = mat_from_rph(...)``, ``v_vehicle = mat_bv^T v_b``); the
        odometer and NHC act on the vehicle axes. A mounting pitch of 0.3 deg
        left out makes the NHC claim a vertical velocity 0.3 deg x speed that is
        not there (see :func:`strapdown.estimation.vehicle.estimate_mounting`).
    misalignment, sigma_misalignment
        Estimate the 12 off-diagonal sensor couplings (6 gyro, 6 accelerometer;
        :class:`ErrorModel` ``misalignment``), initial σ [rad] (random constants).
    estimate_lever_arm, sigma_lever_arm
        Estimate the error of ``lever_arm`` (3 states), initial σ [m] per axis.
    latency, estimate_latency, sigma_latency
        GNSS latency [s] used (the fix at ``t`` is the antenna state at
        ``t - latency``), and whether to estimate its error (1 state, initial σ [s]).
    nhc, nhc_interval, nhc_sigma
        Apply the non-holonomic constraint (land vehicle: no lateral and no
        vertical velocity at the wheel point) every ``nhc_interval`` [s] with σ
        ``nhc_sigma`` [m/s] per axis (it covers skid, suspension motion and a
        small mounting misalignment: 0.1 m/s ~ 0.3 deg at 20 m/s).
    smooth
        Run a fixed-interval RTS smoother over the measurement epochs and
        return :attr:`IntegrationResult.smoothed`. Only then are the per-epoch
        moments and transition matrices stored (memory grows with the number
        of epochs); otherwise nothing per epoch is kept for it.
    keep_covariance
        Keep the full posterior covariance of every epoch
        (:attr:`IntegrationResult.covariance`, ``n^2`` values per epoch, e.g.
        for NEES); by default only the σ (its diagonal) is kept.
    """

    states: int = 15
    filter: str = "kf"
    dt_cov: float = 0.1
    sigma_pos: Any = 5.0
    sigma_vel: Any = 0.5
    sigma_att: Any = (0.01, 0.01, 0.05)
    sigma_gyro_bias: float = math.radians(10.0) / 3600
    sigma_accel_bias: float = 1e-2
    sigma_gyro_scale: float = 1e-3
    sigma_accel_scale: float = 1e-3
    arw: float = math.radians(0.15) / 60
    vrw: float = 0.07 / 60
    gyro_bias_instability: float = math.radians(0.5) / 3600 / 30
    accel_bias_instability: float = 5e-4 / 30
    bias_model: str = "random_walk"
    bias_tau: float | None = None
    lever_arm: Any = (0.0, 0.0, 0.0)
    gate_probability: float | None = 0.9999
    feedback: str = "closed"
    coning_samples: int = 2
    output_every: int = 1
    zupt_sigma: float = 0.02
    odometer_sigma: float = 0.1
    wheel_lever_arm: Any = (0.0, 0.0, 0.0)
    vehicle_mounting: Any = (0.0, 0.0, 0.0)
    misalignment: bool = False
    sigma_misalignment: float = 1e-3
    estimate_lever_arm: bool = False
    sigma_lever_arm: float = 0.1
    latency: float = 0.0
    estimate_latency: bool = False
    sigma_latency: float = 0.05
    nhc: bool = False
    nhc_interval: float = 0.2
    nhc_sigma: float = 0.1
    smooth: bool = False
    keep_covariance: bool = False

    def __post_init__(self) -> None:
        if self.states not in (15, 21):
            raise ValueError(f"states must be 15 or 21, got {self.states!r}")
        if self.filter not in FILTERS:
            raise ValueError(f"filter must be one of {', '.join(FILTERS)}; got {self.filter!r}")
        if self.feedback not in ("closed", "open"):
            raise ValueError(f"feedback must be 'closed' or 'open'; got {self.feedback!r}")
        if not self.dt_cov > 0:
            raise ValueError("dt_cov must be > 0")
        if self.gate_probability is not None and not 0 < self.gate_probability < 1:
            raise ValueError("gate_probability must be in (0, 1) or None")
        if int(self.output_every) < 1:
            raise ValueError("output_every must be >= 1")
        for key in ("zupt_sigma", "odometer_sigma", "nhc_interval", "nhc_sigma",
                    "sigma_misalignment", "sigma_lever_arm", "sigma_latency"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{key} must be finite and > 0, got {v!r}")
        for key in ("lever_arm", "wheel_lever_arm", "vehicle_mounting"):
            v = np.asarray(getattr(self, key), dtype=float)
            if v.shape not in ((), (3,)) or not np.all(np.isfinite(v)):
                raise ValueError(f"{key} must be 3 finite numbers, got "
                                 f"{getattr(self, key)!r}")

    def error_model(self) -> ErrorModel:
        return ErrorModel(self.states, self.bias_model, self.bias_model, self.bias_tau,
                          noise=dict(arw=self.arw, vrw=self.vrw,
                                     gyro_bias=self.gyro_bias_instability,
                                     accel_bias=self.accel_bias_instability),
                          dt_cov=self.dt_cov, misalignment=self.misalignment,
                          lever_arm=self.estimate_lever_arm, latency=self.estimate_latency)

    def initial_sigma(self) -> np.ndarray:
        parts = [np.broadcast_to(np.asarray(v, dtype=float), (3,)) for v in
                 (self.sigma_pos, self.sigma_vel, self.sigma_att, self.sigma_gyro_bias,
                  self.sigma_accel_bias)]
        if self.states == 21:
            parts += [np.full(3, float(self.sigma_gyro_scale)),
                      np.full(3, float(self.sigma_accel_scale))]
        if self.misalignment:
            parts.append(np.full(12, float(self.sigma_misalignment)))
        if self.estimate_lever_arm:
            parts.append(np.full(3, float(self.sigma_lever_arm)))
        if self.estimate_latency:
            parts.append(np.array([float(self.sigma_latency)]))
        s = np.concatenate(parts)
        if not np.all(np.isfinite(s)) or np.any(s <= 0):
            raise ValueError("initial sigmas must be finite and > 0")
        return s


@dataclass
class IntegrationResult:
    """Output of :func:`integrate`.

    Attributes
    ----------
    trajectory : DataFrame
        Navigator solution (trajectory columns, degrees) at every
        ``output_every``-th attitude update, before the correction of the epoch
        (closed loop: the corrected solution is the ``epochs`` row).
    epochs : DataFrame
        Corrected solution after the update at each measurement epoch
        (trajectory columns); in open loop the INS minus the estimated error.
    sigma : DataFrame
        Posterior σ of every state at each measurement epoch (SI: m, m/s, rad,
        rad/s, m/s^2; columns :data:`STATE_NAMES`).
    sensor_errors : DataFrame
        Estimated sensor errors (accumulated feedback plus the filter state) at
        each epoch, same columns as the sensor part of ``sigma``; with the
        optional states also the couplings ``mg_xy ... ma_zy``, the lever-arm
        error ``dl_x, dl_y, dl_z`` [m] and the latency error ``dtau`` [s]
        (configured minus true: the value used is the configured one minus it).
    innovations : DataFrame
        One row per measurement: ``type`` (``gnss_pos``, ``gnss_vel``, ``baro``,
        ``zupt``, ``odometer``, ``nhc``),
        ``row`` (index in its input frame), ``accepted``, ``nis``, ``threshold``,
        ``nu_1..3``, ``s_1..3`` (sqrt of diag S), ``nnu_1..3 = nu / s``.
    rejected : DataFrame
        Gated measurements: ``t, type, row, nis, threshold``.
    covariance : ndarray (n_epochs, n, n) or None
        Posterior covariance at each epoch with
        ``IntegrationConfig(keep_covariance=True)``, else None.
    timing : dict
        ``seconds``, ``imu_samples``, ``samples_per_second``.
    smoothed : DataFrame or None
        With ``IntegrationConfig(smooth=True)``: RTS-smoothed solution at the
        measurement epochs (one row per distinct epoch time; trajectory
        columns), the smoothed sensor-error estimates (columns as in
        ``sensor_errors``) and the smoothed σ of every state (columns
        ``sigma_<state>``). See :func:`_smooth_epochs` for the closed-loop
        treatment. None otherwise.
    diagnostics : dict
        ``updates``, ``rejected`` (measurement updates), ``covariance_repairs``
        (times the filter's covariance lost positive definiteness and its
        eigenvalues were clipped; also reported by one RuntimeWarning) and the
        first ``warnings`` messages.
    """

    trajectory: pd.DataFrame
    epochs: pd.DataFrame
    sigma: pd.DataFrame
    sensor_errors: pd.DataFrame
    innovations: pd.DataFrame
    rejected: pd.DataFrame
    covariance: np.ndarray
    timing: dict = field(default_factory=dict)
    smoothed: pd.DataFrame | None = None
    diagnostics: dict = field(default_factory=dict)


# ----------------------------------------------------------------------------- input
def _check_imu(t, gyro, accel):
    t = np.ascontiguousarray(t, dtype=float).reshape(-1)
    gyro = np.ascontiguousarray(gyro, dtype=float).reshape(-1, 3)
    accel = np.ascontiguousarray(accel, dtype=float).reshape(-1, 3)
    if not len(t) == len(gyro) == len(accel) or len(t) < 2:
        raise InputError("IMU t, gyro and accel need the same number (>= 2) of rows")
    bad = ~np.isfinite(t) | ~np.isfinite(gyro).all(1) | ~np.isfinite(accel).all(1)
    if bad.any():
        raise InputError("IMU sample is not finite", row=int(np.argmax(bad)))
    d = np.diff(t)
    if np.any(d <= 0):
        raise InputError("IMU time stamps must increase strictly", row=int(np.argmax(d <= 0)) + 1,
                         column="t")
    return t, gyro, accel


def _imu_from_frame(imu) -> tuple:
    if isinstance(imu, pd.DataFrame):
        t = imu["t"].to_numpy(float) if "t" in imu.columns else imu.index.to_numpy(float)
        return (t, imu[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(float),
                imu[["dv_x", "dv_y", "dv_z"]].to_numpy(float))
    return tuple(imu)


def _times(df: pd.DataFrame) -> np.ndarray:
    return df["t"].to_numpy(float) if "t" in df.columns else df.index.to_numpy(float)


def _check_aid(df: pd.DataFrame, name: str, cols: list[str], sig: list[str],
               t0: float, t1: float, sigma_default: float | None = None
               ) -> dict[str, np.ndarray]:
    """Columns of an aiding frame, checked (time in span and increasing, finite values,
    σ finite and > 0); σ columns absent from the frame take ``sigma_default`` if given."""
    if not isinstance(df, pd.DataFrame):
        raise InputError(f"{name} must be a DataFrame")
    missing = [c for c in cols + sig if c not in df.columns
               and not (c in sig and sigma_default is not None)]
    if missing:
        raise InputError(f"{name} misses columns {', '.join(missing)}", file=name,
                         column=missing[0])
    t = _times(df)
    out = {"t": t}
    bad_t = ~np.isfinite(t)
    if bad_t.any():
        k = int(np.argmax(bad_t))
        raise InputError(f"{name} time is not finite", file=name, row=k, column="t")
    out_of_span = (t < t0) | (t > t1)
    if out_of_span.any():
        k = int(np.argmax(out_of_span))
        raise InputError(f"{name} epoch t = {t[k]!r} s is outside the IMU time span "
                         f"[{t0!r}, {t1!r}] s", file=name, row=k, column="t")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(f"{name} epochs out of order: t = {t[k]!r} s follows {t[k - 1]!r} s",
                         file=name, row=k, column="t")
    for c in cols:
        v = df[c].to_numpy(float)
        if not np.all(np.isfinite(v)):
            k = int(np.argmax(~np.isfinite(v)))
            raise InputError(f"{name} value is not finite", file=name, row=k, column=c)
        out[c] = v
    for c in sig:
        v = df[c].to_numpy(float) if c in df.columns else np.full(len(t), float(sigma_default))
        bad = ~(np.isfinite(v) & (v > 0))
        if bad.any():
            k = int(np.argmax(bad))
            raise InputError(f"{name} sigma must be finite and > 0, got {v[k]!r}", file=name,
                             row=k, column=c)
        out[c] = v
    return out


# ----------------------------------------------------------------------------- filter
def _make_filter(cfg: IntegrationConfig, P0: np.ndarray):
    n = P0.shape[0]
    x0 = np.zeros(n)
    gp = cfg.gate_probability
    if cfg.filter == "kf":
        return KalmanFilter(x0, P0, gate_probability=gp)
    if cfg.filter == "sequential":
        return SequentialKalmanFilter(x0, P0, gate_probability=gp, gate_mode="vector")
    if cfg.filter == "adaptive":
        return AdaptiveKalmanFilter(x0, P0, gate_probability=gp, mode="q", window=20)
    if cfg.filter == "jazwinski":
        return JazwinskiFilter(x0, P0, gate_probability=gp, significance=1.0)
    return SetMembershipFilter(x0, P0 * _smf_scale(cfg, n), scale=np.sqrt(np.diag(P0)))


def _psd_sqrt(A: np.ndarray) -> np.ndarray:
    """``L`` with ``L Lᵀ = A`` for a symmetric PSD ``A`` (eigen-decomposition, negatives clipped)."""
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    return V * np.sqrt(np.clip(w, 0.0, None))


def _smf_scale(cfg: IntegrationConfig, m: int) -> float:
    p = 0.9973 if cfg.gate_probability is None else cfg.gate_probability
    return float(chi2.ppf(p, m))


# ----------------------------------------------------------------------------- main
def integrate(imu: Any, gnss: pd.DataFrame | None, pva0: Any,
              config: IntegrationConfig | None = None, baro: pd.DataFrame | None = None,
              odometer: pd.DataFrame | None = None, zupt: pd.DataFrame | None = None
              ) -> IntegrationResult:
    """Loosely coupled INS/GNSS integration (see the module notes for the equations).

    Parameters
    ----------
    imu
        ``(t, dtheta, dv)`` arrays (increments over ``(t_{k-1}, t_k]``, FRD,
        row 0 the initial time) or an increments DataFrame.
    gnss
        Fixes indexed by (or with a column) ``t``: ``lat, lon`` [deg], ``alt``
        [m], ``sigma_n, sigma_e, sigma_d`` [m]; optional ``VN, VE, VD`` with
        ``sigma_vn, sigma_ve, sigma_vd``. Outages are missing epochs. None: no
        GNSS (ZUPT, odometer, NHC or baro aiding only).
    pva0
        Initial position, velocity, attitude at ``t[0]`` (navigator form, degrees).
    config
        :class:`IntegrationConfig`.
    baro
        Optional barometric height: ``t``, ``alt`` [m], ``sigma_alt`` [m].
    odometer
        Optional odometer: ``t``, ``speed`` [m/s] (forward speed of the wheel
        point ``config.wheel_lever_arm``, signed), optional ``sigma_speed``
        [m/s] (default ``config.odometer_sigma``). Measurement
        ``z = (C_bn v_n + w_eb_b x l)_x - speed`` (:meth:`ErrorModel.H_body_velocity`).
    zupt
        Optional zero-velocity epochs: ``t`` [s] at which the vehicle is known
        to stand still (e.g. from :func:`strapdown.estimation.zupt.detect_standstill`),
        optional ``sigma_v`` [m/s] (default ``config.zupt_sigma``).
        Measurement ``z = v_n``, ``H = [0, I, 0, ...]``.

    Returns
    -------
    IntegrationResult

    Raises
    ------
    InputError
        A GNSS/baro row outside the IMU span, out of order, with a σ <= 0 or a
        non-finite value (naming the row and column); bad IMU arrays.
    """
    tic = _time.perf_counter()
    cfg = config or IntegrationConfig()
    t, gyro, accel = _check_imu(*_imu_from_frame(imu))
    t0, t1 = float(t[0]), float(t[-1])
    if gnss is None:
        gnss = pd.DataFrame({c: [] for c in ("t", "lat", "lon", "alt", "sigma_n", "sigma_e",
                                             "sigma_d")})
    g = _check_aid(gnss, "gnss", ["lat", "lon", "alt"], ["sigma_n", "sigma_e", "sigma_d"], t0, t1)
    has_vel = all(c in gnss.columns for c in ("VN", "VE", "VD"))
    if has_vel:
        g.update(_check_aid(gnss, "gnss", ["VN", "VE", "VD"],
                            ["sigma_vn", "sigma_ve", "sigma_vd"], t0, t1))
    b = None if baro is None else _check_aid(baro, "baro", ["alt"], ["sigma_alt"], t0, t1)
    zu = None if zupt is None else _check_aid(zupt, "zupt", [], ["sigma_v"], t0, t1,
                                              cfg.zupt_sigma)
    od = None if odometer is None else _check_aid(odometer, "odometer", ["speed"],
                                                  ["sigma_speed"], t0, t1, cfg.odometer_sigma)
    t_nhc = (t0 + cfg.nhc_interval * np.arange(1, int((t1 - t0) / cfg.nhc_interval) + 1)
             if cfg.nhc else None)

    model = cfg.error_model()
    n = model.n
    sig0 = cfg.initial_sigma()
    filt = _make_filter(cfg, np.diag(sig0 ** 2))
    smf = isinstance(filt, SetMembershipFilter)
    jaz = isinstance(filt, JazwinskiFilter)
    # plain KF: predict/update through the numba kernels (no history is kept by integrate)
    fast = type(filt) is KalmanFilter
    closed = cfg.feedback == "closed"
    lever = np.broadcast_to(np.asarray(cfg.lever_arm, dtype=float), (3,)).copy()
    wheel = np.broadcast_to(np.asarray(cfg.wheel_lever_arm, dtype=float), (3,)).copy()
    mat_vb = rot.mat_from_rph(*np.broadcast_to(np.asarray(cfg.vehicle_mounting, float), (3,))).T
    qdiag = np.ascontiguousarray(np.diag(model.G(np.r_[0, 0, 0, 0, 0, 0, 0, 1.0, 0, 0, 0])
                                         @ model.Qc() @ model.G(
                                             np.r_[0, 0, 0, 0, 0, 0, 0, 1.0, 0, 0, 0]).T))
    if smf:
        qdiag = qdiag * _smf_scale(cfg, n)
    tau_g = model.gyro_tau if model.gyro_bias == "gauss_markov" else 0.0
    tau_a = model.accel_tau if model.accel_bias == "gauss_markov" else 0.0
    ncore, i_mis = model.ncore, model.i_mis
    ix = model.index
    dt_imu = float(np.median(np.diff(t)))
    m_cov = max(1, int(round(cfg.dt_cov / dt_imu)))

    nav = Navigator(pva0, NavigatorConfig(coning_samples=cfg.coning_samples))
    nav.process_arrays(t[:1], gyro[:1], accel[:1])
    dts = np.r_[0.0, np.diff(t)]

    # events: (imu index k = last sample <= t_event, t_event, kind, row); kinds in the
    # order of their updates at one time: GNSS, baro, ZUPT, odometer, NHC
    ev = [(g["t"], 0)]
    for kind, aid in ((2, b), (3, zu), (4, od), (5, None if t_nhc is None else {"t": t_nhc})):
        if aid is not None:
            ev.append((aid["t"], kind))
    ev_t = np.concatenate([e[0] for e in ev])
    ev_kind = np.concatenate([np.full(len(e[0]), e[1]) for e in ev])
    ev_row = np.concatenate([np.arange(len(e[0])) for e in ev])
    order = np.lexsort((ev_kind, ev_t))
    ev_t, ev_kind, ev_row = ev_t[order], ev_kind[order], ev_row[order]
    ev_k = np.searchsorted(t, ev_t + 1e-9 * dt_imu, side="right") - 1

    sens = np.zeros(n)        # accumulated sensor-error estimate (closed loop)
    sens[:9] = 0.0
    traj_parts = []
    ep_rows, sens_rows, cov_rows, innov, rejected = [], [], [], [], []
    last_row = nav._state[:11].copy()
    w_last = np.zeros(3)
    f_last = np.zeros(3)
    k_done = 0
    out_count = 0
    oe = int(cfg.output_every)
    I_n = np.eye(n)
    smooth = bool(cfg.smooth)
    keep_cov = bool(cfg.keep_covariance)
    # smoother storage (only with smooth=True): per epoch group
    sm = dict(xf=[], Pf=[], xp=[], Pp=[], Phi=[], ref=[], dt=[], acc=[], sens=[])
    phi_acc = [I_n.copy()]           # transition since the last epoch group

    g_meas = np.ascontiguousarray(np.column_stack(
        [np.radians(g["lat"]), np.radians(g["lon"]), g["alt"]]
        + ([g["VN"], g["VE"], g["VD"]] if has_vel else [np.zeros(len(g["t"]))] * 3)))
    g_R = np.zeros((len(g["t"]), 3, 3))
    g_Rv = np.zeros((len(g["t"]), 3, 3))
    for a, (c, cv) in enumerate(zip(("sigma_n", "sigma_e", "sigma_d"),
                                    ("sigma_vn", "sigma_ve", "sigma_vd"))):
        g_R[:, a, a] = g[c] ** 2
        if has_vel:
            g_Rv[:, a, a] = g[cv] ** 2

    def run_to(k_end: int) -> None:
        nonlocal k_done, last_row, w_last, f_last, out_count
        if k_end <= k_done:
            return
        s, e = k_done + 1, k_end + 1
        gi, ai = gyro[s:e], accel[s:e]
        if closed:
            gi, ai = model.compensate_arrays(gi, ai, dts[s:e], sens)
            gi = np.ascontiguousarray(gi)
            ai = np.ascontiguousarray(ai)
        out = nav.process_arrays(t[s:e], gi, ai)
        # covariance intervals over samples s..e-1
        out_nb = out if len(out) else np.empty((0, 14))
        rows, f_b, w_b, T = _intervals_nb(t[s - 1:e], gi, ai, np.ascontiguousarray(out_nb[:, 0]),
                                          out_nb, last_row, m_cov)
        if fast and not smooth and not filt.x.any():
            # closed-loop KF between updates: the state is zero, propagate P in place
            _propagate_nb(rows, f_b, w_b, T, qdiag, ncore, i_mis, tau_g, tau_a, I_n, filt.P,
                          False)
            if not math.isfinite(float(filt.P.sum())):
                raise FilterDivergenceError("integrate: non-finite covariance after propagation")
            Phi = None
        else:
            Phi = I_n.copy()
            Q = np.zeros((n, n))
            _propagate_nb(rows, f_b, w_b, T, qdiag, ncore, i_mis, tau_g, tau_a, Phi, Q, True)
        if Phi is None:
            pass
        elif jaz:
            # G = Q_k^(1/2), Q0 = I: Jazwinski's q̂ I becomes a scale correction of Q_k
            filt.predict(Phi, I_n, _psd_sqrt(Q))
        elif fast:
            if not math.isfinite(float(Phi.sum()) + float(Q.sum())):
                raise FilterDivergenceError("integrate: non-finite transition or process noise")
            _kf_predict_nb(filt.x, filt.P, Phi, Q)
        else:
            filt.predict(Phi, Q)
        if smooth:
            phi_acc[0] = Phi @ phi_acc[0]
        if len(out):
            last_row = out[-1, :11].copy()
            idx = np.arange(out_count, out_count + len(out))
            traj_parts.append(out[(idx % oe) == 0])
            out_count += len(out)
        w_last, f_last = w_b[-1], f_b[-1]
        k_done = k_end

    nan3 = [math.nan] * 3

    def record_update(te, kind, row, nu_m, S, acc, nis, thr, m):
        nu = [float(v) for v in nu_m] + nan3[m:]
        s = [math.sqrt(S[a, a]) for a in range(m)] + nan3[m:]
        thr = math.nan if thr is None else float(thr)
        innov.append((te, kind, row, acc, float(nis), thr, *nu, *s,
                      *[a / b for a, b in zip(nu, s)]))
        if not acc:
            rejected.append((te, kind, row, float(nis), thr))
        return acc

    def fast_update(z, H, R):
        """:meth:`KalmanFilter.update` through :func:`_kf_update_nb` (same equations)."""
        m = len(z)
        nu = np.empty(m)
        S = np.empty((m, m))
        thr = filt._gate(m)
        st, nis = _kf_update_nb(filt.x, filt.P, z, np.ascontiguousarray(H, dtype=float),
                                np.ascontiguousarray(R, dtype=float),
                                -1.0 if thr is None else float(thr), nu, S)
        filt.n_updates += 1
        if st == -1:
            raise FilterDivergenceError("KalmanFilter: innovation covariance S not positive definite")
        if st == 0:
            filt.n_rejected += 1
        elif st == -2:
            filt._check_cov("update")          # repairs (with a warning) like KalmanFilter
        return nu, S, st != 0, nis, thr

    # covariance repairs (eigenvalue clipping, each a RuntimeWarning of the filter) are
    # collected and reported once, with their count, in the result's diagnostics
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        i = 0
        n_ev = len(ev_t)
        while i < n_ev:
            k = int(ev_k[i])
            run_to(k)
            # all events mapped to this IMU sample
            j = i
            while j < n_ev and ev_k[j] == k:
                j += 1
            if smooth:
                x_grp, P_grp = filt.x.copy(), filt.P.copy()
                dx_grp = np.zeros(n)
            for q in range(i, j):
                te, kind, row = float(ev_t[q]), int(ev_kind[q]), int(ev_row[q])
                s = nav._state
                h, vd = s[nk.S_POS + 2], s[nk.S_VEL + 2]
                dt_al = te - s[nk.S_T]
                x_prior = filt.x.copy()
                upd = []
                if kind == 0:
                    # lever arm and latency used: the configured ones minus their estimated
                    # errors (the states are used minus true, fed back like the sensor errors)
                    lev, tau = lever, cfg.latency
                    if closed and model.lever_arm:
                        lev = lever - sens[ix["lever_arm"]]
                    if closed and model.latency:
                        tau = cfg.latency - float(sens[ix["latency"]][0])
                    z, H, zv, Hv = _gnss_meas_nb(s, lev, w_last, g_meas[row], dt_al - tau, n,
                                                 ncore, has_vel)
                    # the fix is the antenna state at t_g - tau, the navigator is at
                    # t_n = t_g - dt_al: carry the velocity (and the position's second-order
                    # term) over dt_al - tau with the INS acceleration (without it the
                    # velocity innovation holds -a dt_al: 0.1-0.3 m/s for a braking car at
                    # dt_al = 0.11 s, read by the filter as an accelerometer bias)
                    a_n = _acceleration_n_nb(s, f_last)
                    dt_e = dt_al - tau
                    zv += a_n * dt_e
                    z += 0.5 * a_n * dt_e * dt_e
                    if model.misalignment or model.lever_arm or model.latency:
                        _gnss_optional_columns(model, s, lev, w_last, H, Hv,
                                               a_n if model.latency else None)
                    upd.append(("gnss_pos", z, H, g_R[row]))
                    if has_vel:
                        upd.append(("gnss_vel", zv, Hv, g_Rv[row]))
                elif kind == 2:
                    z = np.array([h + vd * (-dt_al) - b["alt"][row]])
                    H = np.zeros((1, n))
                    H[0, 2] = -1.0
                    upd.append(("baro", z, H, np.array([[b["sigma_alt"][row] ** 2]])))
                elif kind == 3:
                    H = np.zeros((3, n))
                    H[:, 3:6] = I_n[:3, :3]
                    upd.append(("zupt", s[nk.S_VEL:nk.S_VEL + 3].copy(), H,
                                np.eye(3) * zu["sigma_v"][row] ** 2))
                else:
                    z, H = _body_velocity(model, s, wheel, w_last, mat_vb)
                    if kind == 4:
                        upd.append(("odometer", z[:1] - od["speed"][row], H[:1],
                                    np.array([[od["sigma_speed"][row] ** 2]])))
                    else:
                        upd.append(("nhc", z[1:], H[1:], np.eye(2) * cfg.nhc_sigma ** 2))
                for name, z, H, R in upd:
                    m = len(z)
                    if fast:
                        record_update(te, name, row, *fast_update(z, H, R), m)
                        continue
                    if smf:
                        rec = filt.update(z, H, R * _smf_scale(cfg, m))
                    elif isinstance(filt, AdaptiveKalmanFilter):
                        rec = filt.update(z, H, R, channel=name)
                    else:
                        rec = filt.update(z, H, R)
                    record_update(te, name, row, rec.innovation, rec.S, bool(rec.accepted), rec.nis,
                                  rec.threshold, m)
                dx = filt.x.copy()
                if closed and np.any(dx != x_prior):
                    _correct_navigator(nav, dx)
                    sens[9:] += dx[9:]
                    filt.x[:] = 0.0
                    if smooth:
                        dx_grp += dx
                est = nav._state[:11].copy()
                est[0] = te
                ref = est.copy()
                if not closed:
                    est = model.correct(est, dx)
                acc = _acceleration_n_nb(nav._state, f_last)
                est = _extrapolate(est, dt_al, acc)
                ep_rows.append(est)
                sens_rows.append((sens[9:] + filt.x[9:]) if closed else filt.x[9:].copy())
                cov_rows.append(filt.P.copy() if keep_cov else np.diagonal(filt.P).copy())
            if smooth:
                # moments of the error of the *reference* solution of the group (closed loop:
                # the fed-back solution, whose error has the filtered mean filt.x = 0 and the
                # prior mean x_prior - dx_grp; open loop: the free INS, dx_grp = 0)
                sm["xf"].append(filt.x.copy())
                sm["Pf"].append(filt.P.copy())
                sm["xp"].append(x_grp - dx_grp)
                sm["Pp"].append(P_grp)
                sm["Phi"].append(phi_acc[0])
                sm["ref"].append(ref)
                sm["dt"].append(dt_al)
                sm["acc"].append(acc)
                sm["sens"].append(sens.copy() if closed else np.zeros(n))
                phi_acc[0] = I_n.copy()
            i = j
        run_to(len(t) - 1)

    names = state_names(model)
    traj = trajectory_frame(np.vstack(traj_parts) if traj_parts else np.empty((0, 14)))
    ep = np.array(ep_rows).reshape(-1, 11)
    rph = np.column_stack(rot.rph_from_quat(ep[:, 7:11])) if len(ep) else np.empty((0, 3))
    epochs = trajectory_frame(np.hstack([ep, rph]))
    if keep_cov:
        cov = np.array(cov_rows).reshape(-1, n, n)
        var = np.diagonal(cov, axis1=1, axis2=2)
    else:
        cov, var = None, np.array(cov_rows).reshape(-1, n)
    t_ep = pd.Index(ep[:, 0], name="t")
    sig_df = pd.DataFrame(np.sqrt(var), columns=names, index=t_ep)
    sens_df = pd.DataFrame(np.array(sens_rows).reshape(-1, n - 9), columns=names[9:],
                           index=t_ep.copy())
    icols = (["t", "type", "row", "accepted", "nis", "threshold"]
             + [f"{p}_{c}" for p in ("nu", "s", "nnu") for c in (1, 2, 3)])
    innov_df = pd.DataFrame(innov, columns=icols)
    rej_df = pd.DataFrame(rejected, columns=["t", "type", "row", "nis", "threshold"])
    smoothed = _smooth_epochs(sm, model, names) if smooth else None
    repairs = [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)]
    for w in caught:
        if not issubclass(w.category, RuntimeWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if repairs:
        warnings.warn(f"integrate: {len(repairs)} covariance repair(s) or numerical warnings; "
                      f"first: {repairs[0]}", RuntimeWarning, stacklevel=2)
    diagnostics = dict(updates=int(len(innov_df)), rejected=int(len(rej_df)),
                       covariance_repairs=int(getattr(filt, "n_repairs", 0)),
                       warnings=repairs[:20])
    sec = _time.perf_counter() - tic
    return IntegrationResult(traj, epochs, sig_df, sens_df, innov_df, rej_df,
                             cov,
                             dict(seconds=sec, imu_samples=len(t),
                                  samples_per_second=len(t) / sec), smoothed, diagnostics)


def _gnss_optional_columns(model: ErrorModel, s: np.ndarray, lever: np.ndarray,
                           w_b: np.ndarray, Hr: np.ndarray, Hv: np.ndarray,
                           a_n: np.ndarray | None) -> None:
    """Fill the columns of the optional states in the GNSS ``H`` of :func:`_gnss_meas_nb`
    (the blocks of :meth:`ErrorModel.H_position` / :meth:`ErrorModel.H_velocity`)."""
    c_nb = rot.mat_from_quat(s[nk.S_Q:nk.S_Q + 4])
    v_n = s[nk.S_VEL:nk.S_VEL + 3]
    hr = model.H_position(lever, c_nb, v_n)
    hv = model.H_velocity(lever, c_nb, w_b, s[nk.S_POS], a_n if a_n is not None
                          else np.zeros(3))
    k = model.ncore
    Hr[:, k:] = hr[:, k:]
    Hv[:, k:] = hv[:, k:]


def _body_velocity(model: ErrorModel, s: np.ndarray, wheel: np.ndarray, w_ib_b: np.ndarray,
                   mat_vb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """INS-predicted vehicle-axes velocity of the wheel point and its ``H`` (odometer, NHC).

    ``v_b = C_bn v_n + (w_ib_b - C_bn w_ie_n) x l`` at the navigator state ``s``
    (transport rate neglected: below 1e-5 rad/s for a land vehicle), resolved in
    the vehicle axes ``v_v = mat_vb v_b``; ``w_ib_b`` is the mean compensated rate
    of the last covariance interval.
    """
    lat = s[nk.S_POS]
    c_nb = rot.mat_from_quat(s[nk.S_Q:nk.S_Q + 4])
    v_n = s[nk.S_VEL:nk.S_VEL + 3]
    w_ie = np.array([math.cos(lat), 0.0, -math.sin(lat)]) * EARTH_RATE
    v_b = c_nb.T @ v_n + np.cross(w_ib_b - c_nb.T @ w_ie, wheel)
    return mat_vb @ v_b, mat_vb @ model.H_body_velocity(c_nb, v_n, wheel, w_ib_b)


def _correct_navigator(nav: Navigator, dx: np.ndarray) -> None:
    """:meth:`ErrorModel.correct_navigator` for ``dx[:9]`` through :func:`_correct_nb`.

    Corrects position, velocity and ``q_nb`` of the navigator state, refreshes the
    attitude parameters of its representation and shifts the stored previous
    position/velocity by the same amounts.
    """
    s = nav._state
    d = _correct_nb(s, np.ascontiguousarray(dx[:9]), int(nav._opts[nk.O_REP]),
                    s[nk.S_Y:nk.S_Y + 9])
    s[nk.S_POS_PREV:nk.S_POS_PREV + 3] += d[:3]
    s[nk.S_VEL_PREV:nk.S_VEL_PREV + 3] += d[3:]


def _extrapolate(est: np.ndarray, dt_al: float, a_n: np.ndarray) -> np.ndarray:
    """Move a solution row from the navigator time ``t_n`` to ``t_e = t_n + dt_al``:
    position with ``v dt + a dt^2 / 2``, velocity with ``a dt`` (``a_n`` NED)."""
    est = est.copy()
    r_m, r_n = radii_of_curvature_nb(est[1])
    d = est[4:7] * dt_al + 0.5 * a_n * dt_al * dt_al
    est[1] += d[0] / (r_m + est[3])
    est[2] += d[1] / ((r_n + est[3]) * math.cos(est[1]))
    est[3] -= d[2]
    est[4:7] += a_n * dt_al
    return est


def _smooth_epochs(sm: dict, model: ErrorModel, names: list[str]) -> pd.DataFrame:
    r"""RTS smoothing of the error states over the epoch groups (Rauch, Tung & Striebel 1965).

    Error states are expressed relative to a *reference solution* per epoch
    group ``k``: closed loop, the fed-back solution ``nav_k^+`` (and the
    accumulated sensor estimate); open loop, the free INS. In closed loop the
    filter is reset after each feedback ``dx_k``, so relative to ``nav_k^+``
    the filtered error mean is ``x_{k|k} = 0`` and the predicted mean is
    ``x_{k|k-1} = -dx_k`` (the error of ``nav_k^-`` has prior mean 0 and
    ``e(nav^+) = e(nav^-) - dx``); ``Phi_k`` maps the error of ``nav_k^+`` to
    that of ``nav_{k+1}^-``. The feedback is then a known input of the linear
    model ``e_{k+1} = Phi_k e_k + w_k - dx_{k+1}``, for which the RTS recursion

    .. math:: \hat x_{k|N} = \hat x_{k|k} + C_k (\hat x_{k+1|N} - \hat x_{k+1|k}),
              \quad C_k = P_{k|k} \Phi_k^T P_{k+1|k}^{-1}

    holds unchanged with these means. The smoothed solution is the reference
    corrected by ``x_{k|N}`` (:meth:`ErrorModel.correct`), extrapolated to the
    epoch time like the ``epochs`` rows; smoothed sensor errors are the
    reference sensor estimate plus the sensor part of ``x_{k|N}``.
    """
    from .filters import rts_smoother
    n = len(names)
    N = len(sm["xf"])
    cols = (list(trajectory_frame(np.zeros((0, 14))).columns) + names[9:]
            + [f"sigma_{c}" for c in names])
    if N == 0:
        return pd.DataFrame(columns=cols, index=pd.Index([], name="t", dtype=float))
    xs_s, Ps_s, _ = rts_smoother(np.array(sm["xf"]), np.array(sm["Pf"]), np.array(sm["xp"]),
                                 np.array(sm["Pp"]), np.array(sm["Phi"][1:]).reshape(-1, n, n))
    rows = []
    for k in range(N):
        est = _extrapolate(model.correct(sm["ref"][k], xs_s[k]), sm["dt"][k], sm["acc"][k])
        rows.append(np.r_[est, rot.rph_from_quat(est[7:11])])
    df = trajectory_frame(np.array(rows).reshape(-1, 14))
    sens_s = np.array(sm["sens"])[:, 9:] + xs_s[:, 9:]
    for i, c in enumerate(names[9:]):
        df[c] = sens_s[:, i]
    sig = np.sqrt(np.clip(np.diagonal(Ps_s, axis1=1, axis2=2), 0.0, None))
    for i, c in enumerate(names):
        df[f"sigma_{c}"] = sig[:, i]
    return df


# ----------------------------------------------------------------------------- benchmark
BENCH_CASES = {
    "15": dict(states=15, f_imu=1000.0, dt_cov=0.1, duration=300.0),
    "21": dict(states=21, f_imu=200.0, dt_cov=0.005, duration=300.0),
}


def benchmark_integration(case: str = "15", duration: float | None = None,
                          repeats: int = 3) -> dict[str, Any]:
    """Throughput and memory of :func:`integrate` (for ``strapdown bench``).

    Cases: ``"15"``: 15 states, IMU 1000 Hz, covariance every 0.1 s;
    ``"21"``: 21 states, IMU 200 Hz, covariance at every IMU sample. GNSS
    position and velocity at 1 Hz (two updates per epoch), closed loop, Kalman
    filter. The data are the level, slowly manoeuvring increments of
    :func:`strapdown.motion.synthetic.generate_increments`; the GNSS fixes are the
    navigator's own solution sampled at 1 Hz (so nothing is gated). Kernels
    are compiled before the timing (one short warm-up run).

    Returns
    -------
    dict
        ``case, states, imu_rate, dt_cov, samples, samples_per_s`` (best of
        ``repeats``), ``seconds`` (all runs), ``peak_bytes_per_sample``
        (``tracemalloc`` peak over one run, excluding the input arrays,
        divided by the IMU samples).
    """
    import tracemalloc

    from ..motion.synthetic import PVA0, generate_increments
    if case not in BENCH_CASES:
        raise ValueError(f"case must be one of {', '.join(BENCH_CASES)}; got {case!r}")
    c = BENCH_CASES[case]
    dur = float(duration or c["duration"])
    dt = 1.0 / c["f_imu"]
    n = int(round(dur / dt))
    t, g, a = generate_increments(n, dt)
    ref = Navigator(PVA0, NavigatorConfig(coning_samples=2)).process_arrays(t, g, a)
    tg = np.arange(1.0, t[-1], 1.0)
    k = np.searchsorted(ref[:, 0], tg - 1e-9)
    k = np.minimum(k, len(ref) - 1)
    gnss = pd.DataFrame({"lat": np.degrees(ref[k, 1]), "lon": np.degrees(ref[k, 2]),
                         "alt": ref[k, 3], "VN": ref[k, 4], "VE": ref[k, 5], "VD": ref[k, 6],
                         "sigma_n": 1.5, "sigma_e": 1.5, "sigma_d": 3.0, "sigma_vn": 0.05,
                         "sigma_ve": 0.05, "sigma_vd": 0.05}, index=pd.Index(tg, name="t"))
    cfg = IntegrationConfig(states=c["states"], dt_cov=c["dt_cov"])
    m = int(c["f_imu"] * 5)
    integrate((t[:m], g[:m], a[:m]), gnss.loc[: t[m - 1]], PVA0, cfg)       # warm-up
    times = []
    for _ in range(max(1, int(repeats))):
        tic = _time.perf_counter()
        integrate((t, g, a), gnss, PVA0, cfg)
        times.append(_time.perf_counter() - tic)
    tracemalloc.start()
    integrate((t, g, a), gnss, PVA0, cfg)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return dict(case=case, states=c["states"], imu_rate=c["f_imu"], dt_cov=c["dt_cov"],
                samples=len(t), samples_per_s=len(t) / min(times), seconds=sum(times),
                peak_bytes_per_sample=peak / len(t))
