"""``strapdown calibrate multi-position``: a MEMS IMU calibrated without a turntable.

The protocol of Tedaldi, Pretto and Menegatti (ICRA 2014): a static start
(about 30 s), then 10-40 static poses in arbitrary orientations, the IMU
turned by hand between them. :func:`run_multi_position`

1. reads the record (any format of :func:`strapdown.io.load.load_imu`, or an
   imucal session; units declared with ``--accel-unit``/``--gyro-unit``, counts
   as ``counts:16384/g``);
2. finds the static intervals from the data
   (:func:`strapdown.calibration.static_detect.detect_static_intervals`:
   threshold from the initial static interval, gyro limits from the data);
3. calibrates the accelerometers by the norm method, no orientations needed
   (:func:`strapdown.calibration.multi_position.calibrate_accel_norm`; each pose
   weighted by the standard error of its ``|f|``, from its own scatter);
4. calibrates the gyros from the rotations between consecutive poses
   (:func:`~strapdown.calibration.multi_position.calibrate_gyro_between_poses`;
   the vertical Earth rate removed with ``lat``), unless ``gyro=False``;
5. writes the calibration TOML (:func:`strapdown.calibration.model.save_calibration`).

The summary lists the intervals found with their statistics, every rejected pose
or transition by index and reason, every coefficient with its σ, and the checks:
``| |f| - g |`` per pose before and after, and the gravity-direction residual of
every transition [deg].
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..calibration.accel import local_gravity
from ..calibration.model import ImuCalibration, save_calibration
from ..calibration.multi_position import calibrate_accel_norm, calibrate_gyro_between_poses
from ..calibration.session_input import read_calibration_input
from ..calibration.static_detect import detect_static_intervals
from ..errors import InputError, OptionError

__all__ = ["STANDARD_GRAVITY_SITE", "run_multi_position"]

#: Gravity [m/s^2] used without a site latitude (as ``calibrate session``).
STANDARD_GRAVITY_SITE = 9.81


#: Sliding window [s] of the static detector (its default), the shortest --init-static.
DETECTION_WINDOW = 1.0


def _check_init_static(init_static: float, t: np.ndarray) -> None:
    """``--init-static`` must hold at least one detection window and fit in the record."""
    span = float(t[-1] - t[0])
    if not (math.isfinite(init_static) and DETECTION_WINDOW <= init_static <= span):
        raise OptionError(f"expected an initial static length in [{DETECTION_WINDOW:g}, "
                          f"{span:g}] s (one detection window .. the record), got "
                          f"{float(init_static)!r}", "--init-static")


def _triad(result) -> dict[str, Any]:
    c = result.calibration
    return {"matrix": c.matrix, "bias": c.bias, "sigma": c.sigma, "model": result.model,
            "method": c.info.get("method", result.model),
            "coefficients": result.report().to_dict(orient="records")}


def run_multi_position(imu_path: str | Path, out: str | Path | None = None, *,
                       lat: float | None = None, alt: float = 0.0,
                       gravity: float | None = None, rate: float | None = None,
                       accel_unit: str | None = None, gyro_unit: str | None = None,
                       model: str = "triangular", gyro: bool = True,
                       init_static: float | None = None, min_duration: float | None = None
                       ) -> dict[str, Any]:
    """Calibrate from a multi-position session (module notes); return the summary.

    Parameters
    ----------
    imu_path
        The session record.
    out
        Calibration TOML to write (``[accel]``, and ``[gyro]`` with ``gyro``).
    lat, alt
        Site [deg, m]: normal gravity and the vertical Earth rate; without ``lat``
        g = :data:`STANDARD_GRAVITY_SITE` and no Earth rate.
    gravity
        The local gravity [m/s^2] when it is known better (a gravity survey); it
        overrides the normal gravity of ``lat``/``alt``.
    rate
        Sampling rate [Hz] of a file without time column.
    accel_unit, gyro_unit
        Declared units (counts as ``counts:N/unit``).
    model
        Accelerometer misalignment model: ``"triangular"`` or ``"full"``
        (:func:`~strapdown.calibration.multi_position.calibrate_accel_norm`).
    gyro
        Also calibrate the gyros (False: accelerometers only).
    init_static
        Length [s] of the initial static interval (default: found from the data).
    min_duration
        Shortest static pose [s] (default: the detector's).

    Raises
    ------
    InputError, AlgorithmError
        Unreadable input; no initial static interval; too few poses for the model;
        coplanar poses (named in the message).
    """
    from ..io.atomic import check_output_not_input
    check_output_not_input(out, [imu_path])
    imu, _, notes = read_calibration_input(imu_path, rate=rate, accel_unit=accel_unit,
                                           gyro_unit=gyro_unit)
    t, w, f = imu.t, imu.gyro, imu.accel
    if gravity is not None and not 9.7 < gravity < 9.9:
        raise OptionError(f"{gravity!r} m/s^2 is not a gravity on the Earth's surface; "
                          "expected 9.7-9.9", "--gravity")
    g = (gravity if gravity is not None else local_gravity(lat, alt) if lat is not None
         else STANDARD_GRAVITY_SITE)
    span = None if init_static is None else (float(t[0]), float(t[0]) + init_static)
    if init_static is not None:
        _check_init_static(float(init_static), t)
    det = detect_static_intervals(t, w, f, init_static=span, min_duration=min_duration)
    f_means = np.array([f[i0:i1].mean(axis=0) for _, _, i0, i1 in det.intervals])
    # the standard error of each pose's |f| from its own scatter (hand tremor turns f but
    # leaves |f|): known per-pose sigma instead of one fitted from the residuals, whose
    # few degrees of freedom would make the reported sigma ~13 % optimistic
    f_sigma = np.array([np.std(np.linalg.norm(f[i0:i1], axis=1)) / np.sqrt(i1 - i0)
                        for _, _, i0, i1 in det.intervals])
    try:
        acc = calibrate_accel_norm(f_means, g, sigma=f_sigma, model=model)
    except InputError as exc:            # too few or coplanar poses: a property of the file
        if exc.file is not None:
            raise
        raise InputError(f"{exc.message} (static poses found in the record)",
                         file=str(imu_path)) from None
    cal = ImuCalibration(accel=acc.calibration)
    summary: dict[str, Any] = {
        "command": "calibrate multi-position", "imu": str(imu_path),
        "imu_format": notes["format"], "samples": len(imu), "rate_hz": notes["rate_hz"],
        "rate_source": notes["rate_source"], "gravity_m_s2": g,
        "gravity_source": "--gravity" if gravity is not None
        else "normal gravity at --lat/--alt" if lat is not None
        else f"standard {STANDARD_GRAVITY_SITE} m/s^2 (give --lat for the site's)",
        "segments": f"{len(det.intervals)} static intervals found in the data",
        "detection": det.to_dict(),
        "intervals": det.table.to_dict(orient="records"),
        "rejected_poses": [{"index": int(i), "reason": r} for i, r in acc.rejected],
        "accel": _triad(acc), "accel_method": f"norm ({model})",
    }
    checks: dict[str, Any] = {
        "static_names": [f"pose {k}" for k in range(len(f_means))],
        "static_abs_f_error_raw_m_s2": np.abs(np.linalg.norm(f_means, axis=1) - g),
        "static_abs_f_error_calibrated_m_s2": np.abs(acc.residuals)}
    if gyro:
        f_cal = acc.calibration.correct(f)
        gyr = calibrate_gyro_between_poses(t, w, f_cal, det.intervals,
                                           lat=None if lat is None else math.radians(lat))
        cal = ImuCalibration(accel=acc.calibration, gyro=gyr.calibration)
        summary["gyro"] = _triad(gyr)
        summary["rejected_transitions"] = [{"index": int(i), "reason": r}
                                           for i, r in gyr.rejected]
        summary["earth_rate"] = ("vertical component removed at --lat" if lat is not None
                                 else "neglected (no --lat)")
        checks["transition_direction_residual_deg"] = np.degrees(
            np.linalg.norm(np.asarray(gyr.residuals), axis=1))
    cal.info.update(source="strapdown calibrate multi-position", imu=str(imu_path),
                    poses=len(det.intervals),
                    rejected_poses="; ".join(f"#{r['index']} ({r['reason']})"
                                             for r in summary["rejected_poses"]) or "none")
    summary["checks"] = checks
    if out is not None:
        save_calibration(cal, out)
    summary["out"] = None if out is None else str(out)
    return summary
