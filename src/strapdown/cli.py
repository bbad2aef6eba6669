"""Command line of strapdown (typer): thin; parses, calls one workflow, prints or writes.

Every command has ``--help`` and ``--json`` (one JSON object on stdout), and
exits non-zero with a one-line error naming the file, line/column and what
was expected on bad input.
"""
from __future__ import annotations

import atexit
import gc
import json
import math
import re
import sys
from enum import Enum
from pathlib import Path
from typing import Any, Optional

import typer
from rich.console import Console
from rich.table import Table

from .cli_checks import (check_axes, check_choice, check_navigate_options, check_number,
                         check_rate_applies, check_site, not_applicable, parse_option, plain)
from .cli_usage import RootGroup, err_console
from .errors import AlgorithmError, InputError, plain_numbers
from .progress import JobProgress


# rich_markup_mode=None: help strings are plain text, so units such as "[s]" or "[deg]" are
# shown instead of being taken for (unknown, silently dropped) rich style tags
app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Strapdown inertial navigation toolkit.", cls=RootGroup)
study_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None,
                        help="Design studies of the navigation computer.")
app.add_typer(study_app, name="study")
calibrate_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None,
                            help="Sensor calibration (thesis 3.5): six-position accelerometer, "
                                 "rate-table or rotation gyro calibration; apply a calibration.")
app.add_typer(calibrate_app, name="calibrate")

console = Console()

# At exit the interpreter's final garbage collections walk every object of numpy,
# pandas, scipy and numba (about 0.7 s of CPU after `strapdown navigate`): frozen, they
# are skipped -- every object is still released, and atexit runs only when the process
# ends, so a long-lived process importing this module collects as usual until then.
atexit.register(gc.freeze)


class Attitude(str, Enum):
    euler = "euler"
    dcm = "dcm"
    quaternion = "quaternion"
    rotvec = "rotvec"


class Frame(str, Enum):
    ned = "ned"
    eci = "eci"


class AltitudeMode(str, Enum):
    free = "free"
    fixed = "fixed"


def _fail(exc: Exception) -> None:
    text = plain_numbers(" ".join(str(exc).split()))
    err_console.print(f"error: {text}", markup=False, highlight=False, soft_wrap=True)
    raise typer.Exit(code=2)


def _emit_json(obj: Any) -> None:
    """One strict JSON object on stdout: NaN and infinities (undefined or unbounded values,
    e.g. a peak ratio with fewer than two peaks) become null."""
    text = json.dumps(_finite(json.loads(json.dumps(obj, default=_json_default))),
                      allow_nan=False)
    sys.stdout.write(text + "\n")


def _finite(o: Any) -> Any:
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, list):
        return [_finite(v) for v in o]
    return o


def _json_default(o: Any):
    import numpy as np
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Enum):
        return o.value
    raise TypeError(type(o).__name__)


class FilterKind(str, Enum):
    kf = "kf"
    sequential = "sequential"
    adaptive = "adaptive"
    jazwinski = "jazwinski"
    set_membership = "set-membership"


IMU_HELP = ("IMU record, format found by content: CSV or Parquet (t + gyro_x..accel_z rates "
            "[rad/s, m/s^2] or dtheta_x..dv_z increments [rad, m/s]), PSINS .imu, KF-GINS "
            "text, RTKLIB raw log + .tag, u-blox UBX (ESF-RAW), PSINS/NaveGo .mat, ROS bag "
            "(sensor_msgs/Imu); other names and units with --columns, --gyro-unit, "
            "--accel-unit (docs: strapdown.io.load).")
AXES_HELP = ("Sensor axes of the file, e.g. FRD, RFU, FLU, FUR (default: the format's own: FRD "
             "for CSV and KF-GINS, RFU for PSINS, FLU for ROS).")
COLUMNS_HELP = ("Column names: our=file pairs for a CSV with other names (t=time,gyro_x=wx,...), "
                "or the fields of a file without header in order "
                "(accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z,counter).")
GYRO_UNIT_HELP = ("Gyro unit of the file: rad/s, deg/s, deg/h (rates) or rad, deg (increments); "
                  "counts with a scale factor, e.g. '1/131 deg/s'.")
ACCEL_UNIT_HELP = ("Accelerometer unit of the file: m/s^2, g, mg (rates) or m/s (increments); "
                   "counts with a scale factor, e.g. '0.061 mg'.")
TIME_UNIT_HELP = "Unit of the time column: s (default), ms, us, ns."
MOUNTING_HELP = ("IMU-to-body mounting roll,pitch,yaw [deg] (C_bs = Rz(y) Ry(p) Rx(r)), applied "
                 "after --imu-axes, e.g. 180,0,-90.")
TAG_HELP = "RTKLIB time-tag file of a raw IMU log (default: <imu>.tag when it exists)."
# the declarations of an IMU file, shared by the commands that read one
IMU_AXES_OPTION = typer.Option(None, "--imu-axes", help=AXES_HELP)
COLUMNS_OPTION = typer.Option(None, "--columns", help=COLUMNS_HELP)
GYRO_UNIT_OPTION = typer.Option(None, "--gyro-unit", help=GYRO_UNIT_HELP)
ACCEL_UNIT_OPTION = typer.Option(None, "--accel-unit", help=ACCEL_UNIT_HELP)
TIME_UNIT_OPTION = typer.Option(None, "--time-unit", help=TIME_UNIT_HELP)
MOUNTING_OPTION = typer.Option(None, "--mounting", help=MOUNTING_HELP)
IMU_TAG_OPTION = typer.Option(None, "--imu-tag", help=TAG_HELP)


def _imu_options(axes, columns, gyro_unit, accel_unit, time_unit, mounting, tag, topic):
    from .io.load import ImuOptions
    if mounting is not None:
        from .io.mounting import parse_mounting
        parse_mounting(mounting)
    return ImuOptions(axes=axes, columns=columns, gyro_unit=gyro_unit, accel_unit=accel_unit,
                      time_unit=time_unit, mounting=mounting,
                      tag=None if tag is None else str(tag), topic=topic)


