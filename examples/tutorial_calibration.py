"""Tutorial: calibrate a hand-held MEMS IMU without a turntable -- the recorded imucal
session (Ferraris protocol: six static poses, each axis up and down, then one full turn by
hand about each axis).

    python examples/tutorial_calibration.py [--data DIR] [--quick] [--out DIR]

The same with the command line::

    strapdown calibrate session --imu DATA/imucal-session/example_ferraris_session.csv \
        --segments DATA/imucal-session/example_ferraris_session_list.json \
        --out imu_calibration.toml
    strapdown navigate --imu MY_RUN.csv --calibration imu_calibration.toml ...

The static poses give the accelerometer scale factors, misalignments and biases (the six
means against ±g) and the gyro biases and g-sensitivity; the turns give the gyro scale
factors and misalignments (each turn integrates to 360 deg about its axis). The file has
no time column: its rate, 102.4 Hz, is the imucal example's. Without the site latitude
g = 9.81 m/s^2 is used and the Earth rate is neglected.

``strapdown calibrate multi-position`` (Tedaldi et al. 2014) is the other turntable-free
method: 10-40 poses in *varied* orientations, found from the data. On this session it
refuses, rightly: six axis-aligned poses do not determine its nine accelerometer
parameters from the norm of gravity alone.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from strapdown.workflows.calibrate import run_calibrate

REPO = Path(__file__).resolve().parents[1]
SET = "imucal-session"
#: The tutorial's checks. At rest the calibrated |f| must equal g to 0.05 m/s^2 (the
#: unknown site's normal gravity lies within 0.03 of 9.81); each calibrated turn must
#: integrate to 360 deg within 0.05 deg (the turns are in the fit: a consistency check).
ABS_F_TOL_M_S2 = 0.05
TURN_TOL_DEG = 0.05


def find_data(given: Path | None) -> Path | None:
    """``--data``, else ``../shared/data`` beside the repository, else ``/work/shared/data``."""
    for root in ([given] if given else [REPO.parent / "shared" / "data",
                                        Path("/work/shared/data")]):
        if (root / SET / "example_ferraris_session.csv").is_file():
            return root / SET
    return None


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=None,
                        help="folder holding imucal-session/ (default: ../shared/data)")
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "calibration")
    parser.add_argument("--quick", action="store_true", help="(the session is small: no "
                        "difference)")
    args = parser.parse_args(argv)
    data = find_data(args.data)
    if data is None:
        print(f"skipped: data set {SET} not found (--data DIR, ../shared/data or "
              "/work/shared/data)")
        return 0
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    s = run_calibrate("session", data / "example_ferraris_session.csv",
                      data / "example_ferraris_session_list.json",
                      out / "imu_calibration.toml")
    print(f"{s['samples']} samples at {s['rate_hz']} Hz; g: {s['gravity_source']}; "
          f"rejected poses: {len(s['rejected_poses'])}")
    for name, unit, scale in (("accel", "m/s^2", 1.0), ("gyro", "deg/s", 180.0 / np.pi)):
        tr = s[name]
        sf = (np.diagonal(tr["matrix"]) - 1.0) * 1e6
        print(f"{name}: scale factor errors {', '.join(f'{v:+.0f}' for v in sf)} ppm, "
              f"biases {', '.join(f'{v:+.4f}' for v in np.asarray(tr['bias']) * scale)} "
              f"{unit}")

    c = s["checks"]
    raw_f, cal_f = c["static_abs_f_error_raw_m_s2"], c["static_abs_f_error_calibrated_m_s2"]
    raw_t, cal_t = c["rotation_angle_error_raw_deg"], c["rotation_angle_error_calibrated_deg"]
    print(f"at rest, | |f| - g | max: raw {np.max(raw_f):.4f} m/s^2, calibrated "
          f"{np.max(cal_f):.4f} m/s^2")
    print(f"full turns, angle error max: raw {np.max(raw_t):.3f} deg, calibrated "
          f"{np.max(cal_t):.2e} deg")
    print(f"calibration written to {s['out']} (strapdown navigate --calibration ...)")
    if not (np.max(cal_f) < ABS_F_TOL_M_S2 and np.max(cal_t) < TURN_TOL_DEG
            and np.min(raw_f) > np.max(cal_f)):
        print("check failed: the calibrated session is not consistent")
        return 1
    print(f"check passed: calibrated |f| within {ABS_F_TOL_M_S2} m/s^2 of g, turns within "
          f"{TURN_TOL_DEG} deg of 360 deg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
