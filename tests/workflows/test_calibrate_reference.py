"""strapdown calibrate reference: a used IMU against a reference SINS through the CLI
(simulated aircraft manoeuvre with rotation about all axes; exact truth), with the used
unit's record on other time tags (resampled), and a manoeuvre that cannot determine K."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
from typer.testing import CliRunner

from strapdown.alignment.offset_imu import offset_imu_increments
from strapdown.calibration.model import load_calibration
from strapdown.cli import app
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Pitch, Roll, Start, Turn
from strapdown.workflows.calibrate_reference import resample_increments

runner = CliRunner()
d = math.radians
LEVER = np.array([3.0, -1.5, 0.8])
MOUNT = np.radians([2.0, -3.0, 30.0])


def _write(path, t, dth, dv):
    df = pd.DataFrame({"t": t, **{f"dtheta_{a}": dth[:, i] for i, a in enumerate("xyz")},
                       **{f"dv_{a}": dv[:, i] for i, a in enumerate("xyz")}})
    df.to_csv(path, index=False, float_format="%.17g")
    return path


def _session(tmp_path, segs):
    prof = Profile(Start(d(50), d(30), 1000.0, 0.0, 0.0), segs)
    t = prof.sample_times(100.0)
    inc = prof.imu_increments(t).to_numpy()
    w = prof.w_ib_b(t)
    wm = np.vstack([np.zeros(3), prof.w_ib_b(0.5 * (t[1:] + t[:-1]))])
    dth_u, dv_u = offset_imu_increments(t, inc[:, :3], inc[:, 3:], w, wm, LEVER, MOUNT)
    rng = np.random.default_rng(4)
    Kg = np.eye(3) + rng.normal(0, 1e-3, (3, 3))
    Ka = np.eye(3) + rng.normal(0, 1e-3, (3, 3))
    bg, ba = np.radians(rng.normal(0, 10, 3)) / 3600, rng.normal(0, 5e-3, 3)
    dt = np.r_[0.0, np.diff(t)][:, None]
    arw, vrw = math.radians(0.15) / 60, 0.07 / 60
    ug = dth_u @ Kg.T + bg * dt + arw * np.sqrt(dt) * rng.standard_normal((t.size, 3))
    ua = dv_u @ Ka.T + ba * dt + vrw * np.sqrt(dt) * rng.standard_normal((t.size, 3))
    ref = _write(tmp_path / "ref.csv", t, inc[:, :3], inc[:, 3:])
    used = _write(tmp_path / "used.csv", t, ug, ua)
    return ref, used, (Kg, bg, Ka, ba), t, ug, ua


SEGS = [Accelerate(speed=100, duration=20), Turn(angle=d(90), rate=d(6)),
        Roll(angle=d(45), hold=3, rate=d(20), doublet=True),
        Pitch(angle=d(15), hold=3, rate=d(8), doublet=True), Turn(angle=d(-120), rate=d(8)),
        Roll(angle=d(-40), hold=3, rate=d(20)), Pitch(angle=d(-12), hold=3, rate=d(8))]


def test_reference_calibration_within_3_sigma(tmp_path):
    ref, used, (Kg, bg, Ka, ba), t, ug, ua = _session(tmp_path, SEGS)
    out = tmp_path / "cal.toml"
    res = runner.invoke(app, ["calibrate", "reference", "--imu", str(used), "--reference",
                              str(ref), "--mounting-used", "2,-3,30", "--out", str(out),
                              "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert np.allclose(s["lever_arm_m"], LEVER, atol=0.05)
    # the residual report: RMS per axis near the noise of a 1 s window mean, no outlier
    assert np.all(np.asarray(s["residual_rms"]["gyro"]) < 1e-4)
    assert s["outlier_windows"] == []
    cal = load_calibration(out)
    for triad, K, b in ((cal.gyro, Kg, bg), (cal.accel, Ka, ba)):
        sd = np.sqrt(np.diagonal(triad.covariance))[:12]
        err = np.r_[triad.matrix.ravel() - K.ravel(), triad.bias - b]
        assert np.all(np.abs(err) <= 3.5 * sd + 1e-12), (triad.kind, err / sd)
    # the used unit on other time tags (a 200 Hz record offset by half a sample) gives
    # the same calibration within its sigma
    t2 = t[0] + 0.0025 + np.arange(2 * (t.size - 1)) * 0.005
    dth2, dv2 = resample_increments(t, ug, ua, t2)
    used2 = _write(tmp_path / "used2.csv", t2, dth2, dv2)
    res2 = runner.invoke(app, ["calibrate", "reference", "--imu", str(used2), "--reference",
                               str(ref), "--mounting-used", "2,-3,30", "--json"])
    assert res2.exit_code == 0, res2.output
    s2 = json.loads(res2.stdout)
    assert s2["resampled"] is True
    a = {r["parameter"]: r for r in s["coefficients"]}
    for r in s2["coefficients"]:
        if r["parameter"].startswith(("gyro.K", "accel.K")):
            assert abs(r["value"] - a[r["parameter"]]["value"]) < 3 * a[r["parameter"]]["sigma"]


def test_a_disturbed_window_is_listed(tmp_path):
    ref, used, _, t, ug, ua = _session(tmp_path, SEGS)
    ua = ua.copy()
    k = np.searchsorted(t, t[0] + 40.2)
    ua[k:k + 50] += np.array([0.0, 0.05, 0.0]) * 0.01     # 5 m/s^2 bump for 0.5 s
    bad = _write(tmp_path / "bump.csv", t, ug, ua)
    res = runner.invoke(app, ["calibrate", "reference", "--imu", str(bad), "--reference",
                              str(ref), "--mounting-used", "2,-3,30", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)["outlier_windows"]
    assert any(o["triad"] == "accel" and o["t0"] <= t[0] + 40.2 <= o["t1"] + 1 for o in out)


def test_level_flight_does_not_determine_k(tmp_path):
    ref, used, *_ = _session(tmp_path, [Accelerate(speed=100, duration=30)])
    res = runner.invoke(app, ["calibrate", "reference", "--imu", str(used), "--reference",
                              str(ref)])
    assert res.exit_code == 2 and "does not determine" in res.output
    assert len(res.output.strip().splitlines()) == 1
