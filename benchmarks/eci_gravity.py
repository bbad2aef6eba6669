"""One gravity model in both navigation frames: a stationary IMU for one hour.

The exact increments of a stationary, tilted IMU made with WGS-84 normal gravity
(:class:`strapdown.motion.analytic.Stationary`, ``gravity="somigliana"``) navigated in
the NED and in the ECI frame with the default ``NavigatorConfig`` (free and fixed
vertical channel); the errors against the closed-form truth, and the NED-ECI
difference. Before the ECI frame used normal gravity (J2 gravitation only) the same
record ended 169 m off in ECI.

Run: ``python benchmarks/eci_gravity.py [--hours 1] [--rate 100]``.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from strapdown.analysis.metrics import error_summary, trajectory_errors
from strapdown.mechanization.navigator import NavigatorConfig, navigate
from strapdown.motion.analytic import Stationary


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--rate", type=float, default=100.0)
    args = ap.parse_args()
    motion = Stationary.from_deg(45.0, 30.0, 0.0, 2.0, -3.0, 60.0)
    t = np.arange(int(round(args.hours * 3600 * args.rate)) + 1) / args.rate
    imu = motion.imu_increments(t, gravity="somigliana")
    est = {}
    for frame in ("ned", "eci"):
        for alt in ("free", "fixed"):
            tic = time.process_time()
            e = navigate(imu, motion.pva(0.0), NavigatorConfig(nav_frame=frame, altitude=alt))
            s = error_summary(trajectory_errors(e, motion.trajectory(e.index.to_numpy())))
            est[frame, alt] = e
            print(f"{frame} {alt:5s}: position error max {s['pos_err_m']:.3e} m, attitude "
                  f"{s['att_err_arcsec']:.3e} arcsec ({time.process_time() - tic:.1f} s CPU)")
    a, b = est["ned", "free"], est["eci", "free"]
    d = np.radians(a[["lat", "lon"]].to_numpy() - b[["lat", "lon"]].to_numpy())
    print(f"NED - ECI (free height): horizontal {np.abs(d).max() * 6.378e6:.2e} m, height "
          f"{np.abs(a['alt'].to_numpy() - b['alt'].to_numpy()).max():.2e} m")


if __name__ == "__main__":
    main()
