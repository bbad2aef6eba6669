"""Throughput of the Monte Carlo runner: serial, 1 and 2 worker processes, a 2-worker Dask
LocalCluster (:func:`strapdown.analysis.montecarlo.benchmark`).

The run is :func:`strapdown.workflows.montecarlo.default_run_fn`, the shortened demo flight
(157 s at 200 Hz, 21 states); the runner itself knows no scenario, the run function is
passed in. Run: ``python benchmarks/montecarlo_throughput.py [N]`` (``N`` runs per case,
default 8; the Dask case needs ``pip install 'strapdown[distributed]'``).
"""
from __future__ import annotations

import sys

from strapdown.analysis.montecarlo import benchmark
from strapdown.workflows.montecarlo import default_run_fn


def main() -> None:
    res = benchmark(default_run_fn(), int(sys.argv[1]) if len(sys.argv) > 1 else 8)
    for k in ("serial", "processes_1", "processes_2", "dask_2"):
        r = res[k]
        print(f"{k:12s} {r['runs_per_s']:.3f} runs/s ({r['seconds_per_run']:.3f} s/run, "
              f"n={r['n']})")
    print(f"parallel efficiency 2 workers: processes {res['efficiency_processes']:.2f}, "
          f"dask {res['efficiency_dask']:.2f}; overhead per run "
          f"{res['overhead_per_run_s'] * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
