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
from numpy.typing import NDArray

from .. import earth
from .. import rotation as rot
from ..errors import AlgorithmError, InputError
from ..estimation.integration import IntegrationConfig, IntegrationResult, integrate

__all__ = ["InMotionConfig", "InMotionResult", "InMotionAlignmentError", "inmotion_align"]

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
    """

    speed_threshold: float = 5.0
    level: str = "accelerometers"
    level_window: float = 2.0
    sigma_heading: float = math.radians(10.0)
    sigma_level: float | None = None
    integration: IntegrationConfig = field(default_factory=IntegrationConfig)
    convergence_threshold: float = math.radians(1.0)

    def __post_init__(self) -> None:
        if self.level not in LEVEL_METHODS:
            raise ValueError(f"level must be one of {LEVEL_METHODS}, got {self.level!r}")
        for key in ("speed_threshold", "level_window", "sigma_heading", "convergence_threshold"):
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
    tg = gnss["t"].to_numpy(float) if "t" in gnss.columns else gnss.index.to_numpy(float)
    v = gnss[["VN", "VE", "VD"]].to_numpy(float)
    inside = (tg >= t[0]) & (tg <= t[-1])
    if not inside.any():
        raise InputError("no GNSS epoch inside the IMU time span", file="gnss", column="t")
    speed = np.hypot(v[:, 0], v[:, 1])
    W = float(cfg.level_window) if cfg.level == "accelerometers" else 0.0
    # candidate epochs: a full levelling window of IMU data and GNSS velocity before them
    ok = inside & (tg >= max(t[0], tg[inside][0]) + W) & (speed > cfg.speed_threshold)
    ok &= tg < t[-1]
    if not ok.any():
        vmax = float(speed[inside].max())
        raise InMotionAlignmentError(
            f"in-motion alignment impossible: the GNSS horizontal speed never exceeds "
            f"{cfg.speed_threshold:g} m/s (max {vmax:.3g} m/s over "
            f"[{tg[inside][0]:g}, {tg[inside][-1]:g}] s); the track gives no heading. "
            "Use a stationary alignment or drive faster.")
    ia = int(np.argmax(ok))
    ta = float(tg[ia])
    psi = math.atan2(v[ia, 1], v[ia, 0])
    sv = float(gnss["sigma_vn"].iloc[ia]) if "sigma_vn" in gnss.columns else 0.1
    acfg = cfg.integration
    g0 = 9.80665
    if cfg.level == "accelerometers":
        # mean specific force over (ta - W, ta] from the increments (vectorized sums)
        k0, k1 = np.searchsorted(t, [ta - W, ta], side="right")
        f_b = accel[k0:k1].sum(0) / (t[k1 - 1] - t[k0 - 1])
        v_start = np.array([np.interp(ta - W, tg, v[:, i]) for i in range(3)])
        a_n = (v[ia] - v_start) / W
        c, s = math.cos(psi), math.sin(psi)
        a_b = np.array([c * a_n[0] + s * a_n[1], -s * a_n[0] + c * a_n[1], a_n[2]])
        gp = f_b - a_b
        roll = math.atan2(-gp[1], -gp[2])
        pitch = math.atan2(gp[0], math.hypot(gp[1], gp[2]))
        sig_l = cfg.sigma_level or math.sqrt((acfg.sigma_accel_bias / g0) ** 2
                                             + (math.sqrt(2.0) * sv / (W * g0)) ** 2
                                             + math.radians(0.1) ** 2)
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
                          info=dict(level=cfg.level, track_sigma=sv / float(speed[ia])))
