"""Shared inputs of the report tests: synthetic navigation frames, a simulated car drive,
small align / allan / calibrate / montecarlo runs through the command line."""
from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

pytest.importorskip("plotly", reason="the reports need plotly (strapdown[report])")

from strapdown import earth, rotation as rot  # noqa: E402
from strapdown.cli import app  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CAR = ROOT / "examples" / "scenarios" / "car_drive.toml"
runner = CliRunner()

LAT0, LON0, ALT0 = 44.23, -76.49, 90.0

MC_TOML = """
seed = 5
[run]
rate = "100 Hz"
[trajectory]
vehicle = "car"
start = {lat = "50 deg", lon = "30 deg", alt = "150 m", heading = "0 deg"}
[[trajectory.segments]]
type = "hold"
duration = "10 s"
[[trajectory.segments]]
type = "accelerate"
speed = "10 m/s"
duration = "10 s"
[imu]
preset = "stim300"
gyro = {bandwidth = false}
accel = {bandwidth = false}
[gnss]
rate = "1 Hz"
sigma_horizontal = "1.5 m"
sigma_vertical = "3 m"
sigma_velocity = "0.05 m/s"
[integration]
filter = "kf"
states = 15
"""

SHORT_SEGMENTS = """
[[trajectory.segments]]
type = "hold"
duration = "10 s"
[[trajectory.segments]]
type = "accelerate"
speed = "14 m/s"
duration = "8 s"
[[trajectory.segments]]
type = "turn"
angle = "90 deg"
radius = "30 m"
[[trajectory.segments]]
type = "cruise"
duration = "20 s"

"""


def invoke(*args):
    """Run the command line; fail the test with its output on a non-zero exit."""
    res = runner.invoke(app, [str(a) for a in args])
    assert res.exit_code == 0, res.output
    return res


def synthetic_navigation(n: int = 1001, rate: float = 10.0) -> dict:
    """A straight drive north at 10 m/s with a heading near 0/360 deg, its σ,
    innovations, sensor errors, events and health."""
    t = np.arange(n) / rate
    r_m, _ = earth.radii_of_curvature(math.radians(LAT0))
    north = 10.0 * t
    heading = np.where(np.arange(n) % 2 == 0, 359.9, 0.1)      # wraps every sample
    rph = np.radians(np.column_stack([np.zeros(n), np.zeros(n), heading]))
    q = rot.quat_from_rph(rph[:, 0], rph[:, 1], rph[:, 2])
    traj = pd.DataFrame({"lat": LAT0 + np.degrees(north / (r_m + ALT0)), "lon": LON0,
                         "alt": ALT0, "VN": 10.0, "VE": 0.0, "VD": 0.0, "roll": 0.0,
                         "pitch": 0.0, "heading": heading, "q_w": q[:, 0], "q_x": q[:, 1],
                         "q_y": q[:, 2], "q_z": q[:, 3]}, index=pd.Index(t, name="t"))
    te = t[:: int(rate)]
    names = ["pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "att_n", "att_e", "att_d",
             "bg_x", "bg_y", "bg_z", "ba_x", "ba_y", "ba_z"]
    sig = pd.DataFrame(np.tile([2.0, 2.0, 3.0, .1, .1, .1, 1e-3, 1e-3, 5e-3, 1e-5, 1e-5, 1e-5,
                                1e-3, 1e-3, 1e-3], (len(te), 1)), columns=names,
                       index=pd.Index(te, name="t"))
    sens = pd.DataFrame(np.tile([math.radians(1) / 3600, 0, 0, 9.80665e-3, 0, 0],
                                (len(te), 1)), columns=names[9:], index=pd.Index(te, name="t"))
    rng = np.random.default_rng(0)
    nnu = rng.normal(size=(len(te), 3))
    s = np.full((len(te), 3), 1.5)
    innov = pd.DataFrame({"t": te, "type": "gnss_pos", "row": np.arange(len(te)),
                          "accepted": True, "nis": np.sum(nnu ** 2, axis=1), "threshold": 14.16,
                          **{f"nu_{i + 1}": nnu[:, i] * s[:, i] for i in range(3)},
                          **{f"s_{i + 1}": s[:, i] for i in range(3)},
                          **{f"nnu_{i + 1}": nnu[:, i] for i in range(3)}})
    innov.loc[5, "accepted"] = False
    events = pd.DataFrame([{"t": 12.0, "aid": "gnss_pos", "action": "inflate",
                            "reason": "NIS above gate", "states": [0, 1, 2],
                            "info": {"factor": 3.5}}])
    health = {"status": "degraded", "reasons": ["gnss_pos: 1.0% of 101 updates rejected"],
              "aids": {"gnss_pos": {"updates": len(te), "rejected": 1, "nis_mean": 3.01}},
              "inflations": 1, "resets": 0,
              "largest_innovation": {"t": 5.0, "type": "gnss_pos", "normalized": 4.2,
                                     "accepted": False},
              "final_sigma": {"pos_n": 2.0, "pos_e": 2.0}}
    gnss = pd.DataFrame({"lat": traj["lat"].to_numpy()[:: int(rate)], "lon": LON0, "alt": ALT0},
                        index=pd.Index(te, name="t"))
    gnss = gnss[(gnss.index < 40) | (gnss.index > 50)]          # a 10 s outage
    return dict(trajectory=traj, sigma=sig, innovations=innov, sensor_errors=sens,
                events=events, health=health, gnss=gnss)


