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
    # issue 15: the file has no time column, so apply needs --rate (no silent 102.4 Hz)
    r = _run("calibrate", "apply", "--imu", CSV, "--calibration", tmp_path / "cal.toml",
             "--out", tmp_path / "fixed.csv")
    assert r.exit_code == 2 and "--rate" in r.output and "\n" not in r.output.strip()
    assert not (tmp_path / "fixed.csv").exists()
    for rate in (102.4, 204.8):
        r = _run("calibrate", "apply", "--imu", CSV, "--calibration", tmp_path / "cal.toml",
                 "--out", tmp_path / "fixed.csv", "--rate", rate, "--json")
        assert r.exit_code == 0, r.output
        fixed = read_imu(tmp_path / "fixed.csv")
        assert len(fixed) == 10376
        assert fixed.t[1] == pytest.approx(1 / rate)


def _imucal_equations(g=9.81):
    """imucal's FerrarisCalibration accelerometer equations (Ferraris et al. 1995, eq.
    19-23, as imucal computes them), by hand from the raw CSV: b = diag(U_p + U_n) / 2,
    K R = (U_p - U_n) / (2 g), columns = the x, y, z up positions."""
    import pandas as pd
    raw = pd.read_csv(CSV)[["acc_x", "acc_y", "acc_z"]].to_numpy()
    doc = json.loads(LIST.read_text())
    m = {k: raw[v["start"]:v["end"]].mean(axis=0) for k, v in doc.items()}
    Up = np.column_stack([m["x_p"], m["y_p"], m["z_p"]])
    Un = np.column_stack([m["x_a"], m["y_a"], m["z_a"]])
    return (Up - Un) / (2 * g), np.diagonal((Up + Un) / 2)


@need_data
def test_recorded_session_methods_and_imucal_equations():
    out = {}
    for method in ("pairs", "lsq"):
        r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--method", method,
                 "--json")
        assert r.exit_code == 0, r.output
        out[method] = json.loads(r.stdout)
    K, b = _imucal_equations()
    pairs = out["pairs"]["accel"]
    np.testing.assert_allclose(pairs["matrix"], K, atol=1e-12)
    np.testing.assert_allclose(pairs["bias"], b, atol=1e-12)
    # every coefficient has its sigma (K 9, b 3), all positive
    sig = pairs["sigma"]
    assert all(sig[f"K_{a}{c}"] > 0 for a in "xyz" for c in "xyz")
    assert all(sig[f"b_{a}"] > 0 for a in "xyz")
    res = {m: max(o["checks"]["static_abs_f_error_calibrated_m_s2"]) for m, o in out.items()}
    # imucal's own result on this session: |f| - g 0.0016 m/s^2; lsq averages each bias over
    # the three pairs and is an order of magnitude worse: pairs is the default
    assert res["pairs"] < 0.0016 and res["lsq"] > 10 * res["pairs"], res
    assert out["pairs"]["accel_method"] == "pairs"
    r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--json")
    assert json.loads(r.stdout)["accel"]["matrix"] == pairs["matrix"]
    r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--method", "norm")
    assert r.exit_code == 2 and "needs at least 9 static poses" in r.output
    r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--method", "best")
    assert r.exit_code == 2 and "--method" in r.output


@need_data
def test_recorded_annotated_session_in_counts(tmp_path):
    from test_session import write_annotated
    p = tmp_path / "annotated.csv"
    write_annotated(p, acc_scale=2048 / 9.80665, gyr_scale=16.4)
    r = _run("calibrate", "session", "--imu", p, "--json")
    # counts read as m/s^2: rejected with a hint at --accel-unit, not a misfit
    assert r.exit_code == 2 and "--accel-unit" in r.output and "|f| = 2091 (median)" in r.output
    r = _run("calibrate", "session", "--imu", p, "--accel-unit", "counts:2048/g",
             "--gyro-unit", "counts:16.4/(deg/s)", "--json")
    assert r.exit_code == 0, r.output
    got = json.loads(r.stdout)
    assert got["segments"].endswith("(part labels)")
    ref = json.loads(_run("calibrate", "session", "--imu", CSV, "--segments", LIST,
                          "--json").stdout)
    for tri in ("accel", "gyro"):
        np.testing.assert_allclose(got[tri]["matrix"], ref[tri]["matrix"], atol=1e-9)
        np.testing.assert_allclose(got[tri]["bias"], ref[tri]["bias"], atol=1e-9)


