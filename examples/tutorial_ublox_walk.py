"""Tutorial: a hand-held walk recorded by a u-blox receiver and a consumer MEMS IMU
(``rtklib-walk``), navigated with the defaults and compared with the RTKLIB solution.

    python examples/tutorial_ublox_walk.py [--data DIR] [--quick] [--out DIR]

The files are the field's own formats, read as they were recorded: the u-blox log
``gnss_1730.ubx`` (NAV-PVT 4 Hz, beside raw observations and NMEA), the raw IMU log
``imu_1730.csv`` (no header: accel [g], gyro [deg/s], a millisecond counter) with its
RTKLIB time-tag file ``imu_1730.csv.tag``, and the RTKLIB solution ``gnss_1730_sf.pos``
whose RTK-fixed epochs (Q = 1) are the reference. The same with the command line::

    strapdown navigate --imu DATA/imu_1730.csv \
        --columns accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z,counter \
        --gyro-unit deg/s --accel-unit g --mounting 180,0,-90 \
        --gnss DATA/gnss_1730.ubx --out walk.csv --report walk-report

No ``--init``: the heading is unknown at the start, so position and velocity come from
the first fixes and the attitude from levelling plus the direction of walking.
"""
from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from strapdown import earth
from strapdown.io import ImuOptions, load_gnss, read_rtklib_pos, read_trajectory
from strapdown.workflows.navigate import load_navigate_config, run_navigate_aided

REPO = Path(__file__).resolve().parents[1]
SET = "rtklib-walk"
#: The IMU log's declarations (the file has no header; units and mounting from the data
#: set's README: IMU mounted at roll, pitch, yaw = 180, 0, -90 deg in the body).
IMU = ImuOptions(columns="accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z,counter",
                 gyro_unit="deg/s", accel_unit="g", mounting="180,0,-90")
#: The tutorial's check: the aid is RTK (σ ~1 cm) and the same solution as the reference,
#: so the aided solution must stay within a metre of the RTK-fixed epochs.
MAX_HORIZONTAL_RMS_M = 1.0


def find_data(given: Path | None) -> Path | None:
    """``--data``, else ``../shared/data`` beside the repository, else ``/work/shared/data``."""
    for root in ([given] if given else [REPO.parent / "shared" / "data",
                                        Path("/work/shared/data")]):
        if (root / SET / "imu_1730.csv.tag").is_file():
            return root / SET
    return None


def horizontal_errors(sol, ref) -> np.ndarray:
    """Horizontal distance [m] of the solution, interpolated to the reference times."""
    t = ref.index.to_numpy(float)
    ts = sol.index.to_numpy(float)
    lat = np.interp(t, ts, sol["lat"].to_numpy())
    lon = np.interp(t, ts, sol["lon"].to_numpy())
    r_m, r_n = earth.radii_of_curvature(np.radians(ref["lat"].to_numpy()))
    d_n = np.radians(lat - ref["lat"].to_numpy()) * r_m
    d_e = np.radians(lon - ref["lon"].to_numpy()) * r_n * np.cos(np.radians(lat))
    return np.hypot(d_n, d_e)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=None,
                        help="folder holding rtklib-walk/ (default: ../shared/data)")
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "ublox-walk")
    parser.add_argument("--quick", action="store_true",
                        help="no HTML report (the walk is short; the run is the same)")
    args = parser.parse_args(argv)
    data = find_data(args.data)
    if data is None:
        print(f"skipped: data set {SET} not found (--data DIR, ../shared/data or "
              "/work/shared/data)")
        return 0
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    gnss = load_gnss(data / "gnss_1730.ubx")       # NAV-PVT, found by content
    print(f"u-blox log: {len(gnss)} NAV-PVT fixes at "
          f"{1.0 / np.median(np.diff(gnss.index.to_numpy())):.0f} Hz, median horizontal "
          f"accuracy {np.median(np.hypot(gnss['sigma_n'], gnss['sigma_e'])):.3f} m")

    # navigate with the defaults: no configuration file, automatic initialisation
    nav_table, integ_table = load_navigate_config(None, integration=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # the logger cut the first and last lines
        summary = run_navigate_aided(
            data / "imu_1730.csv", None, data / "gnss_1730.ubx", out / "walk.csv",
            nav_table, integ_table, {}, imu_options=IMU,
            report=None if args.quick else out / "report")
    init, m = summary["init"], summary["measurements"]
    print(f"raw IMU log: {summary['samples']} samples; initialisation {init['method']} "
          f"at t = {init['t_start']:.3f} s (--init {init['line']})")
    health = summary["health"]
    why = f" ({'; '.join(health['reasons'])})" if health.get("reasons") else ""
    print(f"{summary['filter']} filter, {summary['states']} states: {m['accepted']} "
          f"measurements accepted, {m['rejected']} rejected; health {health['status']}{why}")

    # compare with the RTKLIB solution where it is RTK-fixed (Q = 1)
    ref = read_rtklib_pos(data / "gnss_1730_sf.pos")
    ref = ref[ref["Q"] == 1]
    sol = read_trajectory(out / "walk.csv")
    sol = sol[~sol.index.duplicated(keep="last")]
    ref = ref[(ref.index >= sol.index[0]) & (ref.index <= sol.index[-1])]
    d = horizontal_errors(sol, ref)
    rms = float(np.sqrt(np.mean(d ** 2)))
    print(f"against {len(ref)} RTK-fixed epochs of the RTKLIB solution: horizontal "
          f"RMS {rms:.3f} m, max {d.max():.3f} m; final heading "
          f"{summary['final']['heading']:.1f} deg")
    if summary.get("report"):
        print(f"report: {summary['report']}")
    if not rms < MAX_HORIZONTAL_RMS_M:
        print(f"check failed: horizontal RMS {rms:.3f} m >= {MAX_HORIZONTAL_RMS_M} m")
        return 1
    print(f"check passed: horizontal RMS {rms:.3f} m < {MAX_HORIZONTAL_RMS_M} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