def shift_north(traj: pd.DataFrame, metres: float) -> pd.DataFrame:
    """The trajectory moved ``metres`` north (latitude only)."""
    r_m, _ = earth.radii_of_curvature(np.radians(traj["lat"].to_numpy()))
    return traj.assign(lat=traj["lat"] + np.degrees(metres / (r_m + traj["alt"])))


@pytest.fixture(scope="session")
def nav_inputs():
    return synthetic_navigation()


@pytest.fixture(scope="session")
def car_drive(tmp_path_factory):
    """A 45 s car drive derived from examples/scenarios/car_drive.toml, simulated by
    `strapdown simulate`, navigated by the INS/GNSS integration (IntegrationResult)."""
    from strapdown.estimation.integration import IntegrationConfig, integrate
    from strapdown.io import read_trajectory
    from strapdown.io.gnss_csv import read_gnss
    from strapdown.io.imu_csv import read_imu

    d = tmp_path_factory.mktemp("car")
    text = CAR.read_text()
    head, rest = text.split("[[trajectory.segments]]", 1)
    tail = rest[rest.index("[imu]"):]
    tail = re.sub(r"outages = .*", 'outages = [["30 s", "36 s"]]', tail)
    (d / "car_short.toml").write_text(head + SHORT_SEGMENTS + tail)
    invoke("simulate", d / "car_short.toml", "--out", d / "sim")
    imu = read_imu(d / "sim" / "imu.csv")
    t, dth, dv = imu.increments()
    gnss = read_gnss(d / "sim" / "gnss.csv")
    truth = read_trajectory(d / "sim" / "truth.csv")
    first = truth.iloc[0]
    pva = {k: float(first[k]) for k in ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch",
                                        "heading")}
    res = integrate((t, dth, dv), gnss, pva, IntegrationConfig(lever_arm=(0.5, 0.0, -1.2)))
    traj = pd.concat([res.trajectory, res.epochs]).sort_index(kind="stable")
    traj = traj[~traj.index.duplicated(keep="last")]
    return dict(dir=d, result=res, trajectory=traj, gnss=gnss, truth=truth)


@pytest.fixture(scope="session")
def car_report(car_drive):
    from strapdown.report.navigation_report import navigation_report

    res = car_drive["result"]
    path = navigation_report(car_drive["dir"] / "report", trajectory=car_drive["trajectory"],
                             sigma=res.sigma, innovations=res.innovations,
                             sensor_errors=res.sensor_errors, events=res.events,
                             health=res.health, gnss=car_drive["gnss"],
                             truth=car_drive["truth"],
                             summary={"scenario": "car drive (45 s)",
                                      "diagnostics": res.diagnostics},
                             title="strapdown navigate: car drive")
    return path