@need_data
def test_accel_only_without_rotations(tmp_path):
    doc = {k: v for k, v in json.loads(LIST.read_text()).items() if not k.endswith("rot")}
    seg = tmp_path / "statics.json"
    seg.write_text(json.dumps(doc))
    r = _run("calibrate", "accel", "--imu", CSV, "--segments", seg, "--out",
             tmp_path / "a.toml", "--json")
    assert r.exit_code == 0, r.output
    K, b = _imucal_equations()
    cal = load_calibration(tmp_path / "a.toml")
    assert cal.gyro is None
    np.testing.assert_allclose(cal.accel.matrix, K, atol=1e-12)
    np.testing.assert_allclose(cal.accel.bias, b, atol=1e-12)
    r = _run("calibrate", "session", "--imu", CSV, "--segments", seg)
    assert r.exit_code == 2 and "no rotation or rate segments" in r.output


@need_data
def test_wrong_rate_hint():
    r = _run("calibrate", "session", "--imu", CSV, "--segments", LIST, "--rate", 51.2)
    assert r.exit_code == 2
    import re
    m = re.search(r"integrates to (-?[\d.]+) deg.*wrong \(--rate\), ([\d.]+) Hz would make "
                  "it 360 deg", r.output.replace("\n", " "))
    assert m, r.output
    angle, suggested = abs(float(m.group(1))), float(m.group(2))
    assert suggested == pytest.approx(51.2 * angle / 360, rel=1e-3)
    assert suggested == pytest.approx(102.4, rel=0.05)          # the true rate (K ~ 3 %)


@need_data
def test_mislabelled_pose_listed(tmp_path):
    doc = json.loads(LIST.read_text())
    x = doc["x_p"]
    mid = (x["start"] + x["end"]) // 2
    segs = [{"name": "x_p", "kind": "static", "start": x["start"], "stop": mid,
             "orientation": "x_up"},
            {"name": "x_p2", "kind": "static", "start": mid, "stop": x["end"],
             "orientation": "y_up"}]                               # wrong label
    for name in ("x_a", "y_p", "y_a", "z_p", "z_a"):
        segs.append({"name": name, "kind": "static", "start": doc[name]["start"],
                     "stop": doc[name]["end"], "orientation": name})
    p = tmp_path / "seg.json"
    p.write_text(json.dumps(segs))
    r = _run("calibrate", "accel", "--imu", CSV, "--segments", p, "--json")
    assert r.exit_code == 0, r.output
    rej = json.loads(r.stdout)["rejected_poses"]
    assert [(x["index"], x["name"]) for x in rej] == [(1, "x_p2")]
    assert "wrong label" in rej[0]["reason"] and "+y" in rej[0]["reason"]
    r = _run("calibrate", "accel", "--imu", CSV, "--segments", p)
    assert "rejected pose #1 x_p2: orientation label says up = +y" in " ".join(r.output.split())
    r = _run("calibrate", "accel", "--imu", CSV, "--segments", LIST, "--json")
    assert json.loads(r.stdout)["rejected_poses"] == []


def test_generic_csv_declared_units(session, tmp_path):
    d = session
    imu = read_imu(d / "imu.csv")
    with open(tmp_path / "g.csv", "w") as fh:
        fh.write("t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z\n")
        for t, w, f in zip(imu.t, imu.gyro * 180 / math.pi * 131, imu.accel / 9.80665):
            fh.write(f"{float(t)!r}," + ",".join(repr(float(v)) for v in (*w, *f)) + "\n")
    r = _run("calibrate", "session", "--imu", tmp_path / "g.csv", "--segments",
             d / "segments.json", "--accel-unit", "g", "--gyro-unit", "counts:131/(deg/s)",
             "--json")
    assert r.exit_code == 0, r.output
    ref = json.loads(_run("calibrate", "session", "--imu", d / "imu.csv", "--segments",
                          d / "segments.json", "--json").stdout)
    got = json.loads(r.stdout)
    np.testing.assert_allclose(got["accel"]["bias"], ref["accel"]["bias"], atol=1e-9)
    np.testing.assert_allclose(got["gyro"]["matrix"], ref["gyro"]["matrix"], atol=1e-9)
    r = _run("calibrate", "session", "--imu", tmp_path / "g.csv", "--segments",
             d / "segments.json", "--gyro-unit", "counts:x/(deg/s)")
    assert r.exit_code == 2 and "option '--gyro-unit'" in r.output
