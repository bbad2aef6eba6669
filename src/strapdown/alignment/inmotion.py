r"""In-motion alignment of a land-vehicle INS from GNSS velocity (no stop required).

A vehicle that never stands still cannot be aligned by gyrocompassing, and a
MEMS gyro cannot sense the Earth rate anyway. For a car the body x axis points
along the velocity (no side slip, small mounting), so the GNSS track gives the
heading once the speed is high enough for the velocity direction to be
well defined (Groves 2nd ed., sec. 5.6.3 "alignment in motion" and 14.4.2;
Titterton & Weston 2nd ed., sec. 10.5):

.. math:: \psi_0 = \operatorname{atan2}(v_E, v_N), \qquad
          \sigma_{\psi,track} \approx \sigma_v / |v_h| .

Levelling (``level="accelerometers"``, the default): the accelerometers
averaged over a window ``W`` before the alignment epoch, with the vehicle's own
acceleration taken out using the GNSS velocity difference over the same window
resolved in the (level) track frame,

.. math:: \bar a_n = \frac{v(t_a) - v(t_a - W)}{W}, \quad
          a_x = \cos\psi\,\bar a_N + \sin\psi\,\bar a_E, \quad
          a_y = -\sin\psi\,\bar a_N + \cos\psi\,\bar a_E, \quad a_z = \bar a_D,

    g' = \bar f_b - a, \quad \text{roll} = \operatorname{atan2}(-g'_y, -g'_z),
    \quad \text{pitch} = \operatorname{atan2}(g'_x, \sqrt{g'^2_y + g'^2_z})

(eq. 2.32-2.33 of the thesis with ``f = a - g``; the tilt's effect on the
resolution of ``a`` is second order). Its σ is set from the accelerometer bias
σ and the differentiated GNSS velocity noise, ``sqrt((b_a/g)^2 + (sqrt(2)
σ_v / (W g))^2)``, plus 0.1 deg for what the model leaves out (suspension pitch
and roll). ``level="assume_level"`` sets roll = pitch = 0 with σ 2 deg (a road
vehicle on roads of up to ~3 % grade).

Hand-over: the navigator starts at the first IMU sample after the alignment
epoch with the GNSS position (antenna minus ``C_nb l``) and velocity and this
attitude, and :func:`strapdown.estimation.integration.integrate` runs with the
initial attitude σ ``(σ_level, σ_level, σ_heading)``; ``σ_heading`` is large
(default 10 deg: it must cover side slip in a turn and the body-to-vehicle
mounting yaw, neither of which the track sees). The heading then converges in
the filter through the turns and accelerations (the heading error makes a
horizontal velocity error ``f_n x phi`` only when the vehicle accelerates).

The convergence is reported per GNSS epoch: heading σ, and with a truth
trajectory the heading error; :attr:`InMotionResult.convergence_time` is the
first time from which the σ stays below ``convergence_threshold``.

If the horizontal speed never exceeds ``speed_threshold`` the track is not a
heading and :class:`InMotionAlignmentError` is raised (with the largest speed
seen).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from .. import earth
from .. import rotation as rot
from ..errors import AlgorithmError, InputError
from ..estimation.integration import IntegrationConfig, IntegrationResult, integrate

__all__ = ["InMotionConfig", "InMotionResult", "InMotionAlignmentError", "inmotion_align",
           "GnssTrack", "gnss_track", "smoothed_rate", "motion_epochs", "level_in_motion"]

LEVEL_METHODS = ("accelerometers", "assume_level")


class InMotionAlignmentError(AlgorithmError):
    """The drive does not allow an in-motion alignment (speed never above the threshold)."""


@dataclass(frozen=True)
class InMotionConfig:
    """Options of :func:`inmotion_align` (SI units, radians).

    Parameters
    ----------
    speed_threshold
        Horizontal GNSS speed [m/s] above which the track is taken as the
        heading (at 5 m/s a 0.05 m/s velocity noise is 0.6 deg of track).
    level
        ``"accelerometers"`` (averaged, vehicle acceleration removed with the
        GNSS velocity) or ``"assume_level"`` (roll = pitch = 0).
    level_window
        Averaging window ``W`` [s] of the accelerometer levelling.
    sigma_heading
        Initial heading σ handed to the filter [rad] (large: side slip, mounting).
    sigma_level
        Initial roll / pitch σ [rad]; None: from the module formula
        (accelerometers) or 2 deg (assume_level).
    integration
        :class:`IntegrationConfig` of the following INS/GNSS filter (its
        ``sigma_att`` is replaced; ``sigma_pos``/``sigma_vel`` too, from the
        GNSS σ at the alignment epoch).
    convergence_threshold
        Heading σ [rad] that defines :attr:`InMotionResult.convergence_time`.
    max_turn_rate
        Largest GNSS course rate and IMU rate norm [rad/s] over the window
        before the alignment epoch (default 3 deg/s: a 28 deg/s turn made the
        first in-motion alignment on the Kingston drive 8 deg off in pitch).
    max_acceleration
        Largest GNSS horizontal acceleration [m/s²] over that window.
    level_floor
        Floor of the in-motion levelling σ [rad] (suspension, mounting).
    """

    speed_threshold: float = 5.0
    level: str = "accelerometers"
    level_window: float = 2.0
    sigma_heading: float = math.radians(10.0)
    sigma_level: float | None = None
    integration: IntegrationConfig = field(default_factory=IntegrationConfig)
    convergence_threshold: float = math.radians(1.0)
    max_turn_rate: float = math.radians(3.0)
    max_acceleration: float = 1.0
    level_floor: float = math.radians(0.2)

    def __post_init__(self) -> None:
        if self.level not in LEVEL_METHODS:
            raise ValueError(f"level must be one of {LEVEL_METHODS}, got {self.level!r}")
        for key in ("speed_threshold", "level_window", "sigma_heading", "convergence_threshold",
                    "max_turn_rate", "max_acceleration"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{key} must be finite and > 0, got {v!r}")
        if self.sigma_level is not None and not self.sigma_level > 0:
            raise ValueError("sigma_level must be > 0")


@dataclass
class InMotionResult:
    """Output of :func:`inmotion_align`.

    Attributes
    ----------
    t_align : float
        GNSS epoch of the alignment [s].
    speed_align : float
        Horizontal speed there [m/s].
    roll, pitch, heading : float
        Initial attitude handed over [rad].
    sigma_level, sigma_heading : float
        Initial σ handed over [rad].
    pva0 : dict
        Navigator start state (degrees) at ``t_start``.
    t_start : float
        IMU time at which the navigator starts.
    integration : IntegrationResult
        The INS/GNSS run from ``t_start``.
    convergence : DataFrame
        Per GNSS epoch (index ``t``): ``heading`` [rad, estimate],
        ``sigma_heading`` [rad]; with a truth ``heading_error`` [rad]
        (estimate minus truth, wrapped).
    convergence_time : float
        First time [s, since ``t_align``] from which ``sigma_heading`` stays
        below the threshold (NaN if never).
    error_convergence_time : float
        Same for ``|heading_error|`` (NaN without truth or if never).
    """

    t_align: float
    speed_align: float
    roll: float
    pitch: float
    heading: float
    sigma_level: float
    sigma_heading: float
    pva0: dict
    t_start: float
    integration: IntegrationResult
    convergence: pd.DataFrame
    convergence_time: float
    error_convergence_time: float = math.nan
    info: dict = field(default_factory=dict)


def _imu_arrays(imu: Any) -> tuple[NDArray, NDArray, NDArray]:
    if isinstance(imu, pd.DataFrame):
        t = imu["t"].to_numpy(float) if "t" in imu.columns else imu.index.to_numpy(float)
        return (t, imu[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(float),
                imu[["dv_x", "dv_y", "dv_z"]].to_numpy(float))
    t, g, a = (np.asarray(x, float) for x in imu)
    return t.reshape(-1), g.reshape(-1, 3), a.reshape(-1, 3)


def _stays_below(t: NDArray, x: NDArray, thr: float) -> float:
    """First ``t`` from which ``x <= thr`` holds to the end (NaN if the last value is above)."""
    above = np.flatnonzero(~(x <= thr))
    if len(above) == 0:
        return float(t[0])
    if above[-1] == len(x) - 1:
        return math.nan
    return float(t[above[-1] + 1])


# ----------------------------------------------------------------------------- building blocks
@dataclass(frozen=True)
class GnssTrack:
    """Per-epoch GNSS quantities used by the in-motion alignment (SI, radians).

    Attributes
    ----------
    t : ndarray (n,)
        Epochs [s].
    lat, lon : ndarray (n,)
        [rad]; ``alt`` [m].
    vel : ndarray (n, 3)
        NED velocity [m/s] (from the fixes, or a least-squares line through
        the positions of the ``velocity_window`` around each epoch).
    sigma_pos : ndarray (n, 3)
        NED position σ [m].
    sigma_vel : ndarray (n,)
        Horizontal velocity σ per axis [m/s].
    speed, course : ndarray (n,)
        Horizontal speed [m/s] and course ``atan2(v_E, v_N)`` [rad].
    source : str
        ``"velocity"`` or ``"positions"``.
    """

    t: NDArray
    lat: NDArray
    lon: NDArray
    alt: NDArray
    vel: NDArray
    sigma_pos: NDArray
    sigma_vel: NDArray
    speed: NDArray
    course: NDArray
    source: str


def gnss_track(gnss: pd.DataFrame, *, velocity_window: float = 3.0,
               default_sigma_pos: float = 3.0, default_sigma_vel: float = 0.1) -> GnssTrack:
    r"""Positions, velocities and their σ per GNSS epoch.

    Without ``VN, VE, VD`` (or when they are differences of the positions) the
    velocity at epoch ``k`` is the slope of a
    least-squares line through the NED displacements of the fixes within
    ``±velocity_window/2`` (at least the two neighbours),
    ``v = \sum (t_i - \bar t) d_i / \sum (t_i - \bar t)^2`` with
    ``σ_v = σ_p / sqrt(\sum (t_i - \bar t)^2)`` (the straight-line model is
    what the alignment needs anyway: no turn, small acceleration).

    Raises
    ------
    InputError
        Missing ``lat, lon, alt``, no fix, non-increasing ``t``, one fix without
        ``VN, VE, VD`` (its velocity cannot be derived).
    """
    miss = [c for c in ("lat", "lon", "alt") if c not in gnss.columns]
    if miss:
        raise InputError(f"GNSS fixes need lat, lon, alt; '{miss[0]}' is missing", file="gnss",
                         column=miss[0])
    tg = gnss["t"].to_numpy(float) if "t" in gnss.columns else gnss.index.to_numpy(float)
    has_vel = all(c in gnss.columns for c in ("VN", "VE", "VD"))
    name = str(gnss.attrs.get("source") or "gnss")
    if len(tg) == 0 or not np.all(np.diff(tg) > 0):
        raise InputError("GNSS needs fixes with strictly increasing t", file=name, column="t")
    if len(tg) < 2 and not has_vel:      # one fix with VN, VE, VD: its velocity is measured
        raise InputError("one GNSS fix without VN, VE, VD columns: its velocity needs >= 2 "
                         "fixes (or give the velocity columns)", file=name, column="t")
    lat = np.radians(gnss["lat"].to_numpy(float))
    lon = np.radians(gnss["lon"].to_numpy(float))
    alt = gnss["alt"].to_numpy(float)
    sp = np.column_stack([gnss[c].to_numpy(float) if c in gnss.columns
                          else np.full(len(tg), default_sigma_pos)
                          for c in ("sigma_n", "sigma_e", "sigma_d")])
    if has_vel and (len(tg) < 2 or not _differenced(gnss, tg)):
        vel = gnss[["VN", "VE", "VD"]].to_numpy(float)
        sv = (np.hypot(gnss["sigma_vn"].to_numpy(float), gnss["sigma_ve"].to_numpy(float))
              / math.sqrt(2.0) if {"sigma_vn", "sigma_ve"} <= set(gnss.columns)
              else np.full(len(tg), default_sigma_vel))
        source = "velocity"
    else:
        r_m, r_n = earth.radii_of_curvature(lat[0])
        d = np.column_stack([(lat - lat[0]) * (float(r_m) + alt),
                             (lon - lon[0]) * (float(r_n) + alt) * np.cos(lat), alt[0] - alt])
        half = 0.5 * float(velocity_window)
        lo = np.minimum(np.searchsorted(tg, tg - half, side="left"), np.arange(len(tg)) - 1)
        hi = np.maximum(np.searchsorted(tg, tg + half, side="right"), np.arange(len(tg)) + 2)
        lo, hi = np.clip(lo, 0, len(tg) - 2), np.clip(hi, 2, len(tg))
        # windowed sums by cumulative sums (no per-epoch loop)
        c1 = np.r_[0.0, np.cumsum(tg - tg[0])]
        c2 = np.r_[0.0, np.cumsum((tg - tg[0]) ** 2)]
        cd = np.vstack([np.zeros(3), np.cumsum(d, axis=0)])
        ctd = np.vstack([np.zeros(3), np.cumsum((tg - tg[0])[:, None] * d, axis=0)])
        m = (hi - lo).astype(float)
        st, stt = c1[hi] - c1[lo], c2[hi] - c2[lo]
        sxx = stt - st ** 2 / m
        vel = ((ctd[hi] - ctd[lo]) - st[:, None] * (cd[hi] - cd[lo]) / m[:, None]) / sxx[:, None]
        sv = np.hypot(sp[:, 0], sp[:, 1]) / math.sqrt(2.0) / np.sqrt(sxx)
        source = "positions"
    speed = np.hypot(vel[:, 0], vel[:, 1])
    return GnssTrack(tg, lat, lon, alt, vel, sp, sv, speed, np.arctan2(vel[:, 1], vel[:, 0]),
                     source)


def _differenced(gnss: pd.DataFrame, tg: NDArray) -> bool:
    """The GNSS velocity is a difference of its positions
    (:func:`strapdown.estimation.aids.velocity_is_differenced`): then the positions'
    own line fit is used, whose noise is not that of a 2-epoch difference."""
    from ..estimation.aids import velocity_is_differenced
    if not {"sigma_vn", "sigma_ve"} <= set(gnss.columns):
        return False
    g = {c: gnss[c].to_numpy(float) for c in ("lat", "lon", "alt", "VN", "VE", "sigma_vn",
                                              "sigma_ve")}
    g["t"] = tg
    return velocity_is_differenced(g)


def _wrap(a: NDArray) -> NDArray:
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


def smoothed_rate(t: NDArray, dtheta: NDArray, span: float = 0.5) -> NDArray:
    """Angular rate [rad/s] averaged over ``span`` seconds ending at each sample (cumsums)."""
    c = np.vstack([np.zeros(3), np.cumsum(dtheta[1:], axis=0)])          # c[i] = angle at t[i]
    k0 = np.searchsorted(t, t - span, side="left")
    dt = np.maximum(t - t[k0], 1e-12)
    out = (c - c[k0]) / dt[:, None]
    out[0] = out[1] if len(t) > 1 else 0.0
    return out


def motion_epochs(track: GnssTrack, t: NDArray, dtheta: NDArray, *, speed_threshold: float,
                  max_turn_rate: float, max_acceleration: float, window: float,
                  gyro_bias: ArrayLike = 0.0, gyro_allowance: float = 0.0,
                  t_min: float | None = None) -> tuple[NDArray, dict[str, NDArray]]:
    r"""GNSS epochs where the track is a heading and the accelerometers can level.

    Epoch ``k`` qualifies when, over ``[t_k - window, t_k]`` (the GNSS epochs
    in it and the IMU samples in it):

    - every horizontal speed is above ``speed_threshold`` (the course is
      defined: σ_course = σ_v / speed);
    - the GNSS course rate between successive epochs,
      ``|wrap(χ_{i} - χ_{i-1})| / Δt``, stays below ``max_turn_rate``;
    - the IMU rate averaged over 1 s, bias ``gyro_bias`` removed, has a norm
      below ``max_turn_rate + gyro_allowance`` (turns, and also pitching and
      rolling, which would spoil the levelling; 1 s averages out a walker's
      or an engine's periodic sway above 1 Hz);
    - the GNSS horizontal acceleration ``|Δv_h| / Δt`` stays below
      ``max_acceleration``;
    - a full window of IMU data and fixes exists before ``t_k`` (and
      ``t_k - window >= t_min``).

    Returns
    -------
    ok : ndarray of bool (n,)
    measured : dict
        Per epoch: ``speed_min`` [m/s], ``course_rate_max``, ``imu_rate_max``
        [rad/s], ``accel_max`` [m/s²] over the window (NaN where undefined).
    """
    tg, n = track.t, len(track.t)
    dtg = np.diff(tg)
    spd = track.speed
    both = (spd[1:] > 0.5 * speed_threshold) & (spd[:-1] > 0.5 * speed_threshold)
    crate = np.where(both, np.abs(_wrap(np.diff(track.course))) / dtg, np.inf)
    acc = np.hypot(*(np.diff(track.vel[:, :2], axis=0) / dtg[:, None]).T)
    w = smoothed_rate(t, dtheta, 1.0) - np.broadcast_to(np.asarray(gyro_bias, float), (3,))
    wn = np.linalg.norm(w, axis=1)
    start = tg - float(window)
    j = np.searchsorted(tg, start - 1e-9, side="left")        # first epoch in the window
    valid = (start >= max(tg[0], t[0]) - 1e-9) & (tg <= t[-1]) & (j < np.arange(n))
    if t_min is not None:
        valid &= start >= float(t_min) - 1e-9
    speed_min = np.full(n, np.nan)
    cmax = np.full(n, np.nan)
    amax = np.full(n, np.nan)
    imax = np.full(n, np.nan)
    idx = np.flatnonzero(valid)
    if idx.size:
        # window reductions over the epoch intervals (j .. k] and samples (i0 .. i1]
        speed_min[idx] = [spd[j[k]:k + 1].min() for k in idx]
        cmax[idx] = [crate[j[k]:k].max() for k in idx]
        amax[idx] = [acc[j[k]:k].max() for k in idx]
        i0 = np.searchsorted(t, start[idx], side="left")
        i1 = np.searchsorted(t, tg[idx], side="right")
        imax[idx] = [wn[a:b].max() if b > a else np.nan for a, b in zip(i0, i1)]
    ok = (valid & (speed_min > speed_threshold) & (cmax < max_turn_rate)
          & (imax < max_turn_rate + gyro_allowance) & (amax < max_acceleration))
    return ok, dict(speed_min=speed_min, course_rate_max=cmax, imu_rate_max=imax,
                    accel_max=amax)


def level_in_motion(t: NDArray, dtheta: NDArray, dv: NDArray, track: GnssTrack, k: int,
                    window: float, heading: float, *, gyro_bias: ArrayLike = 0.0,
                    accel_bias: float = 0.05, vrw: float | None = None,
                    floor: float = math.radians(0.2)) -> tuple[float, float, float, dict]:
    r"""Roll and pitch at GNSS epoch ``k`` from the accelerometers, vehicle acceleration removed.

    Over the GNSS interval ``(t_j, t_k]`` (``t_j`` the first epoch at or
    after ``t_k - window``), the specific force is summed in the body frame
    at ``t_k`` (each increment rotated by the gyro angle to ``t_k``,
    ``C_{b_k b_i} = \exp(-[θ_i \times])``, ``θ_i = \sum_{m>i}^{k} (δθ_m - b_g Δt)``)
    and the mean acceleration ``\bar a_n = (v_k - v_j) / (t_k - t_j)`` (exact
    for the mean over the same interval) is resolved in that frame with the
    current roll, pitch (two fixed-point passes) and the track heading:

    .. math:: -g_b = \bar f_b - C_{bn} \bar a_n, \quad
              \text{roll} = \operatorname{atan2}(g'_y... )

    i.e. ``roll = atan2(-g'_y, -g'_z)``, ``pitch = atan2(g'_x, hypot(g'_y, g'_z))``
    with ``g' = \bar f_b - C_{bn}\bar a_n`` (Groves 2nd ed. sec. 5.6.2 with the
    vehicle acceleration from GNSS, sec. 14.4.2).

    σ (honest, independent terms added in quadrature): accelerometer bias
    ``b_a / g``; accelerometer noise ``VRW / sqrt(T) / g``; the differenced
    GNSS velocity ``sqrt(2) σ_v / (T g)``; the mismatch of ``|g'|`` against
    the normal gravity, ``||g'| - g| / g`` (unmodelled acceleration shows up
    there); and ``floor`` (suspension pitch/roll, mounting).

    Returns
    -------
    roll, pitch, sigma : float
        [rad].
    info : dict
        ``t0, t1, g_mismatch, a_n`` and the σ terms.
    """
    tg = track.t
    tk = float(tg[k])
    j = int(np.searchsorted(tg, tk - window - 1e-9, side="left"))
    j = min(j, k - 1)
    tj = float(tg[j])
    i0 = int(np.searchsorted(t, tj, side="right"))          # samples with interval in (tj, tk]
    i1 = int(np.searchsorted(t, tk, side="right"))
    if i1 - i0 < 2:
        raise InMotionAlignmentError(f"fewer than 2 IMU samples in ({tj:g}, {tk:g}] s")
    T = float(t[i1 - 1] - t[i0 - 1])
    dth = dtheta[i0:i1] - np.broadcast_to(np.asarray(gyro_bias, float), (3,)) * \
        np.diff(t[i0 - 1:i1])[:, None]
    # rotation from body i to body k: remaining angle after sample i
    theta = np.cumsum(dth[::-1], axis=0)[::-1] - dth
    f_b = np.einsum("nij,nj->i", rot.mat_from_rotvec(-theta), dv[i0:i1]) / T
    a_n = (track.vel[k] - track.vel[j]) / (tk - tj)
    lat = float(track.lat[k])
    g = float(earth.normal_gravity(lat, float(track.alt[k])))
    roll = pitch = 0.0
    for _ in range(3):
        c_nb = rot.mat_from_rph(roll, pitch, heading)
        gp = f_b - c_nb.T @ a_n
        roll = math.atan2(-gp[1], -gp[2])
        pitch = math.atan2(gp[0], math.hypot(gp[1], gp[2]))
    sv = float(track.sigma_vel[k])
    terms = {"accel_bias": accel_bias / g,
             "accel_noise": 0.0 if vrw is None else float(vrw) / math.sqrt(T) / g,
             "gnss_velocity": math.sqrt(2.0) * sv / (T * g),
             "g_mismatch": abs(float(np.linalg.norm(gp)) - g) / g,
             "floor": float(floor)}
    sigma = math.sqrt(sum(v * v for v in terms.values()))
    return roll, pitch, sigma, dict(t0=tj, t1=tk, a_n=a_n.tolist(),
                                    sigma_terms_deg={k2: math.degrees(v)
                                                     for k2, v in terms.items()})


def inmotion_align(imu: Any, gnss: pd.DataFrame, config: InMotionConfig | None = None,
                   truth: pd.DataFrame | None = None) -> InMotionResult:
    """Align in motion from the GNSS track and hand over to :func:`integrate`.

    Parameters
    ----------
    imu
        ``(t, dtheta, dv)`` increments (FRD) or an increments DataFrame.
    gnss
        GNSS fixes (index or column ``t``) with ``lat, lon, alt``, ``VN, VE,
        VD`` and their σ columns (the :func:`integrate` format).
    config
        :class:`InMotionConfig`.
    truth
        Optional truth trajectory (index ``t``, ``heading`` [deg]) at the
        GNSS epochs or denser (interpolated) to report the heading error.

    Returns
    -------
    InMotionResult

    Raises
    ------
    InMotionAlignmentError
        The horizontal speed never exceeds ``speed_threshold`` (after the
        first levelling window).
    InputError
        GNSS without velocity columns, or no GNSS epoch inside the IMU span.
    """
    cfg = config or InMotionConfig()
    t, gyro, accel = _imu_arrays(imu)
    if len(t) < 2 or np.any(np.diff(t) <= 0):
        raise InputError("IMU needs >= 2 samples with increasing t")
    need = ["lat", "lon", "alt", "VN", "VE", "VD"]
    missing = [c for c in need if c not in gnss.columns]
    if missing:
        raise InputError(f"in-motion alignment needs GNSS {', '.join(missing)}", file="gnss",
                         column=missing[0])
    track = gnss_track(gnss)
    tg, v, speed = track.t, track.vel, track.speed
    inside = (tg >= t[0]) & (tg <= t[-1])
    if not inside.any():
        raise InputError("no GNSS epoch inside the IMU time span", file="gnss", column="t")
    W = float(cfg.level_window)
    ok, measured = motion_epochs(track, t, gyro, speed_threshold=cfg.speed_threshold,
                                 max_turn_rate=cfg.max_turn_rate,
                                 max_acceleration=cfg.max_acceleration, window=W)
    if not ok.any():
        vmax = float(speed[inside].max())
        if vmax <= cfg.speed_threshold:
            raise InMotionAlignmentError(
                f"in-motion alignment impossible: the GNSS horizontal speed never exceeds "
                f"{cfg.speed_threshold:g} m/s (max {vmax:.3g} m/s over "
                f"[{tg[inside][0]:g}, {tg[inside][-1]:g}] s); the track gives no heading. "
                "Use a stationary alignment or drive faster.")
        raise InMotionAlignmentError(
            f"in-motion alignment impossible: no {W:g} s stretch above "
            f"{cfg.speed_threshold:g} m/s without turning (course and IMU rate < "
            f"{math.degrees(cfg.max_turn_rate):g} deg/s) or accelerating (< "
            f"{cfg.max_acceleration:g} m/s^2); drive straight for a few seconds")
    ia = int(np.argmax(ok))
    ta = float(tg[ia])
    psi = float(track.course[ia])
    sv = float(track.sigma_vel[ia])
    acfg = cfg.integration
    lev_info: dict = {}
    if cfg.level == "accelerometers":
        roll, pitch, sig_lm, lev_info = level_in_motion(
            t, gyro, accel, track, ia, W, psi, accel_bias=acfg.sigma_accel_bias, vrw=acfg.vrw,
            floor=cfg.level_floor)
        sig_l = cfg.sigma_level or sig_lm
    else:
        roll = pitch = 0.0
        sig_l = cfg.sigma_level or math.radians(2.0)
    sig_h = float(cfg.sigma_heading)

    # navigator start: first IMU sample at or after ta; GNSS antenna -> IMU with C_nb l,
    # position carried over the (sub-sample) gap with the GNSS velocity
    ks = int(np.searchsorted(t, ta - 1e-9))
    if ks >= len(t) - 1:
        raise InMotionAlignmentError("alignment epoch at the end of the IMU record")
    c_nb = rot.mat_from_rph(roll, pitch, psi)
    lever = np.broadcast_to(np.asarray(acfg.lever_arm, float), (3,))
    d = v[ia] * (t[ks] - ta) - c_nb @ lever
    lat = math.radians(float(gnss["lat"].iloc[ia]))
    h = float(gnss["alt"].iloc[ia])
    r_m, r_n = (float(x) for x in earth.radii_of_curvature(lat))
    pva0 = dict(lat=math.degrees(lat + d[0] / (r_m + h)),
                lon=float(gnss["lon"].iloc[ia]) + math.degrees(d[1] / ((r_n + h) * math.cos(lat))),
                alt=h - d[2], VN=v[ia, 0], VE=v[ia, 1], VD=v[ia, 2],
                roll=math.degrees(roll), pitch=math.degrees(pitch), heading=math.degrees(psi))
    sp = [float(gnss[c].iloc[ia]) if c in gnss.columns else 3.0
          for c in ("sigma_n", "sigma_e", "sigma_d")]
    icfg = replace(acfg, sigma_att=(sig_l, sig_l, sig_h), sigma_pos=tuple(sp),
                   sigma_vel=max(sv, 0.02) * 2.0)
    after = (tg > t[ks]) & (tg <= t[-1])
    gsub = gnss.loc[after] if "t" not in gnss.columns else gnss[after]
    res = integrate((t[ks:], gyro[ks:], accel[ks:]), gsub, pva0, icfg)

    te = res.epochs.index.to_numpy(float)
    conv = pd.DataFrame({"heading": np.radians(res.epochs["heading"].to_numpy(float)),
                         "sigma_heading": res.sigma["att_d"].to_numpy(float)},
                        index=pd.Index(te, name="t"))
    t_conv = _stays_below(te, conv["sigma_heading"].to_numpy(), cfg.convergence_threshold)
    t_err = math.nan
    if truth is not None:
        tt = truth["t"].to_numpy(float) if "t" in truth.columns else truth.index.to_numpy(float)
        # unwrap before interpolating so that +-180 deg crossings interpolate correctly
        hd = np.unwrap(np.radians(truth["heading"].to_numpy(float)))
        err = conv["heading"].to_numpy() - np.interp(te, tt, hd)
        conv["heading_error"] = (err + np.pi) % (2 * np.pi) - np.pi
        t_err = _stays_below(te, np.abs(conv["heading_error"].to_numpy()),
                             cfg.convergence_threshold)
    return InMotionResult(t_align=ta, speed_align=float(speed[ia]), roll=roll, pitch=pitch,
                          heading=psi, sigma_level=sig_l, sigma_heading=sig_h, pva0=pva0,
                          t_start=float(t[ks]), integration=res, convergence=conv,
                          convergence_time=t_conv - ta, error_convergence_time=t_err - ta,
                          info=dict(level=cfg.level, track_sigma=sv / float(speed[ia]),
                                    levelling=lev_info,
                                    window={k: float(x[ia]) for k, x in measured.items()}))
