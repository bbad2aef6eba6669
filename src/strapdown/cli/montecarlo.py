"""``strapdown montecarlo``: a Monte Carlo ensemble of a simulated INS/GNSS scenario
(:mod:`strapdown.workflows.montecarlo`)."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_number, not_applicable, plain
from ..errors import InputError
from .options import McExecutor
from .output import console, emit_json, fail, start_compute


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
    start_compute()
    from rich.table import Table
    from ..analysis.montecarlo import MonteCarloRunError
    from ..errors import OptionError
    from ..workflows.montecarlo import run_scenario_montecarlo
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
            from ..report.command_reports import montecarlo_report
            result["report"] = str(montecarlo_report(report, result))
    except (InputError, ValueError, OSError, ImportError, MonteCarloRunError) as exc:
        fail(exc)
    if as_json:
        emit_json(result)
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


def register(app: typer.Typer) -> None:
    """Add ``montecarlo`` to the root app."""
    app.command()(montecarlo)
