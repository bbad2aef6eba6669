"""Tutorial: Allan deviation of a static record -> the filter's noise file -> navigate with it.

    python examples/tutorial_allan_noise.py [--quick] [--out DIR]

A static record of the IMU of ``examples/scenarios/mc_car_short.toml`` is simulated (the
same ``[imu]`` table), its Allan deviation fitted (white noise = ARW/VRW, bias
instability, random walks; a term the record is too short to resolve is dropped with a
warning), and the fit mapped to the INS/GNSS filter's noise (an ``[integration]`` table
in catalogue units). The drive of the same scenario is then navigated with that file
instead of the simulator's own error model. The same with the command line::

    strapdown simulate static.toml --out out/static
    strapdown allan out/static/imu.csv --plot out/allan.png --emit-config out/noise.toml
    strapdown simulate examples/scenarios/mc_car_short.toml --out out/drive
    strapdown navigate --imu out/drive/imu.csv --gnss out/drive/gnss.csv \
        --init 50,30,150,0,0,0,0,0,0 --config out/navigate_allan.toml \
        --truth out/drive/truth.csv --out out/drive/navigate.csv

(``navigate_allan.toml``: the emitted ``[integration]`` table plus the GNSS lever arm.)
"""
from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

from strapdown.analysis.allan import allan_from_file, write_noise_config
from strapdown.workflows.navigate import load_navigate_config, run_navigate_aided
from strapdown.workflows.simulate import load_scenario, run_simulate

SCENARIO = Path(__file__).resolve().parent / "scenarios" / "mc_car_short.toml"
#: The simulated sensor's white noise (the scenario's [imu] table), SI per sqrt(s).
TRUE_WHITE = {"gyro": 0.15 * math.pi / 180.0 / 60.0,     # 0.15 deg/sqrt(h)
              "accel": 0.07 / 60.0}                      # 0.07 m/s/sqrt(h)
#: The tutorial's checks: the fitted white noise within 20 % of the truth on every axis,
#: and the drive navigated with the Allan noise within 5 m horizontal RMS.
WHITE_TOL = 0.20
MAX_HORIZONTAL_RMS_M = 5.0


def static_scenario(duration_s: float) -> str:
    """A hold of ``duration_s`` with the [imu] table of the drive scenario."""
    imu = re.search(r"^\[imu\].*?(?=^\[gnss\])", SCENARIO.read_text(), re.S | re.M).group(0)
    return (f'name = "static, the IMU of {SCENARIO.name}"\nseed = 3\n[run]\nrate = "100 Hz"\n'
            '[trajectory]\nvehicle = "car"\n[trajectory.start]\nlat = "50 deg"\n'
            'lon = "30 deg"\nalt = "150 m"\n[[trajectory.segments]]\ntype = "hold"\n'
            f'duration = "{duration_s:g} s"\n\n{imu}')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("tutorial-out") / "allan-noise")
    parser.add_argument("--quick", action="store_true",
                        help="5 min static record instead of 2 h")
    args = parser.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)

    # 1. a static record of the IMU
    duration = 300.0 if args.quick else 7200.0
    (out / "static.toml").write_text(static_scenario(duration))
    run_simulate(load_scenario(out / "static.toml"), out / "static")

    # 2. Allan deviation, fitted noise terms, the plot
    result = allan_from_file(out / "static" / "imu.csv", plot=out / "allan.png")
    ok = True
    for sensor in ("gyro", "accel"):
        for axis, terms in result["fit"][sensor].items():
            w = terms["white"]
            ratio = w["value"] / TRUE_WHITE[sensor]
            ok &= abs(ratio - 1.0) < WHITE_TOL
            bi = terms.get("bias_instability", {})
            bi_text = "" if not bi or bi.get("dropped") else \
                f", bias instability {bi['catalogue']:.3g} {bi['catalogue_unit']}"
            print(f"{sensor} {axis}: white noise {w['catalogue']:.4g} {w['catalogue_unit']} "
                  f"({ratio:.2f} x the simulated){bi_text}")
    print(f"{len(result.get('warnings', []))} term(s) not resolved by the {duration:g} s "
          "record were dropped (see result['warnings'])")

    # 3. the filter noise file
    noise = write_noise_config(result, out / "noise.toml")
    print("filter noise [integration]: "
          + ", ".join(f"{k} = {v}" for k, v in noise["table"].items()))

    # 4. navigate the drive with it (plus the antenna lever arm of the scenario)
    record = run_simulate(load_scenario(SCENARIO), out / "drive")
    config = out / "navigate_allan.toml"
    config.write_text((out / "noise.toml").read_text()
                      + 'lever_arm = ["0.5 m", "0 m", "-1.2 m"]   # GNSS antenna, body FRD\n')
    nav_table, integ_table = load_navigate_config(config, integration=True)
    files = {k: out / "drive" / v["path"] for k, v in record["files"].items()}
    summary = run_navigate_aided(files["imu"], record["next"]["init"], files["gnss"],
                                 out / "drive" / "navigate.csv", nav_table, integ_table, {},
                                 truth=files["truth"], source=str(config))
    mt = summary["metrics"]
    rms = mt["pos_horizontal_m"]["rms"]
    print(f"drive navigated with the Allan noise: horizontal RMS {rms:.3f} m, heading RMS "
          f"{mt['heading_deg']['rms']:.3f} deg, health {summary['health']['status']}")
    if not (ok and rms < MAX_HORIZONTAL_RMS_M):
        print(f"check failed: white noise off by more than {WHITE_TOL:.0%} or horizontal "
              f"RMS {rms:.3f} m >= {MAX_HORIZONTAL_RMS_M} m")
        return 1
    print(f"check passed: white noise within {WHITE_TOL:.0%} of the simulated, horizontal "
          f"RMS {rms:.3f} m < {MAX_HORIZONTAL_RMS_M} m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
