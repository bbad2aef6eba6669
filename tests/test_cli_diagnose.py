"""``strapdown diagnose``: detection table, switch-over navigation, bad-input messages."""
from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.diagnostics.block import RedundantBlock
from strapdown.io.trajectory_csv import read_trajectory
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start
from strapdown.workflows.diagnose import write_block_imu

RATE = 100.0
SIG_G, SIG_A = 3.6e-6, 3.3e-5
CONFIG = f"""
[gyro_block]
preset = "cone6"
sigma = "{SIG_G} rad"

[accel_block]
preset = "two_triads"
sigma = {SIG_A}

[detector]
pfa = 1e-6
window = 10
"""
runner = CliRunner()


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("diagnose")
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0),
                   [Hold(duration=5.0), Accelerate(speed=10.0, duration=10.0),
                    Cruise(duration=25.0)], vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE) + 1) / RATE
    inc = prof.imu_increments(t)
    rng = np.random.default_rng(7)
    gm = RedundantBlock.from_preset("cone6").simulate(
        inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(), SIG_G, rng)
    am = RedundantBlock.from_preset("two_triads").simulate(
        inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), SIG_A, rng)
    write_block_imu(d / "imu.csv", t, gm, am)
    (d / "block.toml").write_text(CONFIG)
    return dict(dir=d, imu=d / "imu.csv", config=d / "block.toml",
                init=prof.init_arg(), n=len(t))


def _run(*args):
    return runner.invoke(app, ["diagnose", *map(str, args)])


def test_round_trip_detect_isolate_and_navigate(files):
    out = files["dir"] / "traj.csv"
    r = _run("--imu", files["imu"], "--config", files["config"], "--inject",
             "gyro:2:bias:20:1e-4", "--init", files["init"], "--out", out, "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    g = s["blocks"]["gyro"]
    assert g["sensors"] == 6 and g["isolated_sensor"] == 2
    assert 20.0 <= g["first_alarm_time"] <= 20.05
    assert s["blocks"]["accel"]["first_alarm_time"] is None
    ex = [e for e in s["events"] if e["event"] == "excluded"]
    assert ex == [{"t": ex[0]["t"], "block": "gyro", "sensor": 2, "event": "excluded"}]
    assert 20.0 <= ex[0]["t"] <= 20.2
    traj = read_trajectory(out)
    assert len(traj) == s["rows"] > files["n"] // 3
    assert np.isfinite(traj.to_numpy()).all()


def test_human_output_and_detection_only(files):
    r = _run("--imu", files["imu"], "--config", files["config"],
             "--inject", "gyro:2:bias:20:1e-4")
    assert r.exit_code == 0, r.output
    assert "fault detection" in r.stdout and "gyro sensor 2 excluded" in r.stdout


@pytest.mark.parametrize("toml, expect", [
    ('axes = [[1,0,0],[0,1,0],[0,0,1]]', "at least four sensors"),
    ('axes = [[1,0,0],[0,1,0],[0,0,1],[1,0,0]]', "collinear"),
    ('preset = "cone7"', "cone7"),
])
def test_bad_block(files, toml, expect):
    p = files["dir"] / "bad.toml"
    p.write_text(CONFIG.replace('preset = "cone6"', toml, 1))
    r = _run("--imu", files["imu"], "--config", p)
    assert r.exit_code == 2
    assert expect in r.stderr and "gyro_block" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_columns_do_not_match_block(files):
    p = files["dir"] / "five.toml"
    p.write_text(CONFIG.replace('preset = "cone6"', 'preset = "triad_skew"', 1))
    r = _run("--imu", files["imu"], "--config", p)
    assert r.exit_code == 2
    n = RedundantBlock.from_preset("triad_skew").n
    assert f"6 gyro columns (g1..g6) but the gyro block has {n} sensors" in r.stderr


@pytest.mark.parametrize("args, expect", [
    (["--inject", "gyro:9:bias:1:1"], "sensor must be 1..6"),
    (["--inject", "gyro:2:drift:1:1"], "kind must be one of"),
    (["--inject", "gyro:2:bias"], "block:sensor:kind:t0:magnitude"),
    (["--detector", "learned"], "needs --model"),
    (["--detector", "learned", "--model", "/nonexistent/model.pkl"], "not found"),
    (["--init", "45,7,0,0,0,0,0,0,0"], "--init and --out go together"),
])
def test_bad_options(files, args, expect):
    r = _run("--imu", files["imu"], "--config", files["config"], *args)
    assert r.exit_code == 2, r.output
    assert expect in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_model_of_a_different_block(files, tmp_path):
    """A learned model trained for another geometry is refused (header check, no training)."""
    model = tmp_path / "model.pkl"
    model.write_bytes(b"not used: the header is checked first")
    other = RedundantBlock.from_preset("triad_skew")
    (tmp_path / "model.pkl.json").write_text(json.dumps(
        {"axes": other.axes.tolist(), "block_name": "triad_skew", "feature_version": 1}))
    r = _run("--imu", files["imu"], "--config", files["config"], "--detector", "learned",
             "--model", model)
    assert r.exit_code == 2, r.output
    assert "cannot use this model" in r.stderr and "triad_skew" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
