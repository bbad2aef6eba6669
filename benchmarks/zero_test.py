"""Zero test: the exact ideal IMU of a 1-hour aircraft flight fed to the navigator,
beside pyins' own zero test on the same truth.

Ours: :class:`strapdown.motion.profile.Profile` synthesizes the increments at
``rate`` from the analytic kinematics; :func:`strapdown.mechanization.navigator.navigate`
(``NavigatorConfig(coning_samples=4)``) integrates them, once with the free
vertical channel and once with ``altitude="damped"`` on the true height; the
errors against the profile's truth are the navigator's algorithm errors (the
IMU is exact to round-off).

pyins (python-ins): ``pyins.sim.generate_imu`` (splines through the truth
trajectory sampled at ``rate``, increments) and ``pyins.strapdown.Integrator``
on ``compute_increments_from_imu``; errors against the same truth.

Synthesis speed is wall time of the increment generation after a warm-up
(numba compiled); memory is the peak traced by :mod:`tracemalloc` during it,
per sample.

Run: ``python benchmarks/zero_test.py [--rate 100] [--duration 3600] [--no-pyins]``.
Prints one JSON object.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
import tracemalloc

import numpy as np
import pandas as pd

from strapdown import rotation
from strapdown.analysis.metrics import error_summary, trajectory_errors
from strapdown.mechanization.navigator import NavigatorConfig, navigate
from strapdown.motion.profile import Profile
from strapdown.motion.segments import (Accelerate, Climb, Cruise, Descend, Hold, Pitch, Roll,
                                       Start, Turn, Waypoints)

D = math.radians


def flight_profile(duration: float = 3600.0) -> Profile:
    """A 1-hour flight: taxi-free take-off run, climbs, coordinated turns both ways,
    waypoints, roll doublet, pitch manoeuvre, descent, speed changes; cruise pads the
    end to ``duration``."""
    lat0, lon0 = 45.0, 7.0
    segs = [
        Hold(duration=60.0),
        Accelerate(speed=70.0, duration=40.0),
        Climb(altitude=1500.0, vertical_speed=8.0, transition=4.0),
        Accelerate(speed=120.0, duration=60.0),
        Turn(angle=D(90.0), rate=D(3.0), transition=3.0),
        Climb(altitude=3000.0, vertical_speed=10.0, transition=4.0),
        Cruise(duration=120.0),
        Roll(angle=D(30.0), hold=3.0, doublet=True, transition=3.0),
        Turn(angle=D(-180.0), radius=5000.0, transition=3.0),
        Waypoints(points=[(D(lat0 + 0.25), D(lon0 + 0.35), 3500.0),
                          (D(lat0 + 0.45), D(lon0 + 0.05), 3500.0),
                          (D(lat0 + 0.20), D(lon0 - 0.30), 2500.0)],
                  speed=150.0, rate=D(2.0), vertical_speed=6.0, transition=3.0),
        Pitch(angle=D(5.0), hold=5.0, transition=3.0),
        Turn(angle=D(270.0), rate=D(1.5), transition=3.0),
        Descend(altitude=1200.0, vertical_speed=6.0, transition=4.0),
        Accelerate(speed=90.0, duration=60.0),
        Turn(angle=D(-60.0), rate=D(3.0), transition=3.0),
    ]
    start = Start.from_deg(lat0, lon0, 300.0, 0.0, 60.0)
    prof = Profile(start, segs)
    if prof.duration < duration:
        prof = Profile(start, segs + [Cruise(duration=duration - prof.duration)])
    return prof


def _summary(err: pd.DataFrame) -> dict:
    s = error_summary(err)
    final = err.iloc[-1]
    return {"pos_err_max_m": s["pos_err_m"], "vel_err_max_mps": s["vel_err_mps"],
            "att_err_max_arcsec": s["att_err_arcsec"],
            "horizontal_err_max_m": float(np.hypot(err["north"], err["east"]).max()),
            "vertical_err_max_m": float(err["down"].abs().max()),
            "pos_err_final_m": float(np.linalg.norm(final[["north", "east", "down"]])),
            "att_err_final_arcsec": float(final["att_err"])}


def run_ours(prof: Profile, rate: float) -> dict:
    t = prof.sample_times(rate)
    prof.imu_increments(t[:1000])                       # warm-up (numba cache)
    tracemalloc.start()
    start = time.perf_counter()
    imu = prof.imu_increments(t)
    elapsed = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    n = len(t) - 1
    out = {"samples": n, "synthesis_samples_per_s": n / elapsed,
           "synthesis_peak_bytes_per_sample": peak / n}
    n_att = 4
    h_true = prof.trajectory(t)["alt"].to_numpy()  # an ideal barometer at each sample
    truth = None
    for label, altitude, h_ext in (("free", "free", None), ("damped", "damped", h_true)):
        cfg = NavigatorConfig(coning_samples=n_att, altitude=altitude)
        start = time.perf_counter()
        est = navigate(imu, prof.pva(), cfg, h_ext=h_ext)
        nav_s = time.perf_counter() - start
        if truth is None:
            truth = prof.trajectory(est.index.to_numpy())
        out[label] = _summary(trajectory_errors(est, truth)) | {"navigate_s": nav_s}
    return out


def run_pyins(prof: Profile, rate: float) -> dict | None:
    try:
        from importlib.metadata import version

        from pyins import sim
        from pyins import strapdown as ps
    except ImportError:
        return None
    t = prof.sample_times(rate)
    truth = prof.trajectory(t)
    lla = truth[["lat", "lon", "alt"]].to_numpy()
    rph = truth[["roll", "pitch", "heading"]].to_numpy()
    vel = truth[["VN", "VE", "VD"]].to_numpy()
    sim.generate_imu(t[:200], lla[:200], rph[:200], vel[:200], sensor_type="increment")
    tracemalloc.start()
    start = time.perf_counter()
    _, imu = sim.generate_imu(t, lla, rph, vel, sensor_type="increment")
    elapsed = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    n = len(t) - 1
    pva = truth.iloc[0][["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]]
    start = time.perf_counter()
    integ = ps.Integrator(pva)
    traj = integ.integrate(ps.compute_increments_from_imu(imu, "increment"))
    nav_s = time.perf_counter() - start
    est = pd.DataFrame(traj.to_numpy(dtype=float), columns=traj.columns,
                       index=pd.Index(traj.index.to_numpy(dtype=float), name="t"))
    q = rotation.quat_from_rph(*np.radians(est[["roll", "pitch", "heading"]].to_numpy().T))
    q = np.where(q[:, :1] < 0, -q, q)
    for j, c in enumerate(["q_w", "q_x", "q_y", "q_z"]):
        est[c] = q[:, j]
    err = trajectory_errors(est, truth)
    return {"version": version("python-ins"), "samples": n,
            "synthesis_samples_per_s": n / elapsed, "synthesis_peak_bytes_per_sample": peak / n,
            "integrator": "pyins.strapdown.Integrator (with_altitude=True)",
            "navigate_s": nav_s, **_summary(err)}


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rate", type=float, default=100.0)
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--no-pyins", action="store_true")
    args = ap.parse_args(argv)
    start = time.perf_counter()
    prof = flight_profile(args.duration)
    build_s = time.perf_counter() - start
    seg = prof.segment_times
    result = {"profile": {"duration_s": prof.duration, "rate_hz": args.rate,
                          "segments": len(seg), "pieces": prof.n_pieces, "cells": prof.n_cells,
                          "build_s": build_s,
                          "max_alt_m": float(prof.trajectory(prof.sample_times(1.0))["alt"].max())},
              "navigator": "NavigatorConfig(coning_samples=4), NED, rotvec/coning",
              "ours": run_ours(prof, args.rate)}
    if not args.no_pyins:
        result["pyins"] = run_pyins(prof, args.rate)
    print(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main(sys.argv[1:])
