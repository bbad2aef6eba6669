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
                              "--lever-arm", "1.7,-0.8,-0.3", "--json", "--imu-grade", "stim300"])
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



# ----------------------------------------------------------------------------- transfer, MEMS
def _tt():
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent / "alignment"))
    import test_transfer as tt
    return tt


@pytest.fixture(scope="module")
def rolling_files(tmp_path_factory):
    """MEMS with 500 deg/h gyro biases on a car rolling +-30 deg; base = nav-grade INS."""
    from strapdown.io.trajectory_csv import write_trajectory
    tt = _tt()
    _, (t, g, a), base = tt.simulate_rolling(seed=4)
    d = tmp_path_factory.mktemp("rolling")
    write_imu(_frame(t, g, a), d / "mems.csv")
    write_trajectory(base, d / "base.csv")
    glitch = base.copy()
    m = (glitch.index >= 40.0) & (glitch.index < 45.0)
    glitch.loc[m, "VN"] += 3.0
    glitch.loc[m, "lat"] += math.degrees(5.0 / 6.37e6)
    write_trajectory(glitch, d / "glitch.csv")
    return d, tt


def _transfer(d, *extra, ref="base.csv"):
    return runner.invoke(app, ["align", "--imu", str(d / "mems.csv"), "--method", "transfer",
                               "--reference", str(d / ref), "--lever-arm", "1.4,-0.7,-0.2",
                               *extra])


def test_transfer_rolling_mems_within_3_sigma_and_005_deg(rolling_files):
    d, tt = rolling_files
    res = _transfer(d, "--match", "both", "--json")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    err = np.degrees(np.radians(out["mounting_deg"]) - tt.R_MOUNT)
    sig = np.array(out["sigma_mounting_deg"])
    print("\nmounting error [deg]", err, "sigma", sig)
    assert np.all(np.abs(err) < 3 * sig) and np.all(np.abs(err) < 0.05)
    assert out["match"] == ["position", "velocity", "attitude"]
    rj = out["rejections"]
    assert rj["rejected"] == 0 and rj["rejected_fraction"] == 0.0 and rj["max_nis"] > 0
    assert set(rj["by_type"]) == {"position", "velocity", "attitude"}
    assert out["events"] == [] and out["degraded"] is False
    # the estimated gyro biases: the 500 deg/h are found
    assert np.allclose(out["gyro_bias_deg_h"], np.degrees(tt.R_GB) * 3600, atol=25.0)
    # velocity matching only (default), the grade given as values: consistent too
    res = _transfer(d, "--json", "--gyro-bias-sigma", "1000", "--arw", "0.5 deg/sqrt(h)",
                    "--vrw", "0.1", "--accel-bias-sigma", "10 mg",
                    "--reference-sigma-vel", "0.03")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    err = np.radians(out["mounting_deg"]) - tt.R_MOUNT
    assert np.all(np.abs(err) < 3 * np.radians(out["sigma_mounting_deg"]))
    assert out["mems_grade"]["gyro_bias_sigma_deg_h"] == pytest.approx(1000.0)
    assert out["reference_sigma"]["vel_m_s"] == pytest.approx(0.03)
    # text output: the rejection report
    res = _transfer(d)
    assert res.exit_code == 0, res.output
    assert "rejected 0 (0.0%)" in res.stdout and "largest NIS" in res.stdout


def test_transfer_glitch_recovers_with_events(rolling_files):
    d, tt = rolling_files
    res = _transfer(d, "--json", ref="glitch.csv")
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    acts = [e["action"] for e in out["events"]]
    assert "inflate" in acts and "reinit" in acts, out["events"]
    assert all(40.0 <= e["t"] <= 47.0 and e["reason"] for e in out["events"])
    err = np.radians(out["mounting_deg"]) - tt.R_MOUNT
    assert np.all(np.abs(err) < 3 * np.radians(out["sigma_mounting_deg"]))
    assert out["degraded"] is False and 0 < out["rejections"]["rejected"]
    text = _transfer(d, ref="glitch.csv")
    assert text.exit_code == 0 and "event t = " in text.stdout and "reinit" in text.stdout


def test_transfer_degraded_exit_status(rolling_files):
    """Reference sigma absurdly optimistic (1 mm/s, 1 mm): most updates rejected ->
    warning and exit 3, unless --allow-degraded."""
    d, _ = rolling_files
    args = ["--reference-sigma-vel", "0.0001", "--reference-sigma-pos", "0.0001 m"]
    res = _transfer(d, *args, "--json")
    assert res.exit_code == 3, res.output
    out = json.loads(res.stdout)
    assert out["degraded"] is True and out["warnings"]
    assert "warning: transfer alignment degraded" in res.stderr and "exit 3" in res.stderr
    res = _transfer(d, *args, "--json", "--allow-degraded")
    assert res.exit_code == 0 and json.loads(res.stdout)["degraded"] is True
    # an optimistic MEMS grade (5 deg/h for 500 deg/h gyros): inconsistent -> exit 3
    res = _transfer(d, "--gyro-bias-sigma", "5", "--arw", "0.15", "--vrw", "0.07")
    assert res.exit_code == 3, res.output
    assert "gyro bias estimate" in res.stderr and "too optimistic" in res.stderr


