"""Tutorial: a Monte Carlo ensemble of a simulated INS/GNSS scenario on a Dask cluster, and
the filter's consistency (NEES).

    python examples/tutorial_montecarlo_dask.py [--quick] [--out DIR] [--scheduler ADDR]

Each run simulates ``examples/scenarios/mc_car_short.toml`` (80 s car drive, STIM300-class
IMU with only the error terms the 15-state filter models, GNSS with a 15 s outage, baro,
odometer) with its own seed from one ``numpy.random.SeedSequence``, navigates it, and stores
its errors and NEES (normalized estimation error squared of position, velocity and
attitude: 9 states) in ``runs/*.parquet``. The ensemble is the same bit for bit whether the
runs go serially, to local processes or to a Dask cluster, and ``--resume`` skips the runs
already stored. Without ``--scheduler`` the tutorial starts a
``dask.distributed.LocalCluster`` of two worker processes. The same with the command line::

    strapdown montecarlo examples/scenarios/mc_car_short.toml -n 100 --executor dask \
        --workers 2 --out out/mc
    strapdown montecarlo examples/scenarios/mc_car_short.toml -n 100 \
        --scheduler tcp://HOST:8786 --out out/mc        # an existing cluster

A consistent filter has a mean NEES of about 9 (the number of states) over the ensemble:
above, the filter is over-confident (it does not model some sensor error); below,
pessimistic.
"""
from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from strapdown.workflows.montecarlo import run_scenario_montecarlo

SCENARIO = Path(__file__).resolve().parent / "scenarios" / "mc_car_short.toml"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "montecarlo-dask")
    parser.add_argument("--quick", action="store_true", help="4 runs instead of 100")
    parser.add_argument("--scheduler", default=None,
                        help="address of a running Dask scheduler (default: a LocalCluster)")
    args = parser.parse_args(argv)
    n = 4 if args.quick else 100
    out = args.out / "mc"

    if args.scheduler is None:
        from dask.distributed import LocalCluster
        # processes: each run is numerical Python (numba kernels), one thread per worker
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=logging.ERROR) as cluster:
            print(f"Dask LocalCluster at {cluster.scheduler_address}, 2 workers")
            res = run_scenario_montecarlo(SCENARIO, n, out, executor="dask",
                                          scheduler=cluster.scheduler_address,
                                          progress=False)
    else:
        res = run_scenario_montecarlo(SCENARIO, n, out, executor="dask",
                                      scheduler=args.scheduler, progress=False)
    print(f"{res['n']} runs (ensemble seed {res['seed']}) in {res['seconds']:.1f} s; "
          f"files in {res['out']}")
    for key in ("horizontal_rms_m", "nees_mean"):
        if key in res["ensemble"]:
            e = res["ensemble"][key]
            print(f"  {key}: mean {e['mean']:.4g}, 5 % {e['p5']:.4g}, 95 % {e['p95']:.4g}")
    c = res["consistency"]
    lo, hi = c["bounds"]
    print(f"mean NEES {c['nees_mean']:.2f} for {c['states']} states, "
          f"{c['probability']:.0%} bounds [{lo:.2f}, {hi:.2f}]: "
          f"{'consistent' if c['consistent'] else 'NOT consistent'}")
    if not c["consistent"]:
        print("check failed: the filter is not consistent on this scenario")
        return 1
    print("check passed: the filter is consistent (mean NEES inside its bounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
