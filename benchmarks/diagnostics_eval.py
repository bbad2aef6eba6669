"""Fault detection and isolation on a redundant block: parity-space and learned detectors.

Run from the repository root (about 1 minute on 2 cores)::

    python benchmarks/diagnostics_eval.py [--out DIR] [--runs N]

For the ``cone6`` block (six single-axis sensors, σ = 0.01 per sample, 100 Hz) and
every fault kind of :func:`strapdown.diagnostics.evaluate.default_grid` over a grid of
magnitudes, on the same simulated records for every detector: detection probability,
false-alarm rate per hour (long fault-free runs), median detection delay and correct
isolation rate (:func:`strapdown.diagnostics.evaluate.evaluate`); ROC curves for a 2σ
bias (:func:`~strapdown.diagnostics.evaluate.roc`). Detectors: the parity-space test
on the window energy (``test="energy"``, χ²((n-3) N)), the parity bias GLR
(``test="both"``: energy or window mean, each at pfa/2) and the learned MLP
(:class:`~strapdown.diagnostics.learned.LearnedDetector`, trained here on 20 000
simulated windows). The learned features include the window-mean GLR, so the fair
parity comparison is ``test="both"``. Prints the table (CSV in ``--out`` with the two
figures).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd


def main(argv=None) -> int:
    from strapdown.diagnostics.block import RedundantBlock
    from strapdown.diagnostics.evaluate import (default_grid, evaluate, plot_evaluation,
                                                plot_roc, roc)
    from strapdown.diagnostics.learned import LearnedDetector
    from strapdown.diagnostics.parity import ParityDetector
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--runs", type=int, default=200)
    a = ap.parse_args(argv)
    tic = time.perf_counter()
    block, sigma, rate = RedundantBlock.from_preset("cone6"), 0.01, 100.0
    learned = LearnedDetector.train(block, sigma, np.random.default_rng(0), n_windows=20000,
                                    n_validation=20000, pfa=1e-3)
    detectors = {"parity energy (pfa 1e-3, N=10)": ParityDetector(block, sigma, 1e-3, 10),
                 "parity both (pfa 1e-3, N=10)": ParityDetector(block, sigma, 1e-3, 10,
                                                                test="both"),
                 "learned (pfa 1e-3, W=20)": learned}
    grid = default_grid(sigma, rate)
    table = evaluate(detectors, block, sigma, rate, faults=grid, n_runs=a.runs,
                     rng=np.random.default_rng(1), fault_free_runs=20,
                     fault_free_samples=18000)
    pd.set_option("display.width", 200)
    print(table.drop(columns=["n_runs"]).round(4).to_string(index=False))
    curves = {
        "parity energy": roc(lambda p: ParityDetector(block, sigma, p, 10),
                             [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 3e-2], block, sigma, rate,
                             kind="bias", magnitude=2 * sigma, n_runs=300,
                             rng=np.random.default_rng(2), fault_free_runs=10,
                             fault_free_samples=18000),
        "parity both": roc(lambda p: ParityDetector(block, sigma, p, 10, test="both"),
                           [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 3e-2], block, sigma, rate,
                           kind="bias", magnitude=2 * sigma, n_runs=300,
                           rng=np.random.default_rng(2), fault_free_runs=10,
                           fault_free_samples=18000),
        "learned": roc(learned.with_pfa, [1e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2], block,
                       sigma, rate, kind="bias", magnitude=2 * sigma, n_runs=300,
                       rng=np.random.default_rng(2), fault_free_runs=10,
                       fault_free_samples=18000)}
    for name, df in curves.items():
        print(f"\nROC {name} (bias 2σ)")
        print(df.round(5).to_string(index=False))
    if a.out is not None:
        a.out.mkdir(parents=True, exist_ok=True)
        table.to_csv(a.out / "evaluation_cone6.csv", index=False)
        plot_roc(curves).savefig(a.out / "roc_cone6.png", dpi=100)
        plot_evaluation(table, "bias").savefig(a.out / "evaluation_bias.png", dpi=100)
    print(f"\nruntime {time.perf_counter() - tic:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
