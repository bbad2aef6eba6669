"""Tutorial: simulate a scenario, navigate it aided by the simulated GNSS, compare with the
truth, and write the HTML report and a PNG plot.

    python examples/tutorial_simulate_navigate.py [--quick] [--out DIR]

The same with the command line::

    strapdown simulate examples/scenarios/car_drive.toml --out out/car
    strapdown navigate --imu out/car/imu.csv --init ... --gnss out/car/gnss.csv \
        --config out/car/navigate.toml --truth out/car/truth.csv --report out/car/report \
        --out out/car/navigate.csv

(``strapdown simulate`` prints the whole ``navigate`` line with the ``--init`` of the
scenario.)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from strapdown.analysis.metrics import trajectory_errors
from strapdown.io import read_trajectory
from strapdown.report import plots
from strapdown.workflows.navigate import load_navigate_config, run_navigate_aided
from strapdown.workflows.simulate import load_scenario, run_simulate

SCENARIOS = Path(__file__).resolve().parent / "scenarios"
MAX_HORIZONTAL_RMS_M = 5.0       # the tutorial's own check: GNSS fixes have sigma 1.5-3 m


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "simulate-navigate")
    parser.add_argument("--quick", action="store_true",
                        help="80 s scenario (mc_car_short) instead of the 10 min car drive")
    args = parser.parse_args(argv)
    scenario = SCENARIOS / ("mc_car_short.toml" if args.quick else "car_drive.toml")
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    # 1. simulate: truth, ideal and measured IMU, GNSS (and baro, odometer) files
    record = run_simulate(load_scenario(scenario), out / "sim")
    step = record["next"]                  # what `strapdown simulate` suggests to run next
    print(f"simulated {scenario.name}: {record['samples']} IMU samples in {out / 'sim'}")
    print(f"CLI equivalent of the next step:\n  {step['command']}")

    # 2. navigate: INS/GNSS with the settings matching the simulated sensors
    nav_table, integ_table = load_navigate_config(step["config"], integration=True)
    files = {k: out / "sim" / v["path"] for k, v in record["files"].items()}
    aids = {k: files[k] if f"--{k}" in step["argv"] else None for k in ("baro", "odometer")}
    summary = run_navigate_aided(
        files["imu"], step["init"], files["gnss"], out / "navigate.csv", nav_table,
        integ_table, {}, truth=files["truth"], source=step["config"],
        baro_path=aids["baro"], odometer_path=aids["odometer"], report=out / "report")
    m = summary["measurements"]
    print(f"{summary['filter']} filter, {summary['states']} states: {m['accepted']} "
          f"measurements accepted, {m['rejected']} rejected; health {summary['health']['status']}")

    # 3. compare with the truth: the workflow's own metrics ...
    mt = summary["metrics"]
    print(f"horizontal position error RMS {mt['pos_horizontal_m']['rms']:.3f} m "
          f"(max {mt['pos_horizontal_m']['max']:.3f} m), vertical RMS "
          f"{mt['pos_vertical_m']['rms']:.3f} m, horizontal velocity RMS "
          f"{mt['vel_horizontal_mps']['rms']:.4f} m/s, heading RMS "
          f"{mt['heading_deg']['rms']:.4f} deg")
    # ... and the error series itself: NED position [m], velocity [m/s], attitude [arcsec]
    est = read_trajectory(out / "navigate.csv")
    truth = read_trajectory(files["truth"])
    est = est[~est.index.duplicated(keep="last")]         # an epoch row replaces its twin
    est = est.loc[est.index.isin(truth.index)]
    err = trajectory_errors(est, truth)
    print("attitude error RMS (about north, east, down) "
          + ", ".join(f"{err[c].pow(2).mean() ** 0.5:.1f}" for c in ("att_n", "att_e", "att_d"))
          + " arcsec")

    # 4. a PNG plot of the position errors with the filter's ±3σ (sidecar <out>_sigma.csv)
    #    (every plot helper takes frames indexed by time t [s]; the outages are shaded)
    sigma = pd.read_csv(summary["sidecars"]["sigma"], index_col="t")
    outages = [tuple(o) for o in record["aiding"].get("gnss", {}).get("outages", [])]
    fig = plots.errors_with_bounds(err, sigma, ["north", "east", "down"],
                                   ["pos_n", "pos_e", "pos_d"], ["north", "east", "down"],
                                   "m", f"Position error, {scenario.stem}", spans=outages)
    fig.savefig(out / "position_errors.png", dpi=90)
    plt.close(fig)
    print(f"report: {summary['report']}; plot: {out / 'position_errors.png'}")

    rms = mt["pos_horizontal_m"]["rms"]
    if not rms < MAX_HORIZONTAL_RMS_M:
        print(f"check failed: horizontal RMS {rms:.3f} m >= {MAX_HORIZONTAL_RMS_M} m")
        return 1
    print(f"check passed: horizontal RMS {rms:.3f} m < {MAX_HORIZONTAL_RMS_M} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