def test_inapplicable_options_are_errors(rolling_files, static_csv):
    d, _ = rolling_files
    for extra, opt in ((["--lat", "45"], "--lat"), (["--alt", "10"], "--alt"),
                       (["--level-only"], "--level-only"),
                       (["--heading-accuracy", "1"], "--heading-accuracy"),
                       (["--max-rate-scatter", "0.1"], "--max-rate-scatter"),
                       (["--plot", str(d / "p.png")], "--plot")):
        text = _err(_transfer(d, *extra))
        assert f"{opt} does not apply to --method transfer" in text, text
    st = ["align", "--imu", str(static_csv), "--lat", "48"]
    for extra, opt in ((["--reference", str(d / "base.csv")], "--reference"),
                       (["--match", "both"], "--match"),
                       (["--reference-sigma-vel", "0.1"], "--reference-sigma-vel"),
                       (["--mounting-sigma", "1"], "--mounting-sigma"),
                       (["--allow-degraded"], "--allow-degraded")):
        text = _err(runner.invoke(app, st + extra))
        assert f"{opt} needs --method transfer" in text, text
    assert "--level-only applies to --method analytic" in _err(
        runner.invoke(app, st + ["--method", "fine", "--level-only"]))
    text = _err(_transfer(d, "--imu-grade", "stim3000"))
    assert "--imu-grade" in text and "stim300" in text
    assert "--arw" in _err(_transfer(d, "--arw", "5 m/s"))
    assert "--match" in _err(_transfer(d, "--match", "heading"))
    assert "--match-attitude" in _err(_transfer(d, "--match", "both", "--match-attitude"))


# ----------------------------------------------------------------------------- static, vibration
@pytest.fixture(scope="module")
def vibrating_files(tmp_path_factory):
    import sys
    sys.path.insert(0, str(Path(__file__).resolve().parent / "alignment"))
    import test_stationarity as ta
    d = tmp_path_factory.mktemp("vib")
    t, g, a = ta._vibrating_car(seed=3)
    write_imu(_frame(t, g, a), d / "parked.csv")
    t, g, a = ta._vibrating_car(moving=True, seed=4)
    write_imu(_frame(t, g, a), d / "moving.csv")
    return d


def test_vibrating_parked_car_levels(vibrating_files):
    d = vibrating_files
    base = ["align", "--imu", str(d / "parked.csv"), "--lat", "45", "--alt", "300"]
    # the MEMS class: gyros cannot gyrocompass -> automatic level-only, vibration noted
    res = runner.invoke(app, base + ["--gyro-bias-sigma", "500", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["heading_known"] is False and out["heading_deg"] is None
    assert "cannot gyrocompass" in out["heading_unknown_reason"]
    assert out["sigma_heading_deg"] is None and out["init"] is None
    assert len(out["init_level"].split(",")) == 8
    for k in ("roll", "pitch"):                          # truth: level
        assert abs(out[f"{k}_deg"]) < 3 * out[f"sigma_{k}_deg"] + 1e-4, out
    assert out["stationary"]["rate_vibration"] is True and out["stationary"]["stationary"]
    # --level-only without any class; text output names the unknown heading
    res = runner.invoke(app, base + ["--level-only"])
    assert res.exit_code == 0, res.output
    assert "heading  unknown (level-only alignment requested)" in res.stdout
    assert "note: per-sample angular rate scatter" in res.stdout
    # a preset as the class: grade_mems (100 deg/h bias class) is too good for this 500 deg/h
    # sensor -> refused; an explicit --gyro-bias-sigma overrides the preset's value
    g = base + ["--imu-grade", "grade_mems", "--json", "--max-rate-scatter", "5 deg/s"]
    assert "mean angular rate" in _err(runner.invoke(app, g))
    res = runner.invoke(app, g + ["--gyro-bias-sigma", "600 deg/h"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["stationary"]["rate_vibration"] is False and out["heading_known"] is False
    assert out["sensor_class"]["sigma_gyro_bias"] == pytest.approx(math.radians(600) / 3600)
    # no class: the 500 deg/h mean rate is refused, the message names the options
    text = _err(runner.invoke(app, base))
    assert "not stationary" in text and "--level-only" in text and "--imu-grade" in text
    assert "--start/--duration" in text and "t_start" not in text
    # a car that drives off is refused even when levelling only
    text = _err(runner.invoke(app, ["align", "--imu", str(d / "moving.csv"), "--lat", "45",
                                    "--level-only"]))
    assert "not stationary" in text and "drifts" in text


def test_start_option_named(static_csv):
    text = _err(runner.invoke(app, ["align", "--imu", str(static_csv), "--lat", "48",
                                    "--start", "1e5"]))
    assert text.startswith("error: option '--start':") and "t_start" not in text
    assert "outside the data" in text and "--duration" not in text


@pytest.mark.skipif(not LG.is_file(), reason=f"psins-lasergyro data set not found at {LG}")
def test_align_takes_the_site_from_the_psins_header():
    """No --lat: the PSINS log's own site (34.246 deg, 380 m) is used and said so."""
    res = runner.invoke(app, ["align", "--imu", str(LG), "--start", "1200", "--duration", "300",
                              "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["site"] == "file header"
    assert out["init"].startswith("34.246")


def test_align_without_a_site_names_lat(tmp_path):
    t = np.arange(0, 60.0, 0.01)
    imu = pd.DataFrame({"t": t, "gyro_x": 0.0, "gyro_y": 0.0, "gyro_z": 0.0, "accel_x": 0.0,
                        "accel_y": 0.0, "accel_z": -9.8})
    path = tmp_path / "still.csv"
    imu.to_csv(path, index=False)
    res = runner.invoke(app, ["align", "--imu", str(path)])
    assert res.exit_code == 2 and "--lat is required" in res.output
