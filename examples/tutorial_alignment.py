"""Tutorial: static alignment -- coarse (analytic levelling + gyrocompassing) and fine
(Kalman filter on zero velocity) -- on a simulated record with a known truth, then on a
recorded navigation-grade ring-laser-gyro IMU (``psins-lasergyro``) when it is present.

    python examples/tutorial_alignment.py [--quick] [--out DIR] [--data DIR]

The same with the command line::

    strapdown simulate examples/scenarios/static_align.toml --out out/static
    strapdown align --imu out/static/imu.csv --lat 45 --lon 7.6 --alt 300 --method analytic
    strapdown align --imu out/static/imu.csv --lat 45 --lon 7.6 --alt 300 --method fine \
        --plot out/static/fine.png
    strapdown align --imu DATA/psins-lasergyro/lasergyro.imu       # site from the header

Roll and pitch come from the accelerometers (levelling): their error is about the
accelerometer bias over g (1 mg -> 206 arcsec), whatever the time. Heading comes from the
gyros sensing the Earth rate (gyrocompassing): its error is about the gyro bias over
``Ω cos(lat)`` (1 deg/h at 45 deg -> 5.4 deg), so an HG1700-class IMU gyrocompasses to a few
degrees and a navigation-grade one to a fraction of a degree.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from strapdown.io import read_trajectory
from strapdown.workflows.align import run_align
from strapdown.workflows.simulate import load_scenario, run_simulate

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "examples" / "scenarios" / "static_align.toml"
SITE = (45.0, 7.6, 300.0)                     # lat [deg], lon [deg], alt [m] of the scenario
#: The tutorial's checks: levelling within 0.2 deg (3 mg of accelerometer bias), heading
#: within 3 sigma of what the method reports.
MAX_LEVEL_ERROR_DEG = 0.2


def find_data(given: Path | None) -> Path | None:
    """``--data``, else ``../shared/data`` beside the repository, else ``/work/shared/data``."""
    for root in ([given] if given else [REPO.parent / "shared" / "data",
                                        Path("/work/shared/data")]):
        if (root / "psins-lasergyro" / "lasergyro.imu").is_file():
            return root / "psins-lasergyro"
    return None


def wrap180(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "alignment")
    parser.add_argument("--data", type=Path, default=None,
                        help="folder holding psins-lasergyro/ (default: ../shared/data)")
    parser.add_argument("--quick", action="store_true", help="2 min record instead of 10 min")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    # 1. a static record with a known attitude (shortened for --quick)
    text = SCENARIO.read_text()
    if args.quick:
        text = text.replace('duration = "600 s"', 'duration = "120 s"')
    (out / "static_align.toml").write_text(text)
    run_simulate(load_scenario(out / "static_align.toml"), out / "sim")
    truth = read_trajectory(out / "sim" / "truth.csv").iloc[0]
    print(f"simulated static HG1700-class IMU, truth roll {truth['roll']:.3f} deg, pitch "
          f"{truth['pitch']:.3f} deg, heading {truth['heading']:.3f} deg")

    # 2. coarse and fine alignment, compared with the truth
    ok = True
    for method in ("analytic", "fine"):
        r = run_align(out / "sim" / "imu.csv", *SITE, method=method,
                      plot=out / f"{method}.png" if method == "fine" else None)
        d = {k: wrap180(r[f"{k}_deg"] - truth[k]) for k in ("roll", "pitch", "heading")}
        print(f"{method:8s} over {r['t1'] - r['t0']:.0f} s: roll error "
              f"{d['roll'] * 3600:+.0f} arcsec, pitch error {d['pitch'] * 3600:+.0f} arcsec, "
              f"heading error {d['heading']:+.3f} deg (reported sigma "
              f"{r['sigma_heading_deg']:.3f} deg)")
        ok &= max(abs(d["roll"]), abs(d["pitch"])) < MAX_LEVEL_ERROR_DEG
        ok &= abs(d["heading"]) < 3.0 * r["sigma_heading_deg"]
    print(f"navigate --init line (fine): {r['init']}")

    # 3. the recorded ring-laser-gyro IMU: no truth, the site is in the file's header
    data = find_data(args.data)
    if data is None:
        print("skipped: recorded data set psins-lasergyro not found (--data DIR)")
    else:
        r = run_align(data / "lasergyro.imu", None, None, None, method="analytic")
        print(f"psins-lasergyro, analytic over {r['t1'] - r['t0']:.0f} s at lat "
              f"{r['lat_deg']:.4f} deg: roll {r['roll_deg']:.4f}, pitch {r['pitch_deg']:.4f}, "
              f"heading {r['heading_deg']:.3f} deg (sigma {r['sigma_heading_deg']:.3f} deg; "
              "the file's header gives the site)")
    if not ok:
        print("check failed: an alignment error is outside its bound")
        return 1
    print(f"check passed: levelling within {MAX_LEVEL_ERROR_DEG} deg, heading within 3 sigma")
    return 0


if __name__ == "__main__":
    sys.exit(main())
