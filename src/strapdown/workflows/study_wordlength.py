"""``strapdown study wordlength`` (thesis Fig. 3.5) and ``strapdown study methods``
(Fig. 2.10, 2.11 with the computing cost).

:func:`run_wordlength_study` and :func:`run_methods_study` return ``(result, figure)``,
``result`` a dict of tidy tables and scalars; :func:`register` adds the two typer
commands to the ``study`` sub-application (the lead calls it from ``cli.py``).
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional, Sequence

if TYPE_CHECKING:   # numpy, pandas and matplotlib load only when a study runs (fast CLI start)
    from matplotlib.figure import Figure

__all__ = ["WORDLENGTH_DEFAULT_BITS", "WORDLENGTH_DEFAULT_CYCLES", "run_wordlength_study",
           "run_methods_study", "register"]

#: Default resolution of the word-length study: 11 word lengths × 13 cycles (4 per decade,
#: 0.1 … 20 ms) × 9 cones (3 frequencies × 3 phases), 4 s runs, 2 algorithms.
WORDLENGTH_DEFAULT_BITS = (16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 53)
#: Most quaternion cycles one run of the word-length study may take (--duration / cycle).
MAX_RUN_CYCLES = 10_000_000
WORDLENGTH_DEFAULT_CYCLES = tuple(float(f"{1e-4 * 200.0 ** (k / 12):.3g}") for k in range(13))


def run_wordlength_study(cycles: Sequence[float] = WORDLENGTH_DEFAULT_CYCLES,
                         bits: Sequence[int] = WORDLENGTH_DEFAULT_BITS,
                         arithmetic: str = "float", half_angle_deg: float = 1.0,
                         freqs: Sequence[float] = (2.0, 5.0, 10.0),
                         phases: Sequence[float] = (0.0, 2.1, 4.2), duration: float = 4.0,
                         n_inner: int = 10, frac_bits: int | None = None,
                         required: float = 0.01, workers: int | None = None,
                         progress: bool = False) -> tuple[dict[str, Any], Figure]:
    """Total/methodical/computational drift vs cycle and word length; minima and optimum.

    The (algorithm, cycle) cases run through :func:`strapdown.analysis.sweep.run_sweep` on
    ``workers`` processes (None: all local cores) with a progress bar if ``progress``.

    See :func:`strapdown.analysis.wordlength.wordlength_drift` for the parameters
    (``half_angle_deg`` in degrees). ``required`` [arcsec/s] is the drift the optimal
    (cycle, word length) pair must meet (thesis Fig. 3.5 quotes 0.01 arcsec/s).

    Returns
    -------
    result, figure
        ``result``: ``drift`` (full table), ``minima`` (minimum over the cycle per N),
        ``optimum`` (:func:`~strapdown.analysis.wordlength.optimal_pair`), ``scaling``
        (slope of log2 computational drift vs N; -1 expected), ``improvement``
        (rotation-vector vs quaternion computational drift), ``summary`` scalars and
        ``resolution`` (the grid and the run time).
    """
    import numpy as np
    from ..analysis import wordlength as wl
    t0 = time.perf_counter()
    df = wl.wordlength_drift(cycles, bits, wl.ALGORITHMS, arithmetic, math.radians(half_angle_deg),
                             freqs, phases, duration, n_inner, frac_bits, workers=workers,
                             progress=progress)
    minima = wl.drift_minima(df)
    optimum = wl.optimal_pair(minima, required)
    scaling = wl.bits_scaling(df)
    improvement = wl.rotvec_improvement(df)
    fig = wl.plot_wordlength(df, minima)
    fig.suptitle(f"{arithmetic} arithmetic, cones θ = {half_angle_deg}° at {list(freqs)} Hz, "
                 f"T = {duration} s, rotvec i = {n_inner}", fontsize=9)
    fig.tight_layout()
    summary = {
        "median_bits_slope": {a: float(g["slope"].median())
                              for a, g in scaling.groupby("algorithm")},
        "median_improvement_same_cycle": float(np.nanmedian(improvement["same_cycle"]))
        if len(improvement) else float("nan"),
        "median_improvement_same_methodical":
            float(np.nanmedian(improvement["same_methodical"]))
            if len(improvement) and np.isfinite(improvement["same_methodical"]).any()
            else float("nan"),
    }
    result = {"arithmetic": arithmetic, "half_angle_deg": half_angle_deg, "freqs": list(freqs),
              "phases": list(phases), "duration": duration, "n_inner": n_inner,
              "required": required, "drift": df, "minima": minima, "optimum": optimum,
              "scaling": scaling, "improvement": improvement, "summary": summary,
              "resolution": {"cycles": len(list(cycles)), "bits": len(list(bits)),
                             "cones": len(list(freqs)) * len(list(phases)),
                             "runtime_s": time.perf_counter() - t0}}
    return result, fig


def run_methods_study(steps: Sequence[float] = (0.002, 0.005, 0.01, 0.02, 0.05),
                      motion: str = "oscillation", duration: float = 10.0,
                      kind: str = "analytic", ref_step: float = 0.01,
                      time_updates: int = 20000) -> tuple[dict[str, Any], Figure]:
    """Error vs step for every equation and method, with the cost per update (trade-off).

    Returns
    -------
    result, figure
        ``result``: ``errors`` (table of
        :func:`~strapdown.analysis.integration_errors.integration_errors`), ``cost``
        (flops, special functions, measured ns per update), ``tradeoff`` (the error at
        ``ref_step`` joined with the cost, sorted by error) and ``resolution``.
    """
    import numpy as np
    from ..analysis.methods_cost import methods_cost, plot_methods_cost
    t0 = time.perf_counter()
    errors, cost = methods_cost(steps, motion=motion, duration=duration, kind=kind,
                                time_updates=time_updates)
    fig = plot_methods_cost(errors, cost, ref_step)
    st = np.array(sorted(errors["step"].unique()))
    ref = float(st[np.argmin(np.abs(np.log(st / ref_step)))])
    trade = (errors[errors["step"] == ref][["representation", "method", "error_arcsec"]]
             .merge(cost, on=["representation", "method"])
             .sort_values("error_arcsec", key=np.abs).reset_index(drop=True))
    result = {"motion": motion, "kind": kind, "duration": duration, "ref_step": ref,
              "errors": errors, "cost": cost, "tradeoff": trade,
              "resolution": {"steps": len(st), "time_updates": time_updates,
                             "runtime_s": time.perf_counter() - t0}}
    return result, fig


def _say(console, text: str) -> None:
    # markup off: "[arcsec/s]" would otherwise be taken for a rich style tag and dropped
    console.print(text, markup=False, highlight=False, soft_wrap=True)


def _records(result: dict[str, Any]) -> dict[str, Any]:
    import pandas as pd
    return {k: (v.to_dict(orient="records") if isinstance(v, pd.DataFrame) else v)
            for k, v in result.items()}


def register(study_app) -> None:
    """Add ``study wordlength`` and ``study methods`` to the typer app ``study_app``."""
    import typer

    from ..cli_checks import check_number as _check_number
    from ..cli_checks import check_choice as _check_choice
    from ..cli_checks import not_applicable as _not_applicable

    def _cli():
        from .. import cli
        return cli

    def _floats(text: str, option: str, example: str = "0.001,0.01") -> list[float]:
        from .study_output import parse_floats
        return parse_floats(text, option, positive=True, example=example)

    @study_app.command("wordlength")
    def study_wordlength(
        cycles: str = typer.Option(",".join(f"{c:g}" for c in WORDLENGTH_DEFAULT_CYCLES),
                                   "--cycles", help="Comma-separated cycle lengths [s]."),
        bits: str = typer.Option(",".join(str(b) for b in WORDLENGTH_DEFAULT_BITS), "--bits",
                                 help="Comma-separated word lengths N (mantissa or word bits)."),
        arithmetic: str = typer.Option("float", "--arithmetic", help="float | fixed"),
        half_angle: float = typer.Option(1.0, "--half-angle", help="Cone half-angle [deg]."),
        freqs: str = typer.Option("2,5,10", "--freqs", help="Coning frequencies [Hz]."),
        duration: float = typer.Option(4.0, "--duration", help="Run length [s]."),
        n_inner: int = typer.Option(10, "--n-inner",
                                    help="Rotation-vector steps per quaternion step."),
        frac_bits: Optional[int] = typer.Option(None, "--frac-bits",
                                                help="Fixed point: fraction bits (N-2)."),
        required: float = typer.Option(0.01, "--required",
                                       help="Required drift for the optimum [arcsec/s]."),
        as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
        plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to PNG."),
        out: Optional[Path] = typer.Option(None, "--out", help="Write the drift table (CSV)."),
    ) -> None:
        """Drift of the modelled inertial frame vs cycle length and processor word length,
        quaternion (3rd order) and rotation-vector (Savage) algorithms (thesis Fig. 3.5)."""
        cli = _cli()
        from ..analysis.sweep import SweepCaseError
        from ..errors import OptionError
        from .study_output import StudyOutputs, check_number, check_output, parse_ints
        try:
            cyc = _floats(cycles, "--cycles")
            word = parse_ints(bits, "--bits", example="16,24,32")
            fr = _floats(freqs, "--freqs", "2,5,10")
            check_number(half_angle, "--half-angle", positive=True, upper=90.0)
            check_number(duration, "--duration", positive=True)
            check_number(required, "--required", positive=True)
            for c in cyc:
                _check_number(c, "--cycles", "cycle lengths", low=0, high=duration,
                                  low_open=True, unit="s (the --duration)")
            for f in fr:
                _check_number(f, "--freqs", "coning frequencies", low=0,
                                  high=0.5 / max(cyc), low_open=True, high_open=True,
                                  unit=f"Hz (the Nyquist frequency of the longest --cycles "
                                       f"{max(cyc):g} s)")
            _check_number(duration, "--duration", "a run length", low=0, low_open=True,
                              high=MAX_RUN_CYCLES * min(cyc),
                              unit=f"s (at most {MAX_RUN_CYCLES:.0e} cycles of the shortest "
                                   "--cycles)")
            if n_inner < 1:
                raise OptionError(f"expected an integer >= 1; got {n_inner}", "--n-inner")
            if arithmetic not in ("float", "fixed"):
                raise OptionError(f"expected float or fixed; got {arithmetic!r}",
                                  "--arithmetic")
            lo_bits, hi_bits = (2, 53) if arithmetic == "float" else (4, 63)
            for b in word:
                _check_number(b, "--bits", f"{arithmetic} word lengths", low=lo_bits,
                                  high=hi_bits, unit="bits")
            if frac_bits is not None:
                if arithmetic != "fixed":
                    _not_applicable("--frac-bits", f"to --arithmetic {arithmetic} (it is "
                                        "the fraction of a fixed-point word)")
                _check_number(frac_bits, "--frac-bits", "fraction bits", low=1,
                                  high=min(word) - 1, unit="(below the shortest --bits)")
            out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
            result, fig = run_wordlength_study(
                cyc, word, arithmetic, half_angle, fr, duration=duration, n_inner=n_inner,
                frac_bits=frac_bits, required=required, workers=None,
                progress=not as_json)
            with StudyOutputs() as outputs:
                outputs.table(result["drift"], out_path)
                outputs.figure(fig, plot_path)
        except (ValueError, SweepCaseError) as exc:   # a failed case: one line, no traceback
            cli._fail(exc)
        if as_json:
            cli._emit_json(_records(result))
            return
        con = cli.console
        _say(con, "minimum total drift over the cycle length [arcsec/s]:")
        _say(con, result["minima"].to_string(index=False))
        _say(con, f"optimal (cycle, word length) for drift <= {required} arcsec/s:")
        _say(con, result["optimum"].to_string(index=False))
        _say(con, f"summary: {result['summary']}")
        _say(con, f"resolution: {result['resolution']}")

    @study_app.command("methods")
    def study_methods(
        steps: str = typer.Option("0.002,0.005,0.01,0.02,0.05", "--steps",
                                  help="Comma-separated update intervals [s]."),
        motion: str = typer.Option("oscillation", "--motion", help="oscillation | coning"),
        duration: float = typer.Option(10.0, "--duration", help="Integration time [s]."),
        kind: str = typer.Option("analytic", "--kind", help="analytic | rates | increments"),
        ref_step: float = typer.Option(0.01, "--ref-step",
                                       help="Step of the trade-off panels [s]."),
        time_updates: int = typer.Option(20000, "--time-updates",
                                         help="Updates per timing run (0: no timing)."),
        as_json: bool = typer.Option(False, "--json", help="Print the tables as JSON."),
        plot: Optional[Path] = typer.Option(None, "--plot", help="Write the figure to PNG."),
        out: Optional[Path] = typer.Option(None, "--out", help="Write the trade-off (CSV)."),
    ) -> None:
        """Error vs step for every kinematic equation and method, beside the computing cost
        per update (flops and measured time): the method trade-off (Fig. 2.10, 2.11)."""
        cli = _cli()
        from ..errors import OptionError
        from .study_output import StudyOutputs, check_number, check_output
        try:
            st = _floats(steps, "--steps", "0.002,0.01,0.05")
            check_number(duration, "--duration", positive=True)
            check_number(ref_step, "--ref-step", positive=True)
            for option, h in [("--steps", h) for h in st] + [("--ref-step", ref_step)]:
                _check_number(h, option, "update intervals", low=duration / 1e7, high=duration,
                              unit="s (the --duration; at most 1e+07 updates)")
            _check_choice(motion, "--motion", ("oscillation", "coning"))
            _check_choice(kind, "--kind", ("analytic", "rates", "increments"))
            if not 0 <= time_updates <= 10_000_000:
                raise OptionError(f"expected an integer in 0..10000000; got {time_updates}",
                                  "--time-updates")
            out_path, plot_path = check_output(out, "--out"), check_output(plot, "--plot")
            result, fig = run_methods_study(st, motion, duration, kind, ref_step,
                                            time_updates)
            with StudyOutputs() as outputs:
                outputs.table(result["tradeoff"], out_path)
                outputs.figure(fig, plot_path)
        except ValueError as exc:
            cli._fail(exc)
        if as_json:
            cli._emit_json(_records(result))
            return
        _say(cli.console, f"error at h = {result['ref_step']} s and cost per update:")
        _say(cli.console, result["tradeoff"].to_string(index=False))
        _say(cli.console, f"resolution: {result['resolution']}")
