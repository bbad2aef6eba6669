"""``strapdown calibrate accel|gyro|session|apply``: sensor calibration from a session.

``accel``, ``gyro`` and ``session`` read an IMU file (generic IMU CSV with rates,
or the imucal session CSV -- :func:`strapdown.io.imucal.read_calibration_imu`)
and a segments JSON (:func:`strapdown.calibration.session.read_segments`), run
:func:`strapdown.calibration.session.calibrate_session` and write the triads asked
for to a calibration TOML (:func:`strapdown.calibration.model.save_calibration`).
``apply`` corrects an IMU file with a calibration and writes a generic IMU CSV; a file
without time column (imucal CSV) needs ``--rate`` there (an error, never a default).

An annotated imucal session (``part`` column) needs no segments file: its labels are the
segments. ``--method`` picks the accelerometer method (default ``pairs``,
:data:`DEFAULT_METHOD`); ``accel`` needs static poses only. Rejected poses (wrong
orientation label, fit outlier) are listed with index, name and reason. Units of the
input: ``--accel-unit`` / ``--gyro-unit`` (``counts:N/unit`` for raw counts).

The summary reports each coefficient with its 1σ and two checks on the
session's own data, raw versus calibrated: ``| |f| - g |`` over the static
positions and the turn angle of each rotation minus 360 deg (in-sample checks:
the rotation one is close to exact by construction, since ``K`` is fitted to
those turns; it confirms the correction path, not the accuracy).
"""
from __future__ import annotations

import math

from pathlib import Path
from typing import Any

import numpy as np

from ..calibration.model import ImuCalibration, load_calibration, save_calibration
from ..calibration.session import calibrate_session, static_means
from ..calibration.session_input import read_calibration_input
from ..calibration.session_segments import read_segments
from ..errors import OptionError
from ..io.imu_csv import ImuData, write_imu
from ..io.imucal import read_calibration_imu

__all__ = ["run_calibrate", "run_apply", "session_checks", "DEFAULT_METHOD"]

#: Accelerometer method of the command line: ``pairs`` gives the smallest static residual
#: on the recorded imucal session (max | |f| - g | 0.0006 m/s^2 against 0.017 for ``lsq``,
#: which averages each bias over the three position pairs; ``norm`` needs >= 9 poses).
DEFAULT_METHOD = "pairs"


def session_checks(imu: ImuData, segments, cal: ImuCalibration | None, g: float
                   ) -> dict[str, Any]:
    """Raw and calibrated ``| |f| - g |`` per static and turn angle error per rotation."""
    out: dict[str, Any] = {}
    st = static_means(imu, segments)
    raw_f = np.linalg.norm(st["accel"], axis=1)
    out["static_names"] = st["names"]
    out["static_abs_f_error_raw_m_s2"] = np.abs(raw_f - g)
    dt = float(np.median(np.diff(imu.t)))
    rots = [s for s in segments if s.kind == "rotation"]
    if rots:
        raw = np.array([np.degrees(imu.gyro[s.start:s.stop].sum(axis=0) * dt) for s in rots])
        out["rotation_names"] = [s.name for s in rots]
        out["rotation_angle_error_raw_deg"] = np.abs(np.max(np.abs(raw), axis=1) - 360.0)
    if cal is None:
        return out
    gyro, accel = cal.correct_rates(imu.gyro, imu.accel)
    fc = np.array([accel[s.start:s.stop].mean(axis=0) for s in segments if s.kind == "static"])
    out["static_abs_f_error_calibrated_m_s2"] = np.abs(np.linalg.norm(fc, axis=1) - g)
    if rots:
        ang = np.array([np.degrees(gyro[s.start:s.stop].sum(axis=0) * dt) for s in rots])
        out["rotation_angle_error_calibrated_deg"] = np.abs(np.max(np.abs(ang), axis=1) - 360)
        out["rotation_off_axis_calibrated_deg"] = np.sort(np.abs(ang), axis=1)[:, :2].max(1)
    return out


