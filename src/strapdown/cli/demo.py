"""``strapdown demo``: the simulated demo flight and the closed-form check of every attitude
algorithm (:mod:`strapdown.workflows.demo`)."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_number
from ..errors import AlgorithmError, InputError
from ..progress import JobProgress
from .output import console, emit_json, fail, start_compute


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
    start_compute()
    from rich.table import Table
    from ..workflows.demo import DEMO_SEED, run_demo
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
        fail(exc)
    if as_json:
        emit_json(result)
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


def register(app: typer.Typer) -> None:
    """Add ``demo`` to the root app."""
    app.command()(demo)
