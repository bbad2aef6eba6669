"""``strapdown budget`` predicts a ``strapdown montecarlo`` ensemble.

Runs the Monte Carlo ensemble of a consistent scenario (default
``examples/scenarios/mc_car_short.toml``: only the sensor errors the filter models),
then prints (1) the mean NEES of the nine navigation states against the 99 % χ²(9N)/N
bounds of N runs, overall and per epoch, and (2) for each state the final σ of the
aided budget (:func:`strapdown.workflows.montecarlo.scenario_budget`) against the 99 %
interval of the true σ given the ensemble's sample σ
(:func:`strapdown.analysis.aided_budget.chi2_sigma_bounds`).

Run: ``python benchmarks/montecarlo_budget.py [--runs 40] [--scenario FILE] [--workers 2]``.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.stats import chi2

from strapdown.analysis import montecarlo as mc
from strapdown.analysis.aided_budget import chi2_sigma_bounds
from strapdown.workflows.montecarlo import (MC_STATE_COLUMNS, run_scenario_montecarlo,
                                            scenario_budget)

SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "mc_car_short.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--scenario", default=str(SCENARIO))
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    n = args.runs
    with tempfile.TemporaryDirectory() as tmp:
        tic = time.perf_counter()
        run_scenario_montecarlo(args.scenario, n, tmp, executor="processes",
                                workers=args.workers, progress=False)
        print(f"{n} runs of {Path(args.scenario).name} in {time.perf_counter() - tic:.1f} s")
        runs = [mc.read_run(tmp, i)[1] for i in range(n)]
    nees = np.stack([r["nees"].to_numpy() for r in runs])
    per_epoch = nees.mean(axis=0)
    lo, hi = chi2.ppf([0.005, 0.995], 9 * n) / n
    inside = np.mean((per_epoch >= lo) & (per_epoch <= hi))
    print(f"mean NEES {nees.mean():.3f} (99 % bounds of the mean of {n} runs [{lo:.2f}, "
          f"{hi:.2f}]); per-epoch ensemble mean inside at {inside:.1%} of {len(per_epoch)} "
          f"epochs; final epoch {per_epoch[-1]:.2f}")
    budget = scenario_budget(args.scenario)
    deg = np.pi / 180.0
    for col, state in MC_STATE_COLUMNS.items():
        x = np.array([r[col].iloc[-1] for r in runs]) * (deg if col.startswith("att") else 1.0)
        s = x.std(ddof=1)
        low, high = chi2_sigma_bounds(s, n)
        b = budget["final_sigma"][state]
        print(f"{state:6s} ensemble σ {s:.4g}, 99 % interval [{float(low):.4g}, "
              f"{float(high):.4g}], budget σ {b:.4g}: "
              f"{'inside' if low <= b <= high else 'OUTSIDE'}")


if __name__ == "__main__":
    main()
