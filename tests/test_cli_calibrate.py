"""`strapdown calibrate session|accel|gyro|apply` and `navigate --calibration`."""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.calibration.model import load_calibration
from strapdown.cli import app
from strapdown.io.imu_csv import read_imu, write_imu

sys.path.insert(0, str(Path(__file__).parent / "calibration"))
from test_session import ACCEL, CSV, GYRO, LIST, need_data, simulate_session  # noqa: E402

runner = CliRunner()


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    d = tmp_path_factory.mktemp("cal")
    imu, doc = simulate_session(np.random.default_rng(3))
    write_imu(imu, d / "imu.csv")
    (d / "segments.json").write_text(json.dumps(doc))
    return d


def _run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_session_apply_navigate(session):
    d = session
    r = _run("calibrate", "session", "--imu", d / "imu.csv", "--segments", d / "segments.json",
             "--out", d / "cal.toml", "--json")
    assert r.exit_code == 0, r.output
    summary = json.loads(r.stdout)
    assert summary["out"] == str(d / "cal.toml")
    cal = load_calibration(d / "cal.toml")
    assert np.max(np.abs(cal.gyro.matrix - GYRO.matrix)) < 1e-3
    assert np.max(np.abs(cal.accel.bias - ACCEL.bias)) < 1e-3
    assert cal.gyro.g_sensitivity is not None and cal.gyro.covariance is not None

    r = _run("calibrate", "apply", "--imu", d / "imu.csv", "--calibration", d / "cal.toml",
             "--out", d / "fixed.csv", "--json")
    assert r.exit_code == 0, r.output
    fixed = read_imu(d / "fixed.csv")
    # the corrected x_p static reads +g on x and nothing on the others
    seg = json.loads((d / "segments.json").read_text())["x_p"]
    f = fixed.accel[seg["start"]:seg["end"]].mean(axis=0)
    np.testing.assert_allclose(f, [9.81, 0, 0], atol=2e-3)
    w = fixed.gyro[seg["start"]:seg["end"]].mean(axis=0)
    assert np.max(np.abs(w)) < 0.01 * math.pi / 180          # bias removed (< 0.01 deg/s)

    # navigate over the first static (x_p: x up = FRD pitch +90 deg is awkward; use z_a,
    # z down = level FRD) with and without the calibration: the calibrated run drifts less
    z = json.loads((d / "segments.json").read_text())["z_a"]
    raw = read_imu(d / "imu.csv")
    sl = slice(z["start"], z["end"])
    part = type(raw)(t=raw.t[sl] - raw.t[sl][0], kind="rates", gyro=raw.gyro[sl],
                     accel=raw.accel[sl])
    write_imu(part, d / "level.csv")
    drift = {}
    for name, extra in (("raw", []), ("cal", ["--calibration", d / "cal.toml"])):
        r = _run("navigate", "--imu", d / "level.csv", "--init", "50,30,100,0,0,0,0,0,0",
                 "--out", d / f"nav_{name}.csv", "--json", *extra)
        assert r.exit_code == 0, r.output
        s = json.loads(r.stdout)
        assert s["calibration"] == (None if name == "raw" else str(d / "cal.toml"))
        drift[name] = math.hypot(s["final"]["VN"], s["final"]["VE"])
    assert drift["cal"] < 0.2 * drift["raw"], drift


def test_accel_only_and_gyro_only(session):
    d = session
    for what, present, absent in (("accel", "accel", "gyro"), ("gyro", "gyro", "accel")):
        out = d / f"{what}.toml"
        r = _run("calibrate", what, "--imu", d / "imu.csv", "--segments", d / "segments.json",
                 "--out", out)
        assert r.exit_code == 0, r.output
        cal = load_calibration(out)
        assert getattr(cal, present) is not None and getattr(cal, absent) is None


def test_bad_segments_one_line_error(session, tmp_path):
    doc = json.loads((session / "segments.json").read_text())
    doc["x_a"]["start"] = doc["x_p"]["end"] - 10
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    r = _run("calibrate", "session", "--imu", session / "imu.csv", "--segments", bad)
    assert r.exit_code == 2
    assert "bad.json: segment 'x_a': overlaps segment 'x_p'" in r.output
    r = _run("calibrate", "apply", "--imu", session / "imu.csv", "--calibration",
             tmp_path / "none.toml", "--out", tmp_path / "o.csv")
    assert r.exit_code == 2 and "none.toml" in r.output


@need_data
def test_recorded_imucal_session(tmp_path):
    r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--out",
             tmp_path / "cal.toml")
    assert r.exit_code == 0, r.output
    assert "static | |f| - g | max [m/s^2]" in r.output
    r = _run("calibrate", "apply", "--imu", CSV, "--calibration", tmp_path / "cal.toml",
             "--out", tmp_path / "fixed.csv", "--json")
    assert r.exit_code == 0, r.output
    fixed = read_imu(tmp_path / "fixed.csv")
    assert len(fixed) == 10376
    assert fixed.t[1] == pytest.approx(1 / 102.4)
