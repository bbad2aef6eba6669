"""strapdown calibrate multi-position on simulated hand-held sessions (exact truth from
tests/calibration/handheld.py): every pose found, coefficients within 3 sigma, counts with
declared units equal to SI, named errors, the report."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.calibration.model import load_calibration
from strapdown.cli import app

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "calibration"))
from handheld import G, simulate  # noqa: E402

runner = CliRunner()


def _write(session, path, accel_scale=1.0, gyro_scale=1.0):
    df = pd.DataFrame({"t": session.t})
    for i, a in enumerate("xyz"):
        df[f"gyro_{a}"] = session.gyro[:, i] * gyro_scale
    for i, a in enumerate("xyz"):
        df[f"accel_{a}"] = session.accel[:, i] * accel_scale
    df.to_csv(path, index=False, float_format="%.17g")
    return path


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    s = simulate(seed=3, n_poses=16)
    d = tmp_path_factory.mktemp("mp")
    return s, _write(s, d / "session.csv"), d


def _within(est, sigma, truth, k=3.0):
    est, sigma, truth = map(np.asarray, (est, sigma, truth))
    return np.all(np.abs(est - truth) <= k * sigma + 1e-12)


def test_poses_found_and_coefficients_within_3_sigma(session, tmp_path):
    from strapdown.calibration.accel import lower_triangular_equivalent
    s, path, _ = session
    out = tmp_path / "cal.toml"
    res = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(path), "--out",
                              str(out), "--gravity", repr(G), "--json"])
    assert res.exit_code == 0, res.output
    summ = json.loads(res.stdout)
    assert len(summ["intervals"]) == len(s.poses) and summ["rejected_poses"] == []
    cal = load_calibration(out)
    # the accelerometer in its triangular gauge (sensor x = body x, x-y plane); the gyro
    # in the axes of the calibrated accelerometer
    L = lower_triangular_equivalent(s.K_a)
    Q = np.linalg.solve(cal.accel.matrix, s.K_a)
    for triad, K, b in ((cal.accel, L, s.b_a), (cal.gyro, s.K_g @ Q.T, s.b_g)):
        sd = np.sqrt(np.diagonal(triad.covariance))
        assert _within(triad.matrix.ravel(), sd[:9], K.ravel()), triad.kind
        assert _within(triad.bias, sd[9:12], b), triad.kind
    c = summ["checks"]
    assert max(c["static_abs_f_error_calibrated_m_s2"]) < 0.01 < max(
        c["static_abs_f_error_raw_m_s2"])
    res = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(path),
                              "--gravity", "98.1"])
    assert res.exit_code == 2 and "option '--gravity'" in res.output


def test_counts_with_declared_units_equal_si(session, tmp_path):
    s, path, d = session
    counts = _write(s, d / "counts.csv", accel_scale=16384 / G, gyro_scale=131 / (np.pi / 180))
    a = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(path), "--json"])
    b = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(counts), "--json",
                            "--accel-unit", "counts:16384/g",
                            "--gyro-unit", "counts:131/(deg/s)"])
    assert a.exit_code == 0 and b.exit_code == 0, b.output
    sa, sb = json.loads(a.stdout), json.loads(b.stdout)
    for name in ("accel", "gyro"):
        assert np.allclose(sa[name]["matrix"], sb[name]["matrix"], rtol=0, atol=1e-9)
        assert np.allclose(sa[name]["bias"], sb[name]["bias"], rtol=1e-9, atol=1e-12)


def test_too_few_poses_is_a_named_error(tmp_path):
    s = simulate(seed=1, n_poses=6)
    path = _write(s, tmp_path / "few.csv")
    res = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(path)])
    assert res.exit_code == 2, res.output
    msg = res.output.strip()
    assert len(msg.splitlines()) == 1 and "9" in msg and "poses" in msg, msg


def test_outlier_pose_listed_and_report_written(tmp_path):
    pytest.importorskip("plotly")
    s = simulate(seed=5, n_poses=16, outlier=(7, np.array([0.3, 0.0, 0.0])))
    path = _write(s, tmp_path / "o.csv")
    res = runner.invoke(app, ["calibrate", "multi-position", "--imu", str(path), "--report",
                              str(tmp_path / "rep"), "--accel-only"])
    assert res.exit_code == 0, res.output
    assert "rejected pose #7" in res.output
    assert (tmp_path / "rep" / "index.html").is_file()
