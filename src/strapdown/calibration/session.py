"""Calibration sessions: the six-position + rotations (or rate-table) run.

The session's IMU data are read by :mod:`strapdown.calibration.session_input` (the
imucal session CSV and any IMU file), its segments by
:mod:`strapdown.calibration.session_segments` (the segments file and its validation
against the data).

:func:`calibrate_session` runs the accelerometer six-position calibration
(:func:`strapdown.calibration.accel.calibrate_accel`), then the gyro bias and
g-sensitivity from the statics and ``K`` from the rotations
(:mod:`strapdown.calibration.gyro`).

References
----------
Thesis section 3.5; Ferraris et al. (1995), "Procedure for effortless in-field
calibration of three-axis rate gyros and accelerometers"; Titterton & Weston
(2004) ch. 8.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..errors import InputError, OptionError
from ..io.imu_csv import ImuData
from .gyro import (calibrate_gyro_rate_table, calibrate_gyro_rotations,
                   gyro_bias_g_sensitivity)
from .model import ImuCalibration
from .session_segments import _AXES, Segment, _interval, validate_segments

__all__ = ["calibrate_session", "static_means", "ACCEL_METHODS", "EARTH_RATE", "LABEL_TOL_DEG"]

#: Accelerometer methods of the session (:func:`strapdown.calibration.accel.calibrate_accel`).
ACCEL_METHODS = ("pairs", "lsq", "norm")
#: Earth rotation rate [rad/s] (WGS-84).
EARTH_RATE = 7.292115e-5
#: Largest angle [deg] between a static pose's labelled up direction and the measured one
#: before the pose is rejected as mislabelled (hand-held poses are a few deg off the axes;
#: a wrong label is 90 or 180 deg off).
LABEL_TOL_DEG = 30.0


def static_means(imu: ImuData, segments: list[Segment]) -> dict[str, NDArray]:
    """Per static segment: mean gyro and accel, their standard errors (white-noise
    assumption: scatter / sqrt(n)), the gyro scatter and the up vector (given or
    inferred from the mean specific force: the axis with the largest |f|, its sign)."""
    st = [s for s in segments if s.kind == "static"]
    g = np.array([imu.gyro[s.start:s.stop].mean(axis=0) for s in st])
    a = np.array([imu.accel[s.start:s.stop].mean(axis=0) for s in st])
    gsd = np.array([imu.gyro[s.start:s.stop].std(axis=0, ddof=1) for s in st])
    asd = np.array([imu.accel[s.start:s.stop].std(axis=0, ddof=1) for s in st])
    n = np.array([s.n for s in st], dtype=float)[:, None]
    up = []
    for s, am in zip(st, a):
        if s.up is not None:
            up.append(s.up)
        else:
            e = np.zeros(3)
            k = int(np.argmax(np.abs(am)))
            e[k] = np.sign(am[k])
            up.append(e)
    return {"names": [s.name for s in st], "gyro": g, "accel": a, "gyro_se": gsd / np.sqrt(n),
            "accel_se": asd / np.sqrt(n), "gyro_std": gsd, "up": np.array(up), "n": n[:, 0]}


def _inflate(cov: NDArray, factor) -> NDArray:
    """Scale the covariance of sensor ``i``'s parameters (row ``i`` of ``K`` and ``G``,
    ``b_i``) by ``max(1, factor_i)^2``."""
    if factor is None:
        return cov
    f = np.maximum(1.0, np.nan_to_num(np.broadcast_to(np.asarray(factor, float), (3,)),
                                      nan=1.0))
    scale = np.r_[np.repeat(f, 3), f, np.repeat(f, 3)][:cov.shape[0]]
    return cov * np.outer(scale, scale)


def calibrate_session(data: ImuData, segments: list[Segment], lat: float | None = None,
                      alt: float = 0.0, *, g_sensitivity: bool = True,
                      source: str | None = None, method: str = "lsq",
                      gyro: bool = True, static_gyro_std: float | None = None,
                      static_accel_std: float | None = None) -> ImuCalibration:
    r"""Calibrate accelerometers and gyros from a session (six statics + rotations, or
    statics + rate dwells).

    1. Accelerometers: the static means ``\bar f_k`` against ``g up_k`` (axis up
       reads ``+g``), ``g`` the normal gravity at ``lat``, ``alt``
       (:func:`strapdown.calibration.accel.local_gravity`) or, for an unknown
       site (``lat=None``), 9.81 m/s^2 -- the normal gravity is 9.780 (equator)
       ... 9.832 (poles), so the scale factors are then uncertain by ±0.3 %.
    2. Gyros, statics: ``b`` (and ``G``) with ``K = I``
       (:func:`~strapdown.calibration.gyro.gyro_bias_g_sensitivity`). With the
       site latitude ``lat`` the vertical Earth rate ``Omega sin(lat)`` along the
       measured up direction of each pose is removed first (the horizontal part
       ``Omega cos(lat)`` needs the heading and stays in: at most 15 deg/h).
       Without the removal the vertical part, proportional to ``f``, goes into
       the diagonal of ``G`` (``Omega sin(lat) / g``, ~5e-6 (rad/s)/(m/s^2) at
       45 deg). It matters for gyros whose bias is known to ~10 deg/h or better
       (tactical and navigation grade: FOG, RLG, high-end MEMS); for consumer
       MEMS (biases and noise of 0.01-1 deg/s = 36-3600 deg/h) it is below the
       noise. Without ``lat`` it is neglected.
    3. Gyros, ``K``: from the three rotations
       (:func:`~strapdown.calibration.gyro.calibrate_gyro_rotations`, noise density
       from the static scatter ``N_i = std_i sqrt(Δt)``), or from rate dwells by
       least squares (:func:`~strapdown.calibration.gyro.calibrate_gyro_rate_table`)
       followed by the static stage with that ``K``.

    ``method``: the accelerometer method (:data:`ACCEL_METHODS`; ``"norm"`` ignores
    the orientation labels and needs >= 9 poses). Before the fit, a static pose whose
    labelled up direction is more than :data:`LABEL_TOL_DEG` from the measured one is
    rejected (wrong label); the fit's own outliers are rejected too. Both are listed
    in ``info["rejected_poses"]`` (index among the statics, name, reason).
    ``gyro=False``: accelerometers only (no rotation or rate segments needed; the
    result's ``gyro`` is None). ``static_gyro_std`` [rad/s], ``static_accel_std``
    [m/s^2]: the scatter limits of a static segment (None: from the data,
    :func:`static_limits`).

    Returns
    -------
    ImuCalibration
        ``accel`` and ``gyro`` calibrations, ``info`` with the method, gravity,
        segments, ``rejected_poses`` and the Earth-rate treatment.
    """
    from .accel import calibrate_accel, local_gravity
    if method not in ACCEL_METHODS:
        raise OptionError(f"accelerometer method must be one of {', '.join(ACCEL_METHODS)}, "
                          f"got {method!r}", "--method")
    limits = {"static_gyro_std": static_gyro_std, "static_accel_std": static_accel_std}
    validate_segments(segments if gyro else [s for s in segments if s.kind == "static"],
                      data, source=source, **limits)
    stat = static_means(data, segments)
    if len(stat["names"]) < 6:
        raise InputError(f"need at least 6 static positions, got {len(stat['names'])} "
                         f"({', '.join(stat['names']) or 'none'})", file=source)
    if lat is None:
        g = 9.81
    else:
        g = float(local_gravity(lat, alt))
    statics = [s for s in segments if s.kind == "static"]
    rejected: list[dict[str, Any]] = []
    keep = np.ones(len(statics), dtype=bool)
    if method != "norm":
        for k, (s, am) in enumerate(zip(statics, stat["accel"])):
            if s.up is None:
                continue
            ang = math.degrees(math.acos(np.clip(s.up @ am / np.linalg.norm(am), -1, 1)))
            if ang > LABEL_TOL_DEG:
                e = np.zeros(3)
                j = int(np.argmax(np.abs(am)))
                e[j] = np.sign(am[j])
                rejected.append({"index": k, "name": s.name, "reason":
                                 f"orientation label says up = {_up_text(s.up)}, the data say "
                                 f"{_up_text(e)} ({ang:.0f} deg apart > {LABEL_TOL_DEG:g}): "
                                 "wrong label"})
                keep[k] = False
    idx = np.flatnonzero(keep)
    f_true = None if method == "norm" else g * stat["up"][idx]
    if method == "norm" and len(idx) < 9:
        raise InputError(f"method 'norm' (orientation-free, 9 parameters) needs at least 9 "
                         f"static poses, this session has {len(idx)}: use --method pairs or "
                         "lsq", file=source)
    # sigma: the white-noise standard error of each mean (scatter / sqrt(n)), then the
    # covariance inflated per sensor by the misfit (Birge ratio sigma_hat > 1). Neither alone
    # is right: six positions leave 2 degrees of freedom per sensor, so a residual-only sigma
    # is often several times too small; the white-noise sigma is far too optimistic for
    # hand-held positions (the example session fits 25-60x worse: positions a few mrad off
    # the axes, bias wander)
    try:
        acc = calibrate_accel(stat["accel"][idx], f_true, g, sigma=stat["accel_se"][idx],
                              method="lsq" if method == "norm" else method)
    except InputError as exc:
        if not rejected:
            raise
        raise InputError(f"{exc.message}; rejected poses: " + "; ".join(
            f"{r['name']}: {r['reason']}" for r in rejected), file=source) from None
    for k in acc.info.get("outliers", []):
        rejected.append({"index": int(idx[k]), "name": statics[idx[k]].name, "reason":
                         f"normalized residual {acc.info['normalized_residuals'][k]:.1f} > "
                         f"{acc.info['threshold']:.3g} (wrong orientation, or motion during "
                         "the static interval)"})
    rejected.sort(key=lambda r: r["index"])
    acc.covariance = _inflate(acc.covariance, acc.info.get("sigma_hat"))
    info: dict[str, Any] = {"gravity_m_s2": g,
                            "gravity_source": "normal gravity at lat" if lat is not None
                            else "9.81 m/s^2 (site latitude unknown)",
                            "accel_method": acc.info["method"],
                            "rejected_poses": rejected,
                            "segments": ", ".join(s.name for s in segments)}
    if data.source:
        info["imu"] = data.source
    if not gyro:
        info["method"] = f"{len(idx)}-position accelerometer calibration ({method})"
        return ImuCalibration(gyro=None, accel=acc, info=info)
    # the g-sensitive term acts on the true specific force: the calibrated accelerometers
    f_corr = acc.correct(stat["accel"])
    dt = _interval(data)
    w_static = stat["gyro"]
    if lat is not None:
        # vertical Earth rate along each pose's measured up direction (module notes)
        up_meas = f_corr / np.linalg.norm(f_corr, axis=1, keepdims=True)
        w_up = EARTH_RATE * math.sin(math.radians(lat))
        w_static = w_static - w_up * up_meas
        info["earth_rate"] = (f"vertical component {math.degrees(w_up) * 3600:.2f} deg/h "
                              "removed from the static "
                              f"poses (lat {lat:g} deg); horizontal part (heading unknown) "
                              "neglected")
    else:
        info["earth_rate"] = "neglected (no --lat)"
    stage2 = gyro_bias_g_sensitivity(w_static, f_corr, None, None, sigma=stat["gyro_se"],
                                     g_sensitivity=g_sensitivity)
    # the white-noise sigma ignores bias instability: inflate by the residual misfit
    # (Birge ratio sigma0 > 1) so that the covariance is not optimistic
    stage2.covariance = _inflate(stage2.covariance, stage2.info["sigma0"])
    # white rate noise density from the static scatter (pooled over the positions)
    N = np.sqrt(np.mean(stat["gyro_std"] ** 2, axis=0) * dt)
    stage2.info["noise_density"] = N
    rots = [s for s in segments if s.kind == "rotation"]
    rates = [s for s in segments if s.kind == "rate"]
    if rots:
        if len(rots) != 3:
            raise InputError(f"need three rotations (about x, y and z), got {len(rots)}",
                             file=source)
        # re-check the turns with the static bias, then find each axis
        validate_segments(segments, data, source=source, bias=stage2.bias, **limits)
        axes = [s.axis if s.axis is not None
                else int(np.argmax(np.abs(s.extra["integrated_deg"]))) for s in rots]
        if sorted(axes) != [0, 1, 2]:
            raise InputError("the three rotations must be about x, y and z; got "
                             + ", ".join(f"{s.name} about {_AXES[a]}" for s, a in zip(rots, axes)),
                             file=source)
        f_rot = np.array([acc.correct(data.accel[s.start:s.stop]).mean(axis=0) for s in rots])
        angles = None if all(s.angle is None for s in rots) else np.array(
            [s.angle if s.angle is not None
             else np.sign(s.extra["integrated_deg"][a]) * 2 * np.pi
             for s, a in zip(rots, axes)])
        gyro = calibrate_gyro_rotations([data.gyro[s.start:s.stop] for s in rots], dt, stage2,
                                        axes=axes, angles=angles, f_rotation=f_rot)
        gyro.info["rotations"] = [s.name for s in rots]
    elif rates:
        w_mean = np.array([data.gyro[s.start:s.stop].mean(axis=0) for s in rates])
        se = np.array([data.gyro[s.start:s.stop].std(axis=0, ddof=1) / math.sqrt(s.n)
                       for s in rates])
        stage1 = calibrate_gyro_rate_table(w_mean, np.array([s.rate for s in rates]),
                                           sigma=se)
        gyro = gyro_bias_g_sensitivity(w_static, f_corr, None, stage1.matrix,
                                       sigma=stat["gyro_se"], g_sensitivity=g_sensitivity,
                                       k_covariance=stage1.covariance[:9, :9])
        gyro.info["stage1"] = {k: stage1.info[k] for k in ("method", "outliers",
                                                            "residual_rms")}
    else:
        raise InputError("no rotation or rate segments: the gyro scale factors cannot be "
                         "determined", file=source)
    info["method"] = (f"{len(idx)}-position accelerometer ({method}) + "
                      + ("rotation" if rots else "rate-table") + " gyro calibration")
    return ImuCalibration(gyro=gyro, accel=acc, info=info)


def _up_text(e: NDArray) -> str:
    k = int(np.argmax(np.abs(e)))
    if abs(abs(e[k]) - 1) < 1e-9:
        return ("+" if e[k] > 0 else "-") + _AXES[k]
    return "[" + ", ".join(f"{x:.2f}" for x in e) + "]"