def run_calibrate(what: str, imu_path: str | Path, segments_path: str | Path | None = None,
                  out: str | Path | None = None, lat: float | None = None, alt: float = 0.0,
                  rate: float | None = None, *, method: str = DEFAULT_METHOD,
                  accel_unit: str | None = None, gyro_unit: str | None = None,
                  static_gyro_limit: float | None = None,
                  static_accel_limit: float | None = None) -> dict[str, Any]:
    """Calibrate ``what`` (``"accel"``, ``"gyro"`` or ``"session"`` = both) and write the
    TOML ``out`` (if given). Returns the summary (coefficients, σ, checks, rejected poses).

    ``segments_path`` may be None for an annotated imucal session (``part`` column: the
    segments come from its labels). ``method``: the accelerometer method
    (:data:`~strapdown.calibration.session.ACCEL_METHODS`); ``accel``: no gyro segments
    needed. ``static_gyro_limit`` [deg/s], ``static_accel_limit`` [m/s^2]: the scatter
    limits of a static segment (default: from the data)."""
    if what not in ("accel", "gyro", "session"):
        raise ValueError(f"what must be accel, gyro or session, got {what!r}")
    from ..io.atomic import check_output_path
    # before any work: not a folder, its folder exists, a .toml, not one of the inputs
    check_output_path(out, "--out", suffixes=(".toml",), what="calibration TOML",
                      inputs=[imu_path, segments_path])
    imu, part_segments, notes = read_calibration_input(imu_path, rate=rate,
                                                       accel_unit=accel_unit,
                                                       gyro_unit=gyro_unit)
    if segments_path is not None:
        segments = read_segments(segments_path)
        seg_source = str(segments_path)
    elif part_segments is not None:
        segments = part_segments
        seg_source = str(imu_path)
    else:
        raise OptionError(f"{imu_path} has no 'part' column naming the segments: give the "
                          "segments JSON with --segments", "--segments")
    cal = calibrate_session(imu, segments, lat=lat, alt=alt, source=seg_source,
                            method=method, gyro=what != "accel",
                            static_gyro_std=None if static_gyro_limit is None
                            else math.radians(static_gyro_limit),
                            static_accel_std=static_accel_limit)
    rejected = cal.info.pop("rejected_poses", [])
    keep = ImuCalibration(gyro=cal.gyro if what in ("gyro", "session") else None,
                          accel=cal.accel if what in ("accel", "session") else None,
                          info=dict(cal.info, source=f"strapdown calibrate {what}",
                                    rejected_poses="; ".join(
                                        f"{r['name']} ({r['reason']})" for r in rejected)
                                    or "none"))
    if out is not None:
        save_calibration(keep, out)
    g = cal.info["gravity_m_s2"]
    summary: dict[str, Any] = {"command": f"calibrate {what}", "imu": str(imu_path),
                               "imu_format": notes["format"],
                               "segments": seg_source if segments_path is not None
                               else f"{imu_path} (part labels)",
                               "samples": len(imu), "rate_hz": notes["rate_hz"],
                               "rate_source": notes["rate_source"],
                               "out": None if out is None else str(out),
                               "gravity_m_s2": g, "gravity_source": cal.info["gravity_source"],
                               "accel_method": cal.info["accel_method"],
                               "earth_rate": cal.info.get("earth_rate",
                                                          "not used (accelerometers only)"),
                               "rejected_poses": rejected}
    for name in ("accel", "gyro"):
        tr = getattr(keep, name)
        if tr is None:
            continue
        summary[name] = {"matrix": tr.matrix, "bias": tr.bias,
                         "g_sensitivity": tr.g_sensitivity, "sigma": tr.sigma,
                         "method": tr.info.get("method")}
    summary["checks"] = session_checks(imu, segments, keep, g)
    return summary


def run_apply(imu_path: str | Path, calibration: str | Path, out: str | Path,
              rate: float | None = None, imu_axes: str = "FRD", *,
              accel_unit: str | None = None, gyro_unit: str | None = None) -> dict[str, Any]:
    """Correct an IMU file with a calibration TOML and write a generic IMU CSV.

    A file without time column (the imucal session CSV) needs ``rate``: never a
    default, the written time stamps would silently be off."""
    from ..io.atomic import check_output_path
    check_output_path(out, "--out", what="IMU file", inputs=[imu_path, calibration])
    cal = load_calibration(calibration)
    imu = read_calibration_imu(imu_path, rate=rate, imu_axes=imu_axes, accel_unit=accel_unit,
                               gyro_unit=gyro_unit, require_rate=True)
    if imu.kind == "rates":
        gyro, accel = cal.correct_rates(imu.gyro, imu.accel)
    else:
        gyro, accel = cal.correct_increments(imu.t, imu.gyro, imu.accel)
    fixed = ImuData(t=imu.t, kind=imu.kind, gyro=gyro, accel=accel, source=str(out))
    write_imu(fixed, out, comments=[f"corrected with {calibration} (strapdown calibrate apply)"])
    return {"command": "calibrate apply", "imu": str(imu_path), "calibration": str(calibration),
            "out": str(out), "samples": len(imu), "kind": imu.kind,
            "triads": [n for n in ("gyro", "accel") if getattr(cal, n) is not None]}