@pytest.fixture(scope="session")
def static_imu(tmp_path_factory):
    """Two minutes of a noisy stationary navigation-grade IMU (increments CSV)."""
    from strapdown.imu import ImuModel
    from strapdown.imu.triad import TriadErrors
    from strapdown.io import write_imu
    from strapdown.motion.analytic import Stationary

    t = np.arange(12001) / 100.0
    inc = Stationary.from_deg(48.0, 11.0, 500.0, 1.5, -2.0, 200.0).imu_increments(t).to_numpy()
    p = ImuModel.from_preset("nav_grade")
    m = ImuModel(TriadErrors(white_noise=p.gyro.white_noise),
                 TriadErrors(white_noise=p.accel.white_noise), 100.0)
    g, a = m.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(0))
    frame = pd.DataFrame(np.hstack([g, a]), index=pd.Index(t, name="t"),
                         columns=["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"])
    path = tmp_path_factory.mktemp("static") / "static.csv"
    write_imu(frame, path)
    return path


@pytest.fixture(scope="session")
def command_reports(tmp_path_factory, static_imu):
    """``--report`` pages of align (analytic, fine), allan, calibrate session and
    multi-position, montecarlo, written by the command line; name -> (index.html, JSON output)."""
    d = tmp_path_factory.mktemp("cmd")
    out = {}
    for method in ("analytic", "fine"):
        r = invoke("align", "--imu", static_imu, "--lat", 48, "--lon", 11, "--alt", 500,
                   "--method", method, "--gyro-bias-sigma", "0.003", "--report",
                   d / f"align_{method}", "--json")
        out[f"align_{method}"] = (d / f"align_{method}" / "index.html", json.loads(r.stdout))
    rng = np.random.default_rng(5)
    n, dt = 30_000, 0.01
    arw, vrw = np.radians(0.15) / 60, 0.07 / 60
    df = pd.DataFrame(np.hstack([rng.normal(0, arw / np.sqrt(dt), (n, 3)),
                                 rng.normal(0, vrw / np.sqrt(dt), (n, 3)) + [0, 0, -9.8]]),
                      columns=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    df.insert(0, "t", np.arange(n) * dt)
    df.to_csv(d / "allan.csv", index=False, float_format="%.17g")
    r = invoke("allan", d / "allan.csv", "--report", d / "allan", "--json")
    out["allan"] = (d / "allan" / "index.html", json.loads(r.stdout))
    sys.path.insert(0, str(ROOT / "tests" / "calibration"))
    from test_session import simulate_session
    from strapdown.io.imu_csv import ImuData, write_imu

    imu, doc = simulate_session(np.random.default_rng(3))
    write_imu(imu, d / "cal_imu.csv")
    (d / "segments.json").write_text(json.dumps(doc))
    r = invoke("calibrate", "session", "--imu", d / "cal_imu.csv", "--segments",
               d / "segments.json", "--out", d / "cal.toml", "--report", d / "calibrate",
               "--json")
    out["calibrate"] = (d / "calibrate" / "index.html", json.loads(r.stdout))
    from handheld import simulate as simulate_handheld
    hh = simulate_handheld(seed=2, n_poses=12)
    write_imu(ImuData(t=hh.t, kind="rates", gyro=hh.gyro, accel=hh.accel),
              d / "multi.csv")
    r = invoke("calibrate", "multi-position", "--imu", d / "multi.csv", "--report",
               d / "multi", "--json")
    out["multi_position"] = (d / "multi" / "index.html", json.loads(r.stdout))
    (d / "mc.toml").write_text(MC_TOML)
    r = invoke("montecarlo", d / "mc.toml", "-n", 3, "--executor", "serial", "--out",
               d / "mc", "--report", d / "mc_report", "--json")
    out["montecarlo"] = (d / "mc_report" / "index.html", json.loads(r.stdout))
    return out
