"""``strapdown align``: initial alignment on a stationary base or by transfer from a base INS
(:mod:`strapdown.workflows.align`)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_axes, check_number, check_site
from ..errors import AlgorithmError, InputError
from .options import AlignMethod
from .output import console, emit_json, err_console, fail, start_compute


def align(
    imu: Path = typer.Option(..., "--imu", help="IMU record: CSV (rates or increments) "
                             "or a PSINS .imu text log."),
    lat: Optional[float] = typer.Option(None, "--lat", help="Latitude of the site (deg; static "
                                        "methods only: transfer takes it from the reference)."),
    lon: Optional[float] = typer.Option(None, "--lon", help="Longitude (deg; static methods; "
                                        "only copied to the --init line; default 0)."),
    alt: Optional[float] = typer.Option(None, "--alt", help="Ellipsoidal height (m; static "
                                        "methods; default 0)."),
    method: AlignMethod = typer.Option(AlignMethod.analytic, "--method",
                                       help="analytic (levelling + gyrocompassing, thesis eq. "
                                       "2.32-2.37) | fine (Kalman filter, zero velocity and "
                                       "displacement) | two-position (fine, IMU turned ~180 deg "
                                       "about the vertical mid-way) | transfer (from a base INS "
                                       "trajectory, --reference; the vehicle may move)."),
    duration: Optional[float] = typer.Option(None, "--duration", help="Length of the interval to use (s; default: all)."),
    start: Optional[float] = typer.Option(None, "--start", help="Start time of the interval (s; default: first sample)."),
    heading_accuracy: Optional[float] = typer.Option(
        None, "--heading-accuracy", help="Required 1-sigma heading (deg; static methods): "
        "analytic -> error if the interval is too short; fine -> report the time to reach it."),
    imu_grade: Optional[str] = typer.Option(
        None, "--imu-grade", help="Sensor class as a preset of strapdown.imu.presets (stim300, "
        "adis16485, hg1700, nav_grade, grade_mems, ...): noise and initial bias sigma of the "
        "filters, stationarity thresholds, whether the gyros can gyrocompass. Explicit "
        "--arw/--vrw/--gyro-bias-sigma/--accel-bias-sigma override it. Transfer default: an "
        "unknown consumer/industrial MEMS (1000 deg/h, 1 deg/sqrt(h), 20 mg, 0.3 m/s/sqrt(h))."),
    arw: Optional[str] = typer.Option(None, "--arw", help="Gyro angle random walk (deg/sqrt(h), "
                                      "or with a unit, e.g. '0.15 deg/sqrt(h)')."),
    vrw: Optional[str] = typer.Option(None, "--vrw", help="Accelerometer velocity random walk "
                                      "(m/s/sqrt(h), or with a unit, e.g. '60 ug/sqrt(Hz)')."),
    gyro_bias_sigma: Optional[str] = typer.Option(
        None, "--gyro-bias-sigma", help="1-sigma gyro bias (deg/h or with a unit): prior of the "
        "fine / transfer filter (fine default 0.1 Earth rate = 1.5 deg/h); analytic: bias class "
        "(predicted bias error, stationarity allowance, gyrocompassing possible or not)."),
    accel_bias_sigma: Optional[str] = typer.Option(
        None, "--accel-bias-sigma", help="1-sigma accelerometer bias (mg or with a unit), as "
        "--gyro-bias-sigma (fine default 0.1 mg)."),
    level_only: bool = typer.Option(False, "--level-only", help="Analytic: roll and pitch "
                                    "from the accelerometers only; heading reported unknown."),
    max_rate_scatter: Optional[str] = typer.Option(
        None, "--max-rate-scatter", help="Static: per-sample angular-rate scatter (deg/s or with "
        "a unit) above which the base counts as vibrating angularly (no gyrocompassing; "
        "levelling still done). Default 5x the ARW noise of --imu-grade, else 0.02 rad/s."),
    max_force_scatter: Optional[str] = typer.Option(
        None, "--max-force-scatter", help="Static: per-sample specific-force scatter (m/s^2 or "
        "with a unit) reported as linear vibration. Default 5x the VRW noise, else 1 m/s^2."),
    imu_axes: Optional[str] = typer.Option(None, "--imu-axes", help="Sensor axes, e.g. FRD, RFU, "
                                           "FLU, FUR (default FRD for CSV, RFU for PSINS logs)."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write a convergence plot (PNG; "
                                        "static methods)."),
    reference: Optional[Path] = typer.Option(
        None, "--reference", help="Base INS trajectory CSV (transfer alignment)."),
    lever_arm: Optional[str] = typer.Option(
        None, "--lever-arm", help="x,y,z (m): this IMU's position in the base body axes, guess "
        "(transfer)."),
    lever_arm_sigma: Optional[float] = typer.Option(None, "--lever-arm-sigma",
                                                    help="Its sigma (m; transfer; default 0.3)."),
    mounting: Optional[str] = typer.Option(
        None, "--mounting", help="roll,pitch,yaw (deg) of this IMU relative to the base axes, "
        "guess (transfer)."),
    mounting_sigma: Optional[float] = typer.Option(None, "--mounting-sigma",
                                                   help="Its sigma (deg; transfer; default 3)."),
    match: Optional[str] = typer.Option(
        None, "--match", help="Transfer matching: velocity (position + velocity, default) | "
        "position | attitude | both (position + velocity + attitude) | a comma list."),
    match_attitude: bool = typer.Option(False, "--match-attitude",
                                        help="Same as --match both (transfer)."),
    reference_sigma_pos: Optional[str] = typer.Option(
        None, "--reference-sigma-pos", help="Transfer: 1-sigma of the reference position incl. "
        "lever-arm flexure (m or with a unit; default 0.05 m)."),
    reference_sigma_vel: Optional[str] = typer.Option(
        None, "--reference-sigma-vel", help="Transfer: 1-sigma of the reference velocity (m/s or "
        "with a unit; default 0.02 m/s)."),
    reference_sigma_att: Optional[str] = typer.Option(
        None, "--reference-sigma-att", help="Transfer: 1-sigma of the reference attitude incl. "
        "flexure (deg or with a unit; default 0.05 deg)."),
    allow_degraded: bool = typer.Option(
        False, "--allow-degraded", help="Transfer: exit 0 even when the run ends degraded (most "
        "updates rejected or inconsistent innovations); otherwise exit 3 with a warning."),
    report: Optional[Path] = typer.Option(
        None, "--report", help="Write an interactive HTML report to DIR/index.html (needs "
        "plotly: strapdown[report])."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as one JSON object."),
) -> None:
    """Initial alignment: on a stationary base (analytic, fine, two-position) or by transfer
    from a base INS (transfer): roll, pitch, heading with their sigma and the --init line
    for `strapdown navigate`. Exit status: 0 ok, 2 bad input or option, 3 transfer result
    degraded (see --allow-degraded)."""
    start_compute()
    from ..io.atomic import PLOT_SUFFIXES, check_output_path
    from ..workflows.align import parse_option_quantity, run_align, run_transfer_align
    try:
        if method != AlignMethod.transfer:     # transfer refuses --plot below
            check_output_path(plot, "--plot", suffixes=PLOT_SUFFIXES, inputs=[imu],
                              what="plot file")
        check_site(lat, alt)
        check_number(lon, "--lon", "a longitude", low=-180.0, high=360.0, unit="deg")
        check_axes(imu_axes)
        given = {"--arw": arw, "--vrw": vrw, "--gyro-bias-sigma": gyro_bias_sigma,
                 "--accel-bias-sigma": accel_bias_sigma, "--max-rate-scatter": max_rate_scatter,
                 "--max-force-scatter": max_force_scatter,
                 "--reference-sigma-pos": reference_sigma_pos,
                 "--reference-sigma-vel": reference_sigma_vel,
                 "--reference-sigma-att": reference_sigma_att}
        q = {k: parse_option_quantity(k, v) for k, v in given.items()}
        transfer_only = [n for n, v in (("--reference", reference), ("--lever-arm", lever_arm),
                                        ("--lever-arm-sigma", lever_arm_sigma),
                                        ("--mounting", mounting),
                                        ("--mounting-sigma", mounting_sigma),
                                        ("--match", match),
                                        ("--match-attitude", match_attitude or None),
                                        ("--reference-sigma-pos", reference_sigma_pos),
                                        ("--reference-sigma-vel", reference_sigma_vel),
                                        ("--reference-sigma-att", reference_sigma_att),
                                        ("--allow-degraded", allow_degraded or None))
                         if v is not None]
        static_only = [n for n, v in (("--lat", lat), ("--lon", lon), ("--alt", alt),
                                      ("--heading-accuracy", heading_accuracy),
                                      ("--level-only", level_only or None),
                                      ("--max-rate-scatter", max_rate_scatter),
                                      ("--max-force-scatter", max_force_scatter),
                                      ("--plot", plot))
                       if v is not None]
        if method == AlignMethod.transfer:
            if static_only:
                why = (" (transfer takes the site from the reference)"
                       if static_only[0] in ("--lat", "--lon", "--alt") else "")
                raise ValueError(f"{static_only[0]} does not apply to --method transfer{why}")
            if reference is None:
                raise ValueError("--method transfer needs --reference (base INS trajectory CSV)")
            out = run_transfer_align(
                imu, reference, lever_arm, mounting,
                0.3 if lever_arm_sigma is None else lever_arm_sigma,
                3.0 if mounting_sigma is None else mounting_sigma, match_attitude, imu_axes,
                match=match, imu_grade=imu_grade, arw=q["--arw"], vrw=q["--vrw"],
                gyro_bias_sigma=q["--gyro-bias-sigma"], accel_bias_sigma=q["--accel-bias-sigma"],
                reference_sigma_pos=q["--reference-sigma-pos"],
                reference_sigma_vel=q["--reference-sigma-vel"],
                reference_sigma_att=q["--reference-sigma-att"], t_start=start,
                duration=duration)
        else:
            if transfer_only:
                raise ValueError(f"{transfer_only[0]} needs --method transfer "
                                 f"(it does not apply to --method {method.value})")
            if level_only and method != AlignMethod.analytic:
                raise ValueError(f"--level-only applies to --method analytic, not "
                                 f"{method.value}")
            out = run_align(imu, lat, lon, alt,
                            method.value, duration, start, imu_axes, heading_accuracy,
                            plot=plot, level_only=level_only, imu_grade=imu_grade,
                            arw=q["--arw"], vrw=q["--vrw"],
                            gyro_bias_sigma=q["--gyro-bias-sigma"],
                            accel_bias_sigma=q["--accel-bias-sigma"],
                            max_rate_scatter=q["--max-rate-scatter"],
                            max_force_scatter=q["--max-force-scatter"])
        if report is not None:
            from ..report.command_reports import align_report
            out["report"] = str(align_report(report, out))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(out)
    elif method == AlignMethod.transfer:
        console.print(f"transfer alignment of {out['imu']} from {out['reference']} "
                      f"(match {', '.join(out['match'])}):")
        for k in ("roll", "pitch", "heading"):
            console.print(f"  {k:8s} {out[k + '_deg']:12.6f} deg  sigma "
                          f"{out['sigma_' + k + '_deg']:.4g} deg")
        console.print("  mounting " + ", ".join(f"{v:.4f}" for v in out["mounting_deg"])
                      + " deg  sigma " + ", ".join(f"{v:.3g}" for v in out["sigma_mounting_deg"]))
        console.print("  lever arm " + ", ".join(f"{v:.3f}" for v in out["lever_arm_m"])
                      + " m  sigma " + ", ".join(f"{v:.3g}" for v in out["sigma_lever_arm_m"]))
        rj = out["rejections"]
        console.print(f"  updates {rj['updates']}, rejected {rj['rejected']} "
                      f"({rj['rejected_fraction']:.1%}), largest NIS {rj['max_nis']:.4g}; "
                      + ", ".join(f"{k} {v['rejected']}/{v['updates']}"
                                  for k, v in rj["by_type"].items()), markup=False)
        for ev in out["events"]:
            console.print(f"  event t = {ev['t']:.6g} s: {ev['reason']} -> {ev['action']}: "
                          f"{ev['reset']}", markup=False)
        console.print(f"--init {out['init']}  (at t = {out['init_time']:.6g} s)")
    else:
        console.print(f"{out['method']} alignment of {out['imu']} over [{out['t0']:.6g}, "
                      f"{out['t1']:.6g}] s:")
        for k in ("roll", "pitch", "heading"):
            if k == "heading" and not out["heading_known"]:
                console.print(f"  heading  unknown ({out['heading_unknown_reason']})",
                              markup=False)
                continue
            console.print(f"  {k:8s} {out[k + '_deg']:12.6f} deg  sigma "
                          f"{out['sigma_' + k + '_deg']:.4g} deg")
        for v in (out.get("stationary") or {}).get("vibration") or []:
            console.print(f"  note: {v}", markup=False)
        if "time_to_accuracy_s" in out and out["time_to_accuracy_s"] is not None \
                and heading_accuracy is not None:
            console.print(f"  time to heading sigma <= {heading_accuracy:g} deg: "
                          f"{out['time_to_accuracy_s']:.4g} s")
        if out["init"] is not None:
            console.print(f"--init {out['init']}")
        else:
            console.print(f"--init {out['init_level']},HEADING  (append a known heading)")
        if plot is not None:
            console.print(f"plot written to {plot}")
    if method == AlignMethod.transfer and out["degraded"]:
        err_console.print("warning: transfer alignment degraded: " + "; ".join(out["warnings"])
                          + ("" if allow_degraded else " (exit 3; --allow-degraded accepts it)"),
                          markup=False, highlight=False, soft_wrap=True)
        if not allow_degraded:
            raise typer.Exit(code=3)


def register(app: typer.Typer) -> None:
    """Add ``align`` to the root app."""
    app.command()(align)
