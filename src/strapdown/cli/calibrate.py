"""``strapdown calibrate``: the sensor-calibration commands (session, accel, gyro,
multi-position, reference, apply) (:mod:`strapdown.workflows.calibrate`,
:mod:`~strapdown.workflows.calibrate_multi`, :mod:`~strapdown.workflows.calibrate_reference`)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_axes, check_choice, check_number, check_rate_applies, check_site
from ..errors import AlgorithmError, InputError
from .options import ACCEL_UNIT_OPTION, GYRO_UNIT_OPTION, IMU_AXES_OPTION, IMU_HELP
from .output import console, emit_json, fail, start_compute


def _calibrate(what: str, imu: Path, segments: Optional[Path], lat: Optional[float],
               alt: float, out: Optional[Path], rate: Optional[float], as_json: bool,
               report: Optional[Path] = None, method: str = "pairs",
               accel_unit: Optional[str] = None, gyro_unit: Optional[str] = None,
               static_gyro_limit: Optional[float] = None,
               static_accel_limit: Optional[float] = None) -> None:
    start_compute()
    from ..workflows.calibrate import run_calibrate
    try:
        check_site(lat, alt)
        check_number(rate, "--rate", "a sampling rate", low=0, low_open=True, unit="Hz")
        check_number(static_gyro_limit, "--static-gyro-limit", "a gyro scatter", low=0,
                      low_open=True, unit="deg/s")
        check_number(static_accel_limit, "--static-accel-limit", "a specific-force scatter",
                      low=0, low_open=True, unit="m/s^2")
        check_rate_applies(rate, imu)
        summary = run_calibrate(what, imu, segments, out, lat=lat, alt=alt, rate=rate,
                                method=method, accel_unit=accel_unit, gyro_unit=gyro_unit,
                                static_gyro_limit=static_gyro_limit,
                                static_accel_limit=static_accel_limit)
        if report is not None:
            from ..report.command_reports import calibration_report
            summary["report"] = str(calibration_report(report, summary))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(summary)
        return
    import numpy as np
    console.print(f"{summary['samples']} samples at {summary['rate_hz']:.6g} Hz "
                  f"({summary['rate_source']}), g = {summary['gravity_m_s2']:.5f} m/s^2 "
                  f"({summary['gravity_source']}), accelerometer method "
                  f"{summary['accel_method']}", markup=False)
    for r in summary["rejected_poses"]:
        console.print(f"rejected pose #{r['index']} {r['name']}: {r['reason']}", markup=False)
    for name, unit, scale in (("accel", "mg", 1e3 / 9.80665), ("gyro", "deg/h",
                                                               180 / np.pi * 3600)):
        if name not in summary:
            continue
        tr = summary[name]
        sig = tr["sigma"]
        console.print(f"{name} ({tr['method']}):")
        for i, a in enumerate("xyz"):
            row = "  ".join(f"{tr['matrix'][i][j]:+.6f}±{sig.get(f'K_{a}{b}', 0):.1e}"
                            for j, b in enumerate("xyz"))
            console.print(f"  K_{a}: {row}   b_{a} = {tr['bias'][i] * scale:+.3f} ± "
                          f"{sig.get(f'b_{a}', 0) * scale:.3f} {unit}")
    c = summary["checks"]
    if "static_abs_f_error_calibrated_m_s2" in c:
        console.print("static | |f| - g | per pose [m/s^2] raw -> calibrated: " + ", ".join(
            f"{n} {r:.4f} -> {k:.4f}" for n, r, k in zip(
                c["static_names"], c["static_abs_f_error_raw_m_s2"],
                c["static_abs_f_error_calibrated_m_s2"])), markup=False)
        console.print("static | |f| - g | max [m/s^2]: raw "
                      f"{max(c['static_abs_f_error_raw_m_s2']):.4f}, calibrated "
                      f"{max(c['static_abs_f_error_calibrated_m_s2']):.4f}", markup=False)
    if "rotation_angle_error_calibrated_deg" in c:
        console.print("turn angle error max [deg]: raw "
                      f"{max(c['rotation_angle_error_raw_deg']):.3f}, calibrated "
                      f"{max(c['rotation_angle_error_calibrated_deg']):.3f}", markup=False)
    if "gyro" in summary:
        console.print(f"Earth rate: {summary['earth_rate']}", markup=False)
    if out is not None:
        console.print(f"written {out}")


_IMU_HELP = ("IMU CSV: generic rates (t, gyro_*, accel_*) or the imucal session CSV "
             "(n_samples, gyr_* [deg/s], acc_* [m/s^2]; or imucal's annotated form with a "
             "'part' column, whose labels give the segments).")
_UNIT_HELP = ("Declared {q} unit: {ex}, or raw counts as counts:N/unit (e.g. {counts}); "
              "default {default}.")
_SEG_HELP = ("Segments JSON: imucal form {x_p: {start, end}, ..., x_rot: ...} or a list of "
             "{name, kind: static|rotation|rate, start, stop, ...}.")


# the declared units of a calibration input, shared by the calibrate commands
_CAL_ACCEL_UNIT = typer.Option(None, "--accel-unit", help=_UNIT_HELP.format(
    q="accelerometer", ex="g, m/s^2", counts="counts:16384/g", default="m/s^2"))
_CAL_GYRO_UNIT = typer.Option(None, "--gyro-unit", help=_UNIT_HELP.format(
    q="gyro", ex="deg/s, rad/s", counts="counts:131/(deg/s)",
    default="deg/s for an imucal session, else rad/s"))


def _calibrate_command(calibrate_app: typer.Typer, what: str, doc: str) -> None:
    """Register ``strapdown calibrate WHAT`` (session, accel and gyro share their options)."""

    def command(
        imu: Path = typer.Option(..., "--imu", help=_IMU_HELP),
        segments: Optional[Path] = typer.Option(
            None, "--segments", help=_SEG_HELP + " Not needed for an annotated imucal "
            "session (part column)."),
        lat: Optional[float] = typer.Option(None, "--lat", help="Site latitude [deg] for the "
                                            "normal gravity (default: g = 9.81 m/s^2)."),
        alt: float = typer.Option(0.0, "--alt", help="Site height [m]."),
        out: Optional[Path] = typer.Option(None, "--out", help="Calibration TOML to write."),
        rate: Optional[float] = typer.Option(None, "--rate", help="Sampling rate of the "
                                             "imucal CSV [Hz] (it has no time column; "
                                             "default 102.4, reported as assumed)."),
        method: str = typer.Option("pairs", "--method", help="Accelerometer method: pairs "
                                   "(opposite positions, imucal's Ferraris equations; "
                                   "default: best static residual), lsq (least squares, "
                                   ">= 6 poses), norm (orientation-free, >= 9 poses)."),
        accel_unit: Optional[str] = _CAL_ACCEL_UNIT,
        gyro_unit: Optional[str] = _CAL_GYRO_UNIT,
        static_gyro_limit: Optional[float] = typer.Option(
            None, "--static-gyro-limit", help="Largest gyro scatter of a static segment "
            "[deg/s] (default: 4 x the median scatter of the statics, at least 1)."),
        static_accel_limit: Optional[float] = typer.Option(
            None, "--static-accel-limit", help="Largest specific-force scatter of a static "
            "segment [m/s^2] (default: from the data, like the gyro limit)."),
        report: Optional[Path] = typer.Option(
            None, "--report", help="Write an interactive HTML report to DIR/index.html "
            "(needs plotly: strapdown[report])."),
        as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
    ) -> None:
        _calibrate(what, imu, segments, lat, alt, out, rate, as_json, report, method,
                   accel_unit, gyro_unit, static_gyro_limit, static_accel_limit)

    command.__doc__ = doc
    calibrate_app.command(what)(command)


#: The calibrate commands that share their options: name and help.
_SHARED = (
    ("session", "Accelerometer and gyro calibration from a session (six statics + "
                "rotations or rate-table dwells)."),
    ("accel", "Accelerometer calibration (six or more static positions); writes [accel] "
              "only."),
    ("gyro", "Gyro calibration (bias and g-sensitivity from statics, K from rotations or "
             "rates); writes [gyro] only."))


def calibrate_multi_position_cmd(
    imu: Path = typer.Option(..., "--imu", help=IMU_HELP),
    lat: Optional[float] = typer.Option(None, "--lat", help="Site latitude [deg]: normal "
                                        "gravity and the vertical Earth rate (default: g = "
                                        "9.81 m/s^2, Earth rate neglected)."),
    alt: float = typer.Option(0.0, "--alt", help="Site height [m]."),
    gravity: Optional[float] = typer.Option(None, "--gravity", help="Local gravity [m/s^2] "
                                            "when known (overrides the normal gravity)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Calibration TOML to write."),
    rate: Optional[float] = typer.Option(None, "--rate", help="Sampling rate [Hz] of a file "
                                         "without time column."),
    model: str = typer.Option("triangular", "--model", help="Accelerometer misalignment: "
                              "triangular (Tedaldi: 3 non-orthogonality angles) or full."),
    accel_only: bool = typer.Option(False, "--accel-only", help="Calibrate the "
                                    "accelerometers only."),
    init_static: Optional[float] = typer.Option(
        None, "--init-static", help="Length [s] of the initial static interval (default: "
        "found from the data; about 30 s is recommended)."),
    min_duration: Optional[float] = typer.Option(
        None, "--min-duration", help="Shortest static pose [s].",
        show_default="1 s, the window of the static detector"),
    accel_unit: Optional[str] = _CAL_ACCEL_UNIT,
    gyro_unit: Optional[str] = _CAL_GYRO_UNIT,
    report: Optional[Path] = typer.Option(None, "--report", help="Folder for the HTML report "
                                          "(per-pose |f| - g before/after, coefficients)."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Turntable-free calibration (Tedaldi et al. 2014): a static start, then 10-40 static
    poses in any orientations, turned by hand between them. The static intervals are found
    from the data; accelerometers by the norm method (no orientations needed), gyros from
    the rotations between consecutive poses; every rejected pose is listed."""
    start_compute()
    from ..workflows.calibrate_multi import run_multi_position
    try:
        check_site(lat, alt)
        check_choice(model, "--model", ("triangular", "full"))
        check_number(rate, "--rate", "a sampling rate", low=0, low_open=True, unit="Hz")
        check_number(init_static, "--init-static", "an initial static length", low=0,
                      low_open=True, unit="s")
        check_number(min_duration, "--min-duration", "a shortest pose", low=0,
                      low_open=True, unit="s")
        check_rate_applies(rate, imu)
        summary = run_multi_position(imu, out, lat=lat, alt=alt, gravity=gravity, rate=rate,
                                     accel_unit=accel_unit, gyro_unit=gyro_unit, model=model,
                                     gyro=not accel_only, init_static=init_static,
                                     min_duration=min_duration)
        if report is not None:
            from ..report.command_reports import calibration_report
            summary["report"] = str(calibration_report(report, summary))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(summary)
        return
    c = summary["checks"]
    console.print(f"{summary['samples']} samples, {len(summary['intervals'])} static "
                  f"intervals found; g = {summary['gravity_m_s2']:.5f} m/s^2 "
                  f"({summary['gravity_source']})", markup=False, highlight=False)
    for r in summary["rejected_poses"]:
        console.print(f"rejected pose #{r['index']}: {r['reason']}", markup=False)
    for r in summary.get("rejected_transitions", []):
        console.print(f"rejected transition #{r['index']}: {r['reason']}", markup=False)
    for name in ("accel", "gyro"):
        if name in summary:
            console.print(f"{name} ({summary[name]['model']}):", markup=False)
            for row in summary[name]["coefficients"]:
                if row.get("estimated", True):
                    console.print(f"  {row['parameter']} = {row['value']:+.6g} ± "
                                  f"{row['sigma']:.2g}", markup=False, highlight=False)
    raw, calib = c["static_abs_f_error_raw_m_s2"], c["static_abs_f_error_calibrated_m_s2"]
    console.print(f"static | |f| - g | max [m/s^2]: raw {max(raw):.4f}, calibrated "
                  f"{max(calib):.4f}", markup=False, highlight=False)
    if "transition_direction_residual_deg" in c:
        console.print("gravity-direction residual per transition max [deg]: "
                      f"{max(c['transition_direction_residual_deg']):.3f}", markup=False,
                      highlight=False)
    if out is not None:
        console.print(f"written {out}", markup=False, highlight=False)


