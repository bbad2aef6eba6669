"""`strapdown align`: analytic, fine, two-position; JSON, plot, --init line; bad input."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.alignment.fine import two_position_increments
from strapdown.cli import app
from strapdown.imu import ImuModel
from strapdown.imu.model import TriadErrors
from strapdown.io import write_imu
from strapdown.motion.analytic import ConstantTurn, Stationary

runner = CliRunner()
LAT, LON, ALT, ROLL, PITCH, HDG = 48.0, 11.0, 500.0, 1.5, -2.0, 200.0
LG = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "psins-lasergyro" \
    / "lasergyro.imu"


def _noisy(t, dth, dv, seed=0):
    p = ImuModel.from_preset("nav_grade")
    m = ImuModel(TriadErrors(white_noise=p.gyro.white_noise),
                 TriadErrors(white_noise=p.accel.white_noise), 100.0)
    return m.apply(t, dth, dv, rng=np.random.default_rng(seed))


def _frame(t, g, a):
    return pd.DataFrame(np.hstack([g, a]), index=pd.Index(t, name="t"),
                        columns=["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"])


@pytest.fixture(scope="module")
def static_csv(tmp_path_factory):
    t = np.arange(12001) / 100.0
    inc = Stationary.from_deg(LAT, LON, ALT, ROLL, PITCH, HDG).imu_increments(t).to_numpy()
    g, a = _noisy(t, inc[:, :3], inc[:, 3:])
    path = tmp_path_factory.mktemp("align") / "static.csv"
    write_imu(_frame(t, g, a), path)
    return path


@pytest.mark.parametrize("method", ["analytic", "fine"])
def test_align_json(static_csv, tmp_path, method):
    png = tmp_path / "conv.png"
    res = runner.invoke(app, ["align", "--imu", str(static_csv), "--lat", str(LAT), "--lon",
                              str(LON), "--alt", str(ALT), "--method", method, "--json",
                              "--plot", str(png), "--gyro-bias-sigma", "0.003"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["method"] == method
    assert out["roll_deg"] == pytest.approx(ROLL, abs=0.01)
    assert out["pitch_deg"] == pytest.approx(PITCH, abs=0.01)
    assert abs(out["heading_deg"] - HDG) < 4 * out["sigma_heading_deg"] + 1e-3
    assert out["sigma_heading_deg"] < 0.5
    init = out["init"].split(",")
    assert len(init) == 9 and float(init[0]) == pytest.approx(LAT)
    assert float(init[1]) == pytest.approx(LON) and init[3:6] == ["0", "0", "0"]
    assert png.stat().st_size > 5000
    if method == "fine":
        assert out["sigma_history"]["heading_deg"][-1] < out["sigma_history"]["heading_deg"][0]


def test_align_text_output(static_csv):
    res = runner.invoke(app, ["align", "--imu", str(static_csv), "--lat", str(LAT),
                              "--duration", "60"])
    assert res.exit_code == 0, res.output
    assert "heading" in res.stdout and "--init" in res.stdout


def test_align_two_position(tmp_path):
    t, g0, a0, truth = two_position_increments(math.radians(LAT), 0.0, 0.0, math.radians(30.0),
                                               t_static=120.0, t_turn=10.0)
    g, a = _noisy(t, g0, a0, seed=2)
    path = tmp_path / "two.csv"
    write_imu(_frame(t, g, a), path)
    res = runner.invoke(app, ["align", "--imu", str(path), "--lat", str(LAT), "--method",
                              "two-position", "--json", "--gyro-bias-sigma", "0.01"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert abs(out["heading_deg"] - 210.0) < max(4 * out["sigma_heading_deg"], 0.05)


def _err(res):
    assert res.exit_code == 2, res.output
    text = res.stderr.strip()
    assert text.startswith("error:") and "\n" not in text
    return text


def test_align_bad_input(static_csv, tmp_path):
    base = ["align", "--imu", str(static_csv)]
    assert "--lat" in _err(runner.invoke(app, base + ["--lat", "95"]))
    assert "too close to the pole" in _err(runner.invoke(app, base + ["--lat", "89.5"]))
    text = _err(runner.invoke(app, base + ["--lat", str(LAT), "--duration", "30",
                                           "--heading-accuracy", "0.001"]))
    assert "--duration" in text and "too short" in text
    assert "outside the data" in _err(runner.invoke(app, base + ["--lat", "48",
                                                                  "--duration", "1e4"]))
    assert "file not found" in _err(runner.invoke(app, ["align", "--imu",
                                                        str(tmp_path / "no.csv"), "--lat",
                                                        "10"]))
    # a moving log: constant turn
    t = np.arange(3001) / 100.0
    inc = ConstantTurn.from_deg(LAT, 0.0, 0.0, 5.0, 2.0, 0.0).imu_increments(t)
    moving = tmp_path / "moving.csv"
    write_imu(inc, moving)
    text = _err(runner.invoke(app, ["align", "--imu", str(moving), "--lat", str(LAT)]))
    assert str(moving) in text and "not stationary" in text
    bad = tmp_path / "bad.csv"
    bad.write_text("t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y\n0,0,0,0,0,0\n")
    assert str(bad) in _err(runner.invoke(app, ["align", "--imu", str(bad), "--lat", "10"]))


@pytest.mark.skipif(not LG.is_file(), reason=f"psins-lasergyro data set not found at {LG}")
def test_align_lasergyro_file():
    res = runner.invoke(app, ["align", "--imu", str(LG), "--lat", "34.246048", "--start",
                              "600", "--duration", "300", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["heading_deg"] == pytest.approx(90.6, abs=1.5)
    assert out["file_header"]["heading0_deg"] == pytest.approx(90.6)


# ----------------------------------------------------------------------------- transfer
def test_transfer_alignment_from_the_command_line(tmp_path):
    """MEMS increments of a manoeuvring car at a lever arm, axes rotated by a known mounting;
    the base INS is the truth trajectory: the mounting comes back within 3σ."""
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent / "alignment"))
    import test_transfer as tt
    from strapdown.io.trajectory_csv import write_trajectory
    _, (t, g, a), base = tt.simulate(tt.MANOEUVRE, 3)
    write_imu(_frame(t, g, a), tmp_path / "mems.csv")
    write_trajectory(base, tmp_path / "base.csv")
    res = runner.invoke(app, ["align", "--imu", str(tmp_path / "mems.csv"), "--method", "transfer",
                              "--reference", str(tmp_path / "base.csv"),
                              "--lever-arm", "1.7,-0.8,-0.3", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    m, s = np.radians(out["mounting_deg"]), np.radians(out["sigma_mounting_deg"])
    assert np.all(np.abs(m - tt.MOUNT) < 3 * s) and np.all(s < math.radians(0.2))
    assert len(out["init"].split(",")) == 9
    bad = runner.invoke(app, ["align", "--imu", str(tmp_path / "mems.csv"), "--method",
                              "transfer", "--reference", str(tmp_path / "base.csv"),
                              "--lever-arm", "1,2"])
    assert bad.exit_code != 0 and "--lever-arm" in bad.output
    bad = runner.invoke(app, ["align", "--imu", str(tmp_path / "mems.csv"), "--lat", "45",
                              "--reference", str(tmp_path / "base.csv")])
    assert bad.exit_code != 0 and "--reference needs --method transfer" in bad.output
    bad = runner.invoke(app, ["align", "--imu", str(tmp_path / "mems.csv"), "--method",
                              "transfer"])
    assert bad.exit_code != 0 and "needs --reference" in bad.output
