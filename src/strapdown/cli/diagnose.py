"""``strapdown diagnose``: fault detection and isolation on a redundant sensor block
(:mod:`strapdown.workflows.diagnose`)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_number, not_applicable
from ..errors import AlgorithmError, InputError
from .options import DetectorKind
from .output import console, emit_json, fail, start_compute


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
    start_compute()
    from rich.table import Table
    from ..workflows.diagnose import run_diagnose
    try:
        check_number(seed, "--seed", "a seed", low=0)
        if no_switchover and init is None:
            not_applicable("--no-switchover", "without --init/--out (it concerns the "
                            "navigation with switch-over)")
        summary = run_diagnose(imu, config, detector.value, model, inject or (), init, out,
                               switchover=not no_switchover, seed=seed)
    except (InputError, AlgorithmError, ValueError, OSError) as exc:
        fail(exc)
    if as_json:
        emit_json(summary)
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


def register(app: typer.Typer) -> None:
    """Add ``diagnose`` to the root app."""
    app.command()(diagnose)