def calibrate_reference_cmd(
    imu: Path = typer.Option(..., "--imu", help="The used IMU's record (any format "
                             "strapdown navigate reads)."),
    reference: Path = typer.Option(..., "--reference", help="The reference SINS's IMU "
                                   "record (same vehicle, same time scale)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Calibration TOML to write."),
    lever_arm: Optional[str] = typer.Option(None, "--lever-arm", help="x,y,z [m] of the used "
                                            "unit in reference axes (default: estimated)."),
    mounting_used: Optional[str] = typer.Option(
        None, "--mounting-used", help="roll,pitch,yaw [deg] of the used axes relative to the "
        "reference (default: defined by the gyro triad, K_g symmetric)."),
    window: float = typer.Option(1.0, "--window", help="Averaging window [s]."),
    g_sensitivity: bool = typer.Option(False, "--g-sensitivity", help="Also estimate the "
                                       "gyro g-sensitivity."),
    imu_axes: Optional[str] = IMU_AXES_OPTION,
    gyro_unit: Optional[str] = GYRO_UNIT_OPTION,
    accel_unit: Optional[str] = ACCEL_UNIT_OPTION,
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Calibration of a used IMU against a more accurate reference SINS on the same moving
    vehicle (thesis 3.5): K, bias (and g-sensitivity) of both triads, the mounting and the
    lever arm, each with its sigma; a manoeuvre that does not determine them is a named
    error."""
    start_compute()
    from ..io.load import ImuOptions
    from ..workflows.calibrate_reference import run_reference
    try:
        check_number(window, "--window", "an averaging window", low=0, low_open=True,
                      unit="s")
        check_axes(imu_axes)
        opts = ImuOptions(axes=imu_axes, gyro_unit=gyro_unit, accel_unit=accel_unit)
        summary = run_reference(imu, reference, out, imu_options=opts, lever_arm=lever_arm,
                                mounting=mounting_used, window=window,
                                g_sensitivity=g_sensitivity)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(summary)
        return
    console.print(f"{summary['samples']} samples, {summary['info']['windows']} windows of "
                  f"{summary['window_s']:g} s" + (" (used unit resampled to the reference "
                                                   "times)" if summary["resampled"] else ""),
                  markup=False, highlight=False)
    for row in summary["coefficients"]:
        console.print(f"  {row['parameter']} = {row['value']:+.6g} ± {row['sigma']:.2g}",
                      markup=False, highlight=False)
    for o in summary["outlier_windows"]:
        console.print(f"outlier window #{o['window']} ({o['triad']}, t = {o['t0']:.2f}.."
                      f"{o['t1']:.2f} s): {o['normalized']:.1f} x RMS (kept)", markup=False,
                      highlight=False)
    if out is not None:
        console.print(f"written {out}", markup=False, highlight=False)


def calibrate_apply_cmd(
    imu: Path = typer.Option(..., "--imu", help=_IMU_HELP),
    calibration: Path = typer.Option(..., "--calibration", help="Calibration TOML."),
    out: Path = typer.Option(..., "--out", help="Corrected IMU CSV (generic format)."),
    rate: Optional[float] = typer.Option(None, "--rate", help="Sampling rate [Hz] of a file "
                                         "without time column (imucal CSV): required there."),
    imu_axes: str = typer.Option("FRD", "--imu-axes", help="Sensor axes of a generic file."),
    accel_unit: Optional[str] = typer.Option(
        None, "--accel-unit", help=_UNIT_HELP.format(q="accelerometer", ex="g, m/s^2",
                                                     counts="counts:16384/g",
                                                     default="m/s^2")),
    gyro_unit: Optional[str] = typer.Option(
        None, "--gyro-unit", help=_UNIT_HELP.format(q="gyro", ex="deg/s, rad/s",
                                                    counts="counts:131/(deg/s)",
                                                    default="deg/s (imucal), rad/s")),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Correct an IMU file with a calibration (x = K^-1 (u - b - G f)) and write it."""
    start_compute()
    from ..workflows.calibrate import run_apply
    try:
        check_number(rate, "--rate", "a sampling rate", low=0, low_open=True, unit="Hz")
        check_axes(imu_axes)
        check_rate_applies(rate, imu)
        summary = run_apply(imu, calibration, out, rate=rate, imu_axes=imu_axes,
                            accel_unit=accel_unit, gyro_unit=gyro_unit)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(summary)
    else:
        console.print(f"{summary['samples']} samples corrected ({', '.join(summary['triads'])})"
                      f" -> {out}")


def register(calibrate_app: typer.Typer) -> None:
    """Add the calibrate commands to the ``calibrate`` typer app ``calibrate_app``."""
    for what, doc in _SHARED:
        _calibrate_command(calibrate_app, what, doc)
    calibrate_app.command("multi-position")(calibrate_multi_position_cmd)
    calibrate_app.command("reference")(calibrate_reference_cmd)
    calibrate_app.command("apply")(calibrate_apply_cmd)
