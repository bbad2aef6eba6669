"""``strapdown budget``: the error budget of a scenario by covariance analysis, free inertial
or aided (:mod:`strapdown.analysis.budget`, :mod:`strapdown.analysis.aided_budget`)."""
from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

import typer

from ..cli_checks import check_number
from ..errors import InputError
from .output import console, emit_json, fail, start_compute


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
    start_compute()
    from rich.table import Table
    from ..errors import OptionError
    from ..io.atomic import PLOT_SUFFIXES, check_output_path
    from ..workflows.montecarlo import budget_scenario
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
        from ..analysis.budget import error_budget, permissible_errors, plot_budget
        dt = 1.0 if dt is None else dt
        table, resp = error_budget(sc.profile, sc.imu_model, dt, duration=duration,
                                   return_responses=True)
        perm = permissible_errors(sc.profile, sc.imu_model, criterion_position, dt,
                                  duration=duration)
        if plot is not None:
            plot_budget(resp, str(plot))
    except (InputError, ValueError, OSError) as exc:
        fail(exc)
    t_end = float(resp["total"].index[-1])
    if as_json:
        emit_json({"mode": "free_inertial", "reason": why, "t_final": t_end,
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
    from rich.table import Table
    from ..analysis.aided_budget import plot_aided_budget
    from ..workflows.montecarlo import scenario_budget
    res = scenario_budget(str(scenario), dt_cov=dt)
    hist = res.pop("history")
    if plot is not None:
        plot_aided_budget(hist, str(plot))
    if as_json:
        emit_json(res)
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


def register(app: typer.Typer) -> None:
    """Add ``budget`` to the root app."""
    app.command()(budget)
