"""The studies behind ``strapdown study wordlength`` (thesis Fig. 3.5) and ``strapdown study
methods`` (Fig. 2.10, 2.11 with the computing cost).

:func:`run_wordlength_study` and :func:`run_methods_study` return ``(result, figure)``,
``result`` a dict of tidy tables and scalars. The commands are defined in
:mod:`strapdown.cli.study`.
"""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any, Sequence

if TYPE_CHECKING:   # numpy, pandas and matplotlib load only when a study runs (fast CLI start)
    from matplotlib.figure import Figure

__all__ = ["WORDLENGTH_DEFAULT_BITS", "WORDLENGTH_DEFAULT_CYCLES", "MAX_RUN_CYCLES",
           "run_wordlength_study", "run_methods_study"]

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