@app.command()
def navigate(
    imu: Path = typer.Option(..., "--imu", help=IMU_HELP),
    init: Optional[str] = typer.Option(
        None, "--init", help="lat,lon,alt,VN,VE,VD,roll,pitch,heading [deg, m, m/s, deg]; with "
        "--gnss fields may be left empty (e.g. 44.2,-76.5,90,,,,,,) or the whole option "
        "omitted / 'auto': position and velocity from the first fixes, attitude by static or "
        "in-motion alignment."),
    out: Path = typer.Option(..., "--out", help="Output trajectory; the format follows the "
                             "extension: .csv, .parquet, .kml, .gpx, .geojson, .pos (RTKLIB), "
                             ".nav (KF-GINS)."),
    gnss: Optional[Path] = typer.Option(
        None, "--gnss", help="GNSS fixes: CSV/Parquet (t, lat, lon, alt [+ sigma_n.., VN..]), "
        "RTKLIB .pos, NMEA, u-blox UBX (NAV-PVT), KF-GINS GNSS text, NaveGo .mat or ROS bag, "
        "found by content: INS/GNSS integration; also writes <stem>_sigma.csv, "
        "<stem>_innovations.csv, <stem>_rejected.csv, <stem>_events.csv, "
        "<stem>_sensor_errors.csv. Epochs outside the IMU span are dropped and counted."),
    gnss_format: Optional[str] = typer.Option(
        None, "--gnss-format", help="Force the GNSS reader: csv, pos, nmea (e.g. the NMEA "
        "sentences of a UBX log), ubx, kf-gins, rosbag, navego (default: found by content)."),
    gnss_date: Optional[str] = typer.Option(
        None, "--gnss-date", help="UTC date YYYY-MM-DD of the first epoch of an NMEA log "
        "without RMC/ZDA sentences (with --gnss)."),
    baro: Optional[Path] = typer.Option(
        None, "--baro", help="Barometric height CSV (t, alt [, sigma_alt]) (with --gnss)."),
    report: Optional[Path] = typer.Option(
        None, "--report", help="Folder for a self-contained HTML report (index.html: map, "
        "errors vs --truth with 3-sigma, innovations and NIS, sensor errors, health)."),
    filter_kind: Optional[FilterKind] = typer.Option(None, "--filter", help="Filter (with --gnss)."),
    states: Optional[int] = typer.Option(None, "--states", help="Error states 15 or 21 (with --gnss)."),
    smooth: bool = typer.Option(False, "--smooth", help="RTS smoothing of the aided solution "
                                "(with --gnss): one row per output row of the forward run, the "
                                "smoothed correction interpolated between the GNSS epochs."),
    odometer: Optional[Path] = typer.Option(
        None, "--odometer", help="Odometer CSV (t, speed [, sigma_speed]) (with --gnss)."),
    truth: Optional[Path] = typer.Option(
        None, "--truth", help="Reference trajectory CSV: report RMS/max errors (truth "
        "interpolated to the output times)."),
    config: Optional[Path] = typer.Option(None, "--config", help="TOML file with [navigator] and/or [integration] tables."),
    attitude: Optional[Attitude] = typer.Option(None, "--attitude", help="Attitude algorithm."),
    integrator: Optional[str] = typer.Option(
        None, "--integrator",
        help="coning (rotvec) | euler | modified-euler | midpoint | kutta3 | heun3 | rk4 | rk38 | pc2 | abm3 | abm4"),
    coning_samples: Optional[int] = typer.Option(None, "--coning-samples", help="Samples per attitude update N (1-6)."),
    nav_frame: Optional[Frame] = typer.Option(None, "--nav-frame", help="Navigation frame."),
    altitude: Optional[AltitudeMode] = typer.Option(None, "--altitude", help="Vertical channel."),
    imu_axes: Optional[str] = IMU_AXES_OPTION,
    columns: Optional[str] = COLUMNS_OPTION,
    gyro_unit: Optional[str] = GYRO_UNIT_OPTION,
    accel_unit: Optional[str] = ACCEL_UNIT_OPTION,
    time_unit: Optional[str] = TIME_UNIT_OPTION,
    mounting: Optional[str] = MOUNTING_OPTION,
    imu_tag: Optional[Path] = IMU_TAG_OPTION,
    topic: Optional[str] = typer.Option(None, "--imu-topic", help="ROS topic of the "
                                        "sensor_msgs/Imu messages (default: the only one)."),
    calibration: Optional[Path] = typer.Option(
        None, "--calibration", help="Calibration TOML (strapdown calibrate): applied to the raw "
        "IMU data before navigation."),
    time_offset: Optional[str] = typer.Option(
        None, "--time-offset", help="GNSS time-tag offset [s] subtracted from the GNSS times, or "
        "'auto' (estimated from GNSS vs IMU motion, applied when usable) (with --gnss)."),
    allow_degraded: bool = typer.Option(
        False, "--allow-degraded", help="Exit 0 even when the run is judged failed (with "
        "--gnss: the health verdict; without: the solution left the envelope of real "
        "vehicles)."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Pure-inertial navigation of an IMU file (one output row per attitude update),
    or INS/GNSS integration with --gnss.

    With --gnss the run's health is judged (windowed NIS, rejected fractions,
    recovery events: strapdown.estimation.health): 'degraded' prints a warning;
    'failed' (most fixes rejected, a reset loop) prints a warning and exits with
    status 3 unless --allow-degraded (the outputs are written either way, to be
    inspected). Without --gnss a solution that leaves the envelope of real vehicles
    (height outside -1 km..100 km, speed above 2 km/s) is 'failed' the same way.
    Exit status 2: bad input."""
    from .mechanization.navigator import NavigatorConfig
    from .workflows.navigate import load_navigate_config, run_navigate, run_navigate_aided
    try:
        check_navigate_options(
            imu=imu, out=out, gnss=gnss, gnss_format=gnss_format, gnss_date=gnss_date,
            states=states, integrator=integrator, coning_samples=coning_samples,
            imu_axes=imu_axes, time_offset=time_offset,
            inputs=[imu, gnss, truth, baro, odometer, config, calibration, imu_tag])
        imu_options = _imu_options(imu_axes, columns, gyro_unit, accel_unit, time_unit,
                                   mounting, imu_tag, topic)
        nav_table, integ_table = load_navigate_config(config, integration=gnss is not None)
        source = None if config is None else str(config)
        if gnss is None:
            aided_only = [name for name, v in (("--filter", filter_kind), ("--states", states),
                                               ("--smooth", smooth or None),
                                               ("--odometer", odometer),
                                               ("--baro", baro),
                                               ("--gnss-format", gnss_format),
                                               ("--gnss-date", gnss_date),
                                               ("--time-offset", time_offset))
                          if v is not None]
            if aided_only:
                raise ValueError(f"{aided_only[0]} needs --gnss (aided navigation)")
            if init is None:
                raise ValueError("--init lat,lon,alt,VN,VE,VD,roll,pitch,heading is needed "
                                 "without --gnss (automatic initialisation needs GNSS)")
            overrides = {
                "attitude": attitude.value if attitude else None, "integrator": integrator,
                "coning_samples": coning_samples,
                "nav_frame": nav_frame.value if nav_frame else None,
                "altitude": altitude.value if altitude else None}
            mapping = dict(nav_table)
            mapping.update({k: v for k, v in overrides.items() if v is not None})
            cfg = NavigatorConfig.from_mapping(mapping, source=source)
            with JobProgress("navigating") as progress:
                summary = run_navigate(imu, init, out, cfg, truth=truth,
                                       calibration=calibration, imu_options=imu_options,
                                       report=report, progress=progress)
        else:
            nav_only = [name for name, v in (("--attitude", attitude), ("--integrator", integrator),
                                             ("--nav-frame", nav_frame), ("--altitude", altitude))
                        if v is not None]
            if nav_only:
                raise ValueError(f"{nav_only[0]} is not supported with --gnss (the integration "
                                 "uses the default navigator; only --coning-samples applies)")
            with JobProgress("INS/GNSS integration") as progress:
                summary = run_navigate_aided(
                    imu, init, gnss, out, nav_table, integ_table,
                    {"filter": filter_kind.value if filter_kind else None, "states": states,
                     "smooth": True if smooth else None, "coning_samples": coning_samples},
                    truth=truth, source=source, odometer_path=odometer,
                    calibration=calibration, time_offset=time_offset,
                    imu_options=imu_options, baro_path=baro, report=report,
                    gnss_format=gnss_format, gnss_date=gnss_date,
                    progress=progress.update)
    except (InputError, AlgorithmError, ValueError, OSError, NotImplementedError) as exc:
        _fail(exc)
    health = summary.get("health") or {}
    if as_json:
        _emit_json(summary)
    else:
        f = summary["final"]
        console.print(f"{summary['samples']} samples -> {summary['rows']} rows in {out}")
        if summary.get("gnss_outside_imu_span"):
            console.print(f"note: {summary['gnss_outside_imu_span']} GNSS epoch(s) outside the "
                          "IMU time span were dropped", markup=False, highlight=False)
        if summary.get("report"):
            console.print(f"report: {summary['report']}", markup=False, highlight=False)
        if summary["mode"] == "aided":
            m = summary["measurements"]
            console.print(f"{summary['filter']} filter, {summary['states']} states: "
                          f"{m['accepted']} measurements accepted, {m['rejected']} rejected; "
                          f"sidecars {', '.join(summary['sidecars'].values())}")
        console.print(f"final: lat {f['lat']:.8f} lon {f['lon']:.8f} alt {f['alt']:.3f} m, "
                      f"V = ({f['VN']:.4f}, {f['VE']:.4f}, {f['VD']:.4f}) m/s, "
                      f"rph = ({f['roll']:.5f}, {f['pitch']:.5f}, {f['heading']:.5f}) deg")
        if "metrics" in summary:
            mt = summary["metrics"]
            console.print(
                f"errors vs truth ({mt['compared_rows']} rows): horizontal position RMS "
                f"{mt['pos_horizontal_m']['rms']:.3f} m (max {mt['pos_horizontal_m']['max']:.3f}),"
                f" vertical RMS {mt['pos_vertical_m']['rms']:.3f} m, horizontal velocity RMS "
                f"{mt['vel_horizontal_mps']['rms']:.4f} m/s, heading RMS "
                f"{mt['heading_deg']['rms']:.4f} deg")
        if summary["mode"] == "aided":
            _print_aided_health(summary)
    _health_exit(health, allow_degraded)


def _print_aided_health(summary: dict) -> None:
    """The initialisation and the health summary of an aided run (text output)."""
    init = summary.get("init") or {}
    if init.get("method") not in (None, "given"):
        console.print(f"initialisation: {init['method']} at t = {init['t_start']:.3f} s "
                      f"(--init {init['line']})", markup=False, highlight=False)
    off = summary.get("time_offset")
    if off:
        console.print(f"GNSS time offset: {off.get('offset', float('nan')):.4f} s "
                      f"({off.get('method')}, {'applied' if off.get('applied') else 'not applied'})",
                      markup=False, highlight=False)
    h = summary.get("health") or {}
    if not h:
        return
    parts = [f"{a} {v['rejected_fraction']:.1%} rejected" for a, v in h["aids"].items()]
    fs = h.get("final_sigma", {})
    sig = ", ".join(f"{k} {fs[k]:.3g}" for k in ("pos_n", "pos_e", "vel_n", "att_d") if k in fs)
    console.print(f"health: {h['status']}; {h['inflations']} inflation(s), {h['resets']} "
                  f"reset(s); {'; '.join(parts)}; final sigma {sig} (m, m/s, rad)",
                  markup=False, highlight=False, soft_wrap=True)
    for e in h["events"][:10]:
        console.print(f"  event t = {e['t']:.2f} s {e['aid']}: {e['action']} "
                      f"{', '.join(map(str, e['states']))}", markup=False, highlight=False)
    if len(h["events"]) > 10:
        console.print(f"  ... {len(h['events']) - 10} more events in the _events.csv sidecar",
                      markup=False, highlight=False)


def _health_exit(health: dict, allow_degraded: bool) -> None:
    """Warning for a degraded or failed aided run; exit status 3 for a failed one unless
    ``allow_degraded``."""
    status = health.get("status", "ok")
    if status == "ok":
        return
    err_console.print(f"warning: run {status}: {'; '.join(health.get('reasons', []))}",
                      markup=False, highlight=False, soft_wrap=True)
    if status == "failed" and not allow_degraded:
        raise typer.Exit(code=3)


@app.command()
def demo(
    out: Optional[Path] = typer.Option(None, "--out", help="Directory for the CSV files, "
                                       "metrics, PNG plots and the HTML report (report.html)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Seed of the scenario "
                                       "(default: the embedded one)."),
    no_closed_form: bool = typer.Option(False, "--no-closed-form",
                                        help="Skip the closed-form algorithm table."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
) -> None:
    """The main job: a simulated aircraft flight (STIM300-class IMU, 1 Hz GNSS with a 60 s
    outage) integrated by the adaptive INS/GNSS filter, errors against the simulated truth;
    plus the closed-form check of every attitude algorithm."""
    from .workflows.demo import DEMO_SEED, run_demo
    try:
        check_number(seed, "--seed", "a seed", low=0)
        if as_json:
            result = run_demo(out, seed=DEMO_SEED if seed is None else seed,
                              closed_form=not no_closed_form)
        else:
            with JobProgress("demo") as progress:
                result = run_demo(out, seed=DEMO_SEED if seed is None else seed,
                                  closed_form=not no_closed_form, progress=progress)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(result)
        return
    s = result["summary"]
    table = Table(title=f"Demo flight {s['duration_s']:g} s, {s['filter']} filter, "
                        f"{s['states']} states (seed {s['seed']})")
    table.add_column("metric")
    for r in [s] + result["comparison"]:
        table.add_column(r["filter"], justify="right")
    rows = [("horizontal RMS / max [m]", lambda r: f"{r['horizontal_rms_m']:.2f} / "
                                                   f"{r['horizontal_max_m']:.2f}"),
            ("vertical RMS / max [m]", lambda r: f"{r['vertical_rms_m']:.2f} / "
                                                 f"{r['vertical_max_m']:.2f}"),
            ("velocity RMS [m/s]", lambda r: f"{r['velocity_rms_mps']:.3f}"),
            ("tilt / heading RMS [deg]", lambda r: f"{r['tilt_rms_deg']:.3f} / "
                                                   f"{r['heading_rms_deg']:.3f}"),
            (f"drift at end of {s['outage_s']:g} s outage [m] (3σ)",
             lambda r: f"{r['outage_drift_m']:.2f} ({3 * r['outage_sigma_h_m']:.1f})"),
            ("epochs inside ±3σ, worst axis", lambda r: f"{min(r['inside_3sigma'].values()):.1%}"),
            ("rejected measurements (outliers injected)",
             lambda r: f"{r['rejected']} ({r['gnss_outliers_injected']})"),
            ("integration [IMU samples/s]", lambda r: f"{r['samples_per_s']:,.0f}")]
    from rich.markup import escape
    for label, fmt in rows:
        # labels carry units in brackets, which rich would read as markup
        table.add_row(escape(label), *[fmt(r) for r in [s] + result["comparison"]])
    console.print(table)
    if result["closed_form"]:
        cf = Table(title="Closed-form check: errors against analytic truth (max)")
        for col in ("scenario", "algorithm", "pos_err_m", "vel_err_mps", "att_err_arcsec"):
            cf.add_column(col, justify="right" if col.endswith(("m", "mps", "arcsec"))
                          else "left")
        for row in result["closed_form"]:
            cf.add_row(row["scenario"], row["algorithm"], f"{row['pos_err_m']:.3e}",
                       f"{row['vel_err_mps']:.3e}", f"{row['att_err_arcsec']:.3e}")
        console.print(cf)
    console.print(f"total {result['seconds']:.1f} s")
    if out is not None:
        console.print(f"report: {Path(out) / 'report.html'} ({len(result['files'])} files "
                      f"in {out})")


def _print_filter_table(res: dict) -> None:
    """The ``bench --what filters`` table: M samples/s per filter, states and GNSS rate."""
    from rich.table import Table
    table = Table(title=f"INS/GNSS filters, IMU {res['imu_rate']:g} Hz, covariance every "
                        f"{res['dt_cov']:g} s, {res['duration']:g} s of data: M samples/s "
                        f"(CPU, median of {res['repeats']}) by states and GNSS rate")
    keys = sorted({(r["states"], r["gnss_hz"]) for r in res["rows"]})
    table.add_column("filter")
    for ns, fg in keys:
        table.add_column(f"{ns} st {fg:g} Hz", justify="right")
    for name in dict.fromkeys(r["filter"] for r in res["rows"]):
        cells = [next(x for x in res["rows"] if x["filter"] == name
                      and (x["states"], x["gnss_hz"]) == key)["samples_per_s"] / 1e6
                 for key in keys]
        table.add_row(name, *[f"{c:.3f}" for c in cells])
    ratios = [r["ratio_vs_pyins"] for r in res["rows"] if "ratio_vs_pyins" in r]
    if ratios:
        pyins = {(r["states"], r["gnss_hz"]): r["pyins_samples_per_s"] for r in res["rows"]
                 if "pyins_samples_per_s" in r}
        table.add_row("pyins", *[f"{pyins[k] / 1e6:.5f}" if k in pyins else "-"
                                          for k in keys])
    console.print(table)
    if ratios:
        console.print(f"ours / pyins run_feedback_filter on the same data: "
                      f"{min(ratios):,.0f}x to {max(ratios):,.0f}x")


@app.command()
def bench(
    samples: int = typer.Option(2_000_000, "--samples", help="Number of IMU samples."),
    coning_samples: int = typer.Option(2, "--coning-samples", help="Samples per attitude update."),
    repeats: int = typer.Option(3, "--repeats", help="Runs of each; the median is reported."),
    what: str = typer.Option("navigator,synthesis,errors,integration15,integration21", "--what",
                             help="Comma-separated: navigator, synthesis, errors, "
                                  "integration15, integration21, filters (every filter x "
                                  "15/21 states x 1/10 Hz GNSS)."),
    no_pyins: bool = typer.Option(False, "--no-pyins", help="Skip the pyins comparison."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
) -> None:
    """Throughput (samples/s, warm kernels, median of the repeats) and peak memory of the
    navigator (and pyins on the same data), of the exact IMU synthesis, of the IMU error
    model and of the INS/GNSS filters; the machine load is printed beside the figures."""
    from .workflows.bench import BENCHMARKS, run_bench
    try:
        check_number(samples, "--samples", "a number of IMU samples", low=100)
        check_number(coning_samples, "--coning-samples", "samples per attitude update",
                      low=1, high=6)
        check_number(repeats, "--repeats", "a number of repeats", low=1)
        kinds = tuple(w.strip() for w in what.split(",") if w.strip())
        if not kinds:
            from .errors import OptionError
            raise OptionError(f"expected a comma-separated list of {', '.join(BENCHMARKS)}, "
                              f"got {plain(what)}", "--what")
        for w in kinds:
            check_choice(w, "--what", BENCHMARKS)
        result = run_bench(samples, coning_samples, with_pyins=not no_pyins, repeats=repeats,
                           what=kinds)
    except ValueError as exc:
        _fail(exc)
    if as_json:
        _emit_json(result)
        return
    from os import cpu_count
    console.print(f"machine load (1 min): {result['load']:.2f} on {cpu_count()} cores")
    labels = {"synthesis": "IMU synthesis", "errors": "IMU errors (STIM300)",
              "integration15": "INS/GNSS 15 states, cov 10 Hz, IMU 1 kHz",
              "integration21": "INS/GNSS 21 states, cov every sample, IMU 200 Hz"}
    for name, label in labels.items():
        if name in result:
            r = result[name]
            console.print(f"{label}: {r['samples_per_s'] / 1e6:.2f} M samples/s, "
                          f"peak {r['peak_bytes_per_sample']:.0f} bytes/sample")
    if "filters" in result:
        _print_filter_table(result["filters"])
    if "navigator" not in result:
        return
    ours = result["navigator"]
    console.print(f"navigator ({ours['config']}): {ours['samples_per_s'] / 1e6:.2f} M samples/s, "
                  f"peak {ours['peak_bytes_per_sample']:.0f} bytes/sample")
    if result["pyins"]:
        p = result["pyins"]
        console.print(f"pyins {p['version']}: {p['api']['samples_per_s'] / 1e6:.2f} M samples/s "
                      f"(API), {p['kernel']['samples_per_s'] / 1e6:.2f} M samples/s (kernel); "
                      f"ratio {result['ratio_vs_pyins_api']:.1f}x / "
                      f"{result['ratio_vs_pyins_kernel']:.1f}x (medians of {repeats})")
    elif no_pyins:
        console.print("pyins comparison skipped (--no-pyins)")
    else:
        console.print("pyins not installed (pip install python-ins): no comparison")


@app.command()
def simulate(
    scenario: Path = typer.Argument(..., help="Scenario TOML file, or a gnss-ins-sim motion "
                                    "definition CSV."),
    out: Path = typer.Option(..., "--out", help="Output directory."),
    as_json: bool = typer.Option(False, "--json", help="Print the scenario record as JSON."),
) -> None:
    """Simulate a scenario: truth trajectory, ideal and measured IMU, aiding data, and
    scenario.json with the resolved parameters, seed and file hashes; then print the
    navigate command (and write the navigate.toml) that matches the scenario."""
    from .workflows.simulate import load_scenario, run_simulate
    try:
        with JobProgress("simulating") as progress:
            record = run_simulate(load_scenario(scenario), out, progress=progress)
    except (InputError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(record)
    else:
        console.print(f"{record['samples']} IMU samples; written to {out}: "
                      + ", ".join(f["path"] for f in record["files"].values()),
                      markup=False, highlight=False)
        if "next" in record:
            console.print("next step (settings in navigate.toml):", markup=False,
                          highlight=False)
            sys.stdout.write(record["next"]["command"] + "\n")


@app.command()
def convert(
    src: Path = typer.Argument(..., metavar="IN", help="Input: IMU record, GNSS fixes or "
                               "trajectory in any format the loaders read (found by "
                               "content), or a KF-GINS YAML configuration."),
    out: Path = typer.Argument(..., metavar="OUT", help="Output; format by extension: .csv, "
                               ".parquet, .kml, .gpx, .geojson, .pos (RTKLIB), .nav "
                               "(KF-GINS), .toml (from a KF-GINS YAML)."),
    what: Optional[str] = typer.Option(None, "--what", help="imu | gnss | trajectory "
                                       "(default: from the content)."),
    imu_axes: Optional[str] = IMU_AXES_OPTION,
    columns: Optional[str] = COLUMNS_OPTION,
    gyro_unit: Optional[str] = GYRO_UNIT_OPTION,
    accel_unit: Optional[str] = ACCEL_UNIT_OPTION,
    time_unit: Optional[str] = TIME_UNIT_OPTION,
    mounting: Optional[str] = MOUNTING_OPTION,
    imu_tag: Optional[Path] = IMU_TAG_OPTION,
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Convert between file formats: IMU records, GNSS fixes and trajectories (to map
    formats KML/GPX/GeoJSON, RTKLIB .pos for rtkplot, KF-GINS .nav, CSV, Parquet), and a
    KF-GINS YAML configuration into navigate settings."""
    from .workflows.convert import run_convert
    try:
        check_axes(imu_axes)
        if imu_tag is not None and not Path(imu_tag).is_file():
            from .errors import OptionError
            raise OptionError(f"'{imu_tag}': no such file (the RTKLIB time-tag file of a raw "
                              "IMU log)", "--imu-tag")
        opts = _imu_options(imu_axes, columns, gyro_unit, accel_unit, time_unit, mounting,
                            imu_tag, None)
        summary = run_convert(src, out, what=what, imu_options=opts)
    except (InputError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
    elif summary["kind"] == "kf-gins yaml":
        console.print(f"navigate settings written to {summary['out']}; --init "
                      f"{summary['init']}", markup=False, highlight=False, soft_wrap=True)
        for key, why in summary["unmapped"].items():
            console.print(f"  not translated: {key}: {why}", markup=False, highlight=False)
    else:
        console.print(f"{summary['rows']} {summary['kind']} rows ({summary['t0']:.3f} .. "
                      f"{summary['t1']:.3f} s) -> {summary['out']}", markup=False,
                      highlight=False)


@app.command()
def budget(
    scenario: Path = typer.Argument(..., help="Scenario TOML (strapdown simulate or montecarlo "
                                    "format, optional [integration] table)."),
    duration: Optional[float] = typer.Option(None, "--duration", help="Analysis span [s] "
                                             "(default: the whole trajectory; free inertial "
                                             "only)."),
    criterion_position: float = typer.Option(100.0, "--criterion-position", help="Required "
                                             "final horizontal position sigma [m] (free "
                                             "inertial)."),
    dt: Optional[float] = typer.Option(None, "--dt", help="Covariance step [s] (default: 1 s "
                                       "free inertial, the Monte Carlo filter's 0.1 s aided)."),
    free_inertial: bool = typer.Option(False, "--free-inertial", help="Free-inertial budget "
                                       "even when the scenario has GNSS aiding."),
    as_json: bool = typer.Option(False, "--json", help="Print the budget as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Stacked variance plot (free "
                                        "inertial) or sigma history (aided), PNG."),
) -> None:
    """Error budget of the scenario by covariance analysis. With a [gnss] table: the
    covariance of the montecarlo filter with the scenario's aiding (GNSS, baro, odometer),
    which predicts the spread of a montecarlo ensemble; without: the free-inertial budget
    per error source and the permissible sensor errors for a final horizontal position
    requirement."""
    from .errors import OptionError
    from .io.atomic import PLOT_SUFFIXES, check_output_path
    from .workflows.montecarlo import budget_scenario
    try:
        check_output_path(plot, "--plot", suffixes=PLOT_SUFFIXES, inputs=[scenario],
                          what="plot file")
        if dt is not None and not (math.isfinite(dt) and dt > 0):
            raise OptionError(f"expected a covariance step > 0 s, got {float(dt)!r}", "--dt")
        if not (math.isfinite(criterion_position) and criterion_position > 0):
            raise OptionError(f"expected a position sigma > 0 m, got {float(criterion_position)!r}",
                              "--criterion-position")
        if duration is not None and not (math.isfinite(duration) and duration > 0):
            raise OptionError(f"expected a span > 0 s, got {float(duration)!r}", "--duration")
        sc, _ = budget_scenario(scenario)
        if sc.imu_model is None:
            raise InputError("the scenario has no [imu] table", file=str(scenario))
        span = float(sc.profile.duration)
        check_number(dt, "--dt", "a covariance step", low=0, high=span, low_open=True,
                      unit="s (the scenario lasts {:g} s)".format(span))
        check_number(duration, "--duration", "a span", low=0, high=span, low_open=True,
                      unit="s (the scenario lasts {:g} s)".format(span))
        aided = "gnss" in sc.aiding and not free_inertial
        if aided:
            if duration is not None:
                raise OptionError("the aided budget covers the whole scenario; use "
                                  "--free-inertial for a span", "--duration")
            _budget_aided(scenario, dt, as_json, plot)
            return
        why = "--free-inertial" if free_inertial else "no [gnss] table in the scenario"
        from .analysis.budget import error_budget, permissible_errors, plot_budget
        dt = 1.0 if dt is None else dt
        table, resp = error_budget(sc.profile, sc.imu_model, dt, duration=duration,
                                   return_responses=True)
        perm = permissible_errors(sc.profile, sc.imu_model, criterion_position, dt,
                                  duration=duration)
        if plot is not None:
            plot_budget(resp, str(plot))
    except (InputError, ValueError, OSError) as exc:
        _fail(exc)
    t_end = float(resp["total"].index[-1])
    if as_json:
        _emit_json({"mode": "free_inertial", "reason": why, "t_final": t_end,
                    "budget": table.reset_index().to_dict("records"),
                    "criterion_position": criterion_position,
                    "permissible": perm.reset_index().to_dict("records")})
        return
    tb = Table(title=f"error budget at t = {t_end:g} s (free inertial: {why})")
    for c in ("source", "sigma_pos_h [m]", "sigma_att [deg]", "share_pos", "share_att"):
        tb.add_column(c)
    for name, r in table.iterrows():
        tb.add_row(name, f"{r.sigma_pos_h:.4g}", f"{math.degrees(r.sigma_att):.4g}",
                   f"{r.share_pos:.3f}", f"{r.share_att:.3f}")
    console.print(tb)
    tp = Table(title=f"permissible sigma (SI) for sigma_h <= {criterion_position:g} m, "
               "equal shares")
    for c in ("source", "given", "permissible", "given/permissible"):
        tp.add_column(c)
    for name, r in perm.iterrows():
        tp.add_row(name, f"{r.given:.4g}", f"{r.permissible:.4g}", f"{r.ratio:.3g}")
    console.print(tp)


def _budget_aided(scenario: Path, dt: Optional[float], as_json: bool,
                  plot: Optional[Path]) -> None:
    """The aided branch of ``budget``: covariance of the Monte Carlo filter (printed)."""
    from .analysis.aided_budget import plot_aided_budget
    from .workflows.montecarlo import scenario_budget
    res = scenario_budget(str(scenario), dt_cov=dt)
    hist = res.pop("history")
    if plot is not None:
        plot_aided_budget(hist, str(plot))
    if as_json:
        _emit_json(res)
        return
    aids = ", ".join(res["aids"]) + (" (position and velocity)" if res["gnss_velocity"] else "")
    tb = Table(title=f"aided error budget at t = {res['t_final']:g} s (covariance of the "
               f"Monte Carlo filter, {res['states']} states, aids: {aids})")
    for c in ("state", "sigma", "unit"):
        tb.add_column(c)
    units = {"pos": ("m", 1.0), "vel": ("m/s", 1.0), "att": ("deg", 180.0 / math.pi),
             "bg": ("deg/h", 180.0 / math.pi * 3600.0), "ba": ("mg", 1e3 / 9.80665),
             "sg": ("ppm", 1e6), "sa": ("ppm", 1e6)}
    for name, v in res["final_sigma"].items():
        unit, k = units.get(name.split("_")[0], ("SI", 1.0))
        tb.add_row(name, f"{v * k:.4g}", unit)
    tb.add_row("horizontal", f"{res['sigma_pos_h']:.4g}", "m")
    tb.add_row("attitude", f"{math.degrees(res['sigma_att']):.4g}", "deg")
    console.print(tb)


@app.command()
def allan(
    file: Path = typer.Argument(..., help="IMU CSV (rates or increments)."),
    rate: Optional[float] = typer.Option(None, "--rate", help="Sample rate [Hz] (default: from t)."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the log-log plot to this PNG."),
    imu_axes: Optional[str] = IMU_AXES_OPTION,
    emit_config: Optional[Path] = typer.Option(
        None, "--emit-config", help="Write the filter noise mapped from the fit (an "
        "[integration] table in catalogue units, for navigate --config) to this TOML file."),
    report: Optional[Path] = typer.Option(
        None, "--report", help="Write an interactive HTML report to DIR/index.html (needs "
        "plotly: strapdown[report])."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON."),
) -> None:
    """Overlapping Allan deviation of a static IMU log with fitted noise terms
    (ARW/VRW, bias instability, rate random walk, rate ramp, quantization);
    optionally the INS/GNSS filter noise mapped from them (--emit-config)."""
    from .analysis.allan import allan_from_file, write_noise_config
    from .io.atomic import PLOT_SUFFIXES, check_output_path
    try:
        check_output_path(plot, "--plot", suffixes=PLOT_SUFFIXES, inputs=[file],
                          what="plot file")
        check_output_path(emit_config, "--emit-config", suffixes=(".toml",),
                          inputs=[file, plot], what="TOML file")
        check_axes(imu_axes)
        check_number(rate, "--rate", "a sample rate", low=1e-3, high=1e6, unit="Hz")
        with JobProgress("Allan variance"):
            result = allan_from_file(file, rate=rate, plot=plot, imu_axes=imu_axes)
        if emit_config is not None:
            result["integration"] = write_noise_config(result, emit_config)
        if report is not None:
            from .report.command_reports import allan_report
            result["report"] = str(allan_report(report, result))
    except (InputError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(result)
        return
    for sensor, axes in result["fit"].items():
        for axis, terms in axes.items():
            text = ", ".join(
                f"{k} dropped (not resolved by the record)" if v.get("dropped") else
                f"{k} {v.get('catalogue', v['value']):.4g} "
                f"{v.get('catalogue_unit', v['unit'])}" for k, v in terms.items())
            console.print(f"{sensor} {axis}: {text}", markup=False, highlight=False)
    for warning in result.get("warnings", []):
        console.print(f"warning: {warning}", markup=False, highlight=False, soft_wrap=True)
    if emit_config is not None:
        table = result["integration"]["table"]
        console.print(f"filter noise ([integration]) written to {emit_config}: "
                      + ", ".join(f"{k} = {v}" for k, v in table.items()))


class AlignMethod(str, Enum):
    analytic = "analytic"
    fine = "fine"
    two_position = "two-position"
    transfer = "transfer"


@app.command()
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
    from .io.atomic import PLOT_SUFFIXES, check_output_path
    from .workflows.align import parse_option_quantity, run_align, run_transfer_align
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
            from .report.command_reports import align_report
            out["report"] = str(align_report(report, out))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(out)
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


@study_app.command("integration")
def study_integration(
    steps: str = typer.Option("0.001,0.002,0.005,0.01,0.02", "--steps",
                              help="Comma-separated attitude update intervals [s]."),
    motion: str = typer.Option("oscillation", "--motion", help="oscillation | coning"),
    kind: str = typer.Option("increments", "--kind",
                             help="Gyro data for Fig. 2.10: increments | rates | analytic"),
    method: str = typer.Option("euler", "--method", help="Integration method for Fig. 2.10."),
    duration: float = typer.Option(10.0, "--duration", help="Integration time [s]."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write both tables to this CSV."),
) -> None:
    """Attitude error versus step and method for the four kinematic equations
    (the data of thesis Fig. 2.10 and 2.11)."""
    import pandas as pd
    from .workflows.study import run_integration_study, tables_to_records
    from .workflows.study_output import StudyOutputs, check_output, parse_floats
    try:
        step_list = parse_floats(steps, "--steps", positive=True, example="0.001,0.005,0.01")
        check_number(duration, "--duration", "a run length", low=0, low_open=True, unit="s")
        for h in step_list:
            check_number(h, "--steps", "attitude update intervals", low=duration / 1e7,
                          high=duration, unit="s (the --duration; at most 1e+07 updates)")
        check_choice(motion, "--motion", ("oscillation", "coning"))
        check_choice(kind, "--kind", ("increments", "rates", "analytic"))
        from .mechanization.integrators import get_method
        parse_option("--method", get_method, method)
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_integration_study(step_list, motion, kind, method, duration)
        with StudyOutputs() as outputs:
            outputs.table(pd.concat([result["fig_2_10"].assign(figure="2.10"),
                                     result["fig_2_11"].assign(figure="2.11")]), out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        _fail(exc)
    if as_json:
        _emit_json(tables_to_records(result))
        return
    console.print(f"Fig. 2.10 — {motion} motion, {kind}, method {method}:")
    console.print(result["fig_2_10"].to_string(index=False))
    console.print("Fig. 2.11 — heading error, quaternion, exact rate:")
    console.print(result["fig_2_11"].to_string(index=False))
    console.print("most to least accurate: " + " > ".join(result["ranking"]))


@study_app.command("damping")
def study_damping(
    zeta: float = typer.Option(0.3, "--zeta", help="Damping ratio of the damped runs."),
    duration: float = typer.Option(14400.0, "--duration", help="Simulated time [s]."),
    rate: float = typer.Option(5.0, "--rate", help="IMU rate [Hz]."),
    channel: str = typer.Option("east", "--channel", help="east | north"),
    dv0: float = typer.Option(1.0, "--dv0", help="Initial velocity error [m/s]."),
    accel_bias: float = typer.Option(0.0, "--accel-bias", help="Accelerometer bias [m/s^2]."),
    drift: float = typer.Option(0.01, "--drift", help="Gyro drift for the steady-tilt table "
                                "[deg/h]."),
    as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to this PNG."),
    out: Optional[Path] = typer.Option(None, "--out", help="Write the transient to this CSV."),
) -> None:
    """Schuler damping (thesis 2.5): error transient with and without damping
    (feedback and forward link around the first integrator) and the steady
    error from a constant gyro drift versus the gain."""
    from .workflows.study import check_damping_options, run_damping_study, tables_to_records
    from .workflows.study_output import StudyOutputs, check_output
    try:
        check_damping_options(zeta, duration, rate, channel, dv0, accel_bias, drift)
        out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
        result, fig = run_damping_study(zeta, duration, rate, channel, dv0, accel_bias, drift)
        with StudyOutputs() as outputs:
            outputs.table(result["transient"], out_path)
            outputs.figure(fig, plot_path)
    except ValueError as exc:
        _fail(exc)
    if as_json:
        rec = tables_to_records({k: v for k, v in result.items() if k != "transient"})
        _emit_json(rec)
        return
    console.print(f"peak ratio of successive extrema ({channel} channel, zeta {zeta}):")
    console.print(result["peaks"].to_string(index=False))
    console.print(f"steady tilt from a {drift} deg/h drift versus the damping ratio:")
    console.print(result["steady_tilt"].to_string(index=False))


def _calibrate(what: str, imu: Path, segments: Optional[Path], lat: Optional[float],
               alt: float, out: Optional[Path], rate: Optional[float], as_json: bool,
               report: Optional[Path] = None, method: str = "pairs",
               accel_unit: Optional[str] = None, gyro_unit: Optional[str] = None,
               static_gyro_limit: Optional[float] = None,
               static_accel_limit: Optional[float] = None) -> None:
    from .workflows.calibrate import run_calibrate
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
            from .report.command_reports import calibration_report
            summary["report"] = str(calibration_report(report, summary))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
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


def _calibrate_command(what: str, doc: str) -> None:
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


for _what, _doc in (
        ("session", "Accelerometer and gyro calibration from a session (six statics + "
                    "rotations or rate-table dwells)."),
        ("accel", "Accelerometer calibration (six or more static positions); writes [accel] "
                  "only."),
        ("gyro", "Gyro calibration (bias and g-sensitivity from statics, K from rotations or "
                 "rates); writes [gyro] only.")):
    _calibrate_command(_what, _doc)


@calibrate_app.command("multi-position")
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
    min_duration: Optional[float] = typer.Option(None, "--min-duration",
                                                 help="Shortest static pose [s]."),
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
    from .workflows.calibrate_multi import run_multi_position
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
            from .report.command_reports import calibration_report
            summary["report"] = str(calibration_report(report, summary))
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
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


@calibrate_app.command("reference")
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
    from .io.load import ImuOptions
    from .workflows.calibrate_reference import run_reference
    try:
        check_number(window, "--window", "an averaging window", low=0, low_open=True,
                      unit="s")
        check_axes(imu_axes)
        opts = ImuOptions(axes=imu_axes, gyro_unit=gyro_unit, accel_unit=accel_unit)
        summary = run_reference(imu, reference, out, imu_options=opts, lever_arm=lever_arm,
                                mounting=mounting_used, window=window,
                                g_sensitivity=g_sensitivity)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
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


@calibrate_app.command("apply")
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
    from .workflows.calibrate import run_apply
    try:
        check_number(rate, "--rate", "a sampling rate", low=0, low_open=True, unit="Hz")
        check_axes(imu_axes)
        check_rate_applies(rate, imu)
        summary = run_apply(imu, calibration, out, rate=rate, imu_axes=imu_axes,
                            accel_unit=accel_unit, gyro_unit=gyro_unit)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
    else:
        console.print(f"{summary['samples']} samples corrected ({', '.join(summary['triads'])})"
                      f" -> {out}")


class DetectorKind(str, Enum):
    parity = "parity"
    learned = "learned"


@app.command()
def diagnose(
    imu: Path = typer.Option(..., "--imu", help="Redundant-block IMU CSV: t, g1..gN [rad], "
                             "a1..aM [m/s] (increments over (t_prev, t])."),
    config: Path = typer.Option(..., "--config", help="TOML with [gyro_block], [accel_block] "
                                "(preset or axes, sigma), [detector] (pfa, window), "
                                "optional [navigator]."),
    detector: DetectorKind = typer.Option(DetectorKind.parity, "--detector",
                                          help="Fault detector."),
    model: Optional[Path] = typer.Option(None, "--model", help="Trained model file (with "
                                         "--detector learned)."),
    inject: Optional[list[str]] = typer.Option(
        None, "--inject", help="Inject a fault, block:sensor:kind:t0:magnitude[:t1], e.g. "
        "gyro:2:bias:300:4.8e-6 (sensor 1-based; magnitude in increment units). Repeatable."),
    init: Optional[str] = typer.Option(None, "--init", help="lat,lon,alt,VN,VE,VD,roll,pitch,"
                                       "heading: navigate with switch-over (needs --out)."),
    out: Optional[Path] = typer.Option(None, "--out", help="Output trajectory CSV (with --init)."),
    no_switchover: bool = typer.Option(False, "--no-switchover", help="Detect only; navigate "
                                       "on all sensors (the fault propagates)."),
    seed: int = typer.Option(0, "--seed", help="Seed of random injected faults."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON summary."),
) -> None:
    """Fault detection and isolation on a redundant sensor block; with --init/--out,
    navigation that excludes the isolated sensor (switch-over)."""
    from .workflows.diagnose import run_diagnose
    try:
        check_number(seed, "--seed", "a seed", low=0)
        if no_switchover and init is None:
            not_applicable("--no-switchover", "without --init/--out (it concerns the "
                            "navigation with switch-over)")
        summary = run_diagnose(imu, config, detector.value, model, inject or (), init, out,
                               switchover=not no_switchover, seed=seed)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(summary)
        return
    table = Table(title="fault detection")
    for col in ("block", "sensors", "detector", "first alarm [s]", "isolated sensor", "alarms"):
        table.add_column(col)
    for name, b in summary["blocks"].items():
        table.add_row(name, str(b["sensors"]), summary["detectors"][name],
                      "-" if b["first_alarm_time"] is None else f"{b['first_alarm_time']:.3f}",
                      "-" if b["isolated_sensor"] is None else str(b["isolated_sensor"]),
                      str(b["alarms"]))
    console.print(table)
    for ev in summary["events"]:
        sensor = "-" if ev["sensor"] is None else ev["sensor"]
        console.print(f"t = {ev['t']:.3f} s: {ev['block']} sensor {sensor} {ev['event']}")
    if "out" in summary:
        console.print(f"{summary['samples']} samples -> {summary['rows']} rows in "
                      f"{summary['out']} (switch-over {'on' if summary['switchover'] else 'off'})")



class McExecutor(str, Enum):
    serial = "serial"
    processes = "processes"
    dask = "dask"


@app.command()
def montecarlo(
    scenario: str = typer.Argument(..., help="Scenario TOML (strapdown simulate format, "
                                   "optional [integration] table: filter, states) or 'demo' "
                                   "(the demo flight shortened to 157 s)."),
    n: int = typer.Option(100, "-n", "--runs", help="Number of runs."),
    out: Path = typer.Option(..., "--out", help="Output directory (runs/*.parquet, "
                             "summary.parquet, ensemble.parquet)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Ensemble seed (default: the "
                                       "scenario's seed)."),
    executor: McExecutor = typer.Option(McExecutor.processes, "--executor",
                                        help="serial, processes (local) or dask."),
    workers: Optional[int] = typer.Option(None, "--workers", help="Worker processes "
                                          "(default: all cores)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler "
                                            "address tcp://host:port (implies dask)."),
    resume: bool = typer.Option(False, "--resume", help="Skip the runs already stored."),
    report: Optional[Path] = typer.Option(
        None, "--report", help="Write an interactive HTML report to DIR/index.html (needs "
        "plotly: strapdown[report])."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON."),
) -> None:
    """Monte Carlo ensemble of a simulated INS/GNSS scenario: independent reproducible
    seeds per run, results streamed to Parquet, resumable, local or Dask parallel."""
    from .analysis.montecarlo import MonteCarloRunError
    from .errors import OptionError
    from .workflows.montecarlo import run_scenario_montecarlo
    try:
        if n < 1:
            raise OptionError(f"expected a number of runs >= 1, got {n}", "--runs")
        if workers is not None and workers < 1:
            raise OptionError(f"expected a number of worker processes >= 1, got {workers}",
                              "--workers")
        check_number(seed, "--seed", "a seed", low=0)
        if executor == McExecutor.serial and workers is not None:
            not_applicable("--workers", "to --executor serial (one process runs every run)")
        if scheduler is not None and executor == McExecutor.serial:
            not_applicable("--scheduler", "to --executor serial (it is the address of a "
                            "dask scheduler)")
        if scheduler is not None and not re.fullmatch(r"(?:[a-z]+://)?[^:/\s]+:\d{1,5}",
                                                      scheduler):
            raise OptionError(f"expected a scheduler address such as tcp://host:8786, got "
                              f"{plain(scheduler)}", "--scheduler")
        if scheduler is not None and workers is not None:
            not_applicable("--workers", "with --scheduler (the dask cluster has its own "
                            "workers)")
        result = run_scenario_montecarlo(scenario, n, out, seed=seed, executor=executor.value,
                                         workers=workers, scheduler=scheduler, resume=resume,
                                         progress=not as_json)
        if report is not None:
            from .report.command_reports import montecarlo_report
            result["report"] = str(montecarlo_report(report, result))
    except (InputError, ValueError, OSError, ImportError, MonteCarloRunError) as exc:
        _fail(exc)
    if as_json:
        _emit_json(result)
        return
    from rich.markup import escape
    table = Table(title=f"Monte Carlo: {result['n']} runs (seed {result['seed']}; "
                        f"{result['executed']} run, {result['skipped']} found on disk)")
    for col in ("metric", "mean", "σ", "5 %", "50 %", "95 %"):
        table.add_column(col, justify="left" if col == "metric" else "right")
    for k, v in result["ensemble"].items():
        table.add_row(escape(k), *[f"{v[s]:.4g}" for s in ("mean", "std", "p5", "p50", "p95")])
    console.print(table)
    console.print(f"{result['seconds']:.1f} s; files in {out}")

# design studies of the improved computer (thesis 3.4), defined in their workflow modules
# (light to import: the numerical modules load when a study runs)
from .workflows import study_bandwidth as _study_bandwidth  # noqa: E402
from .workflows import study_requirements as _study_requirements  # noqa: E402
from .workflows import study_wordlength as _study_wordlength  # noqa: E402

for _study in (_study_bandwidth, _study_wordlength, _study_requirements):
    _study.register(study_app)


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
