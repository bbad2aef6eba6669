"""Bandwidth study (thesis Fig. 3.3) against closed forms."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from strapdown.analysis.bandwidth import (ARCMIN, ARCSEC, BrickWallGyro, IdealGyro,
                                          analytic_drift, bandwidth_drift, bandwidth_drift_case,
                                          filtered_coning_increments, gyro_gain,
                                          linear_gyro_drift, make_gyro, undetected_cone_drift)
from strapdown.imu.transfer_function import TransferFunction
from strapdown.motion.inertial_coning import coning_inertial_increments


def test_unfiltered_increments_are_the_exact_coning_increments():
    th, f, dt, n = math.radians(1.0), 3.0, 1e-3, 500
    ours = filtered_coning_increments(th, f, dt, n)
    ref = coning_inertial_increments(th, f, dt * np.arange(n + 1))[1:]
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-15)


def test_filtered_rate_is_the_steady_state_of_the_link():
    # independent check of gain and phase: scipy.signal.lsim of the thesis link
    g = TransferFunction.thesis_gyro()
    th, f = 10 * ARCMIN, 40.0
    om = 2 * math.pi * f
    t = np.arange(0, 0.6, 1e-5)
    w_true = -om * math.sin(th) * np.sin(om * t)
    _, y, _ = signal.lsim((g.num, g.den), w_true, t)
    h, _ = gyro_gain(g, f)
    assert abs(abs(h) - math.sqrt(0.5)) < 1e-9          # the 0.707 level at 40 Hz
    w_model = -om * math.sin(th) * abs(h) * np.sin(om * t + np.angle(h))
    tail = t > 0.4                                        # transients decayed
    scale = om * math.sin(th)
    assert np.max(np.abs(y[tail] - w_model[tail])) < 2e-3 * scale
    # and the increments are the integrals of that rate
    dt = 1e-3
    inc = filtered_coning_increments(th, f, dt, 600, h)
    k = np.arange(450, 600)
    mid = (k + 0.5) * dt
    approx = -om * math.sin(th) * abs(h) * np.sin(om * mid + np.angle(h)) * dt
    np.testing.assert_allclose(inc[k, 0], approx, atol=2e-3 * scale * dt)


def test_ideal_gyro_drift_is_the_algorithm_residual():
    for amp, f in [(60.0, 1.0), (10.0, 40.0), (10.0, 100.0)]:
        r = bandwidth_drift_case(amp * ARCMIN, f, IdealGyro(), min_duration=1.0)
        assert r["drift"] == r["residual"]
        assert abs(r["drift"]) < 1e-4 * r["undetected"]
    # the residual is the algorithm's: it falls with a faster gyro (order of the method)
    lo = bandwidth_drift_case(10 * ARCMIN, 100.0, "ideal", rate=2000.0)["residual"]
    hi = bandwidth_drift_case(10 * ARCMIN, 100.0, "ideal", rate=4000.0)["residual"]
    assert 8 < lo / hi < 20


@pytest.mark.parametrize("amp,f", [(60.0, 25.0), (10.0, 40.0), (10.0, 100.0), (60.0, 200.0)])
def test_brick_wall_below_the_coning_frequency_loses_the_whole_cone(amp, f):
    r = bandwidth_drift_case(amp * ARCMIN, f, BrickWallGyro(0.5 * f), min_duration=0.5)
    bound = float(undetected_cone_drift(amp * ARCMIN, f)) / ARCSEC
    assert r["gain"] == 0.0
    assert r["drift"] == pytest.approx(bound, rel=0.01)
    # and above the coning frequency it passes the cone: only the residual is left
    r2 = bandwidth_drift_case(amp * ARCMIN, f, BrickWallGyro(2 * f), min_duration=0.5)
    assert r2["drift"] == r2["residual"]


def test_undetected_cone_for_10_arcmin_at_40_hz_is_about_200_arcsec_per_s():
    d = float(undetected_cone_drift(10 * ARCMIN, 40.0)) / ARCSEC
    assert d == pytest.approx(219.32, abs=0.01)
    assert abs(d - 200) / 200 < 0.1                      # the thesis's "≈ 200"


def test_default_link_matches_the_analytic_law():
    df = bandwidth_drift((60.0, 10.0), (1, 5, 10, 20, 30, 40, 60, 100), "thesis",
                         min_duration=0.5, workers=2, progress=False)
    ok = np.abs(df["residual"]) < 0.01 * np.abs(df["law"])
    assert ok.sum() >= 12                                 # most points qualify
    rel = np.abs(df["drift"] - df["law"]) / np.abs(df["law"])
    assert rel[ok].max() < 0.05
    # the exact continuous law is much tighter than 5 %
    rel_exact = np.abs(df["drift"] - df["exact"]) / np.abs(df["exact"])
    assert rel_exact[ok].max() < 1e-3
    # the resonant rise below the bandwidth gives a leading (negative) drift
    low = df[(df["freq"] == 10) & (df["amplitude_arcmin"] == 10)].iloc[0]
    assert low["gain"] > 1 and low["drift"] < 0
    at40 = df[(df["freq"] == 40) & (df["amplitude_arcmin"] == 10)].iloc[0]
    assert at40["drift"] == pytest.approx(109.66, abs=0.05)


def test_laws_agree_for_small_angles_and_limits():
    th, f = 10 * ARCMIN, 40.0
    for a in (0.0, 0.5, 0.9, 1.2):
        assert linear_gyro_drift(th, f, a) == pytest.approx(analytic_drift(th, f, a), rel=1e-4)
    assert linear_gyro_drift(th, f, 1.0) == pytest.approx(0.0, abs=1e-15)
    assert linear_gyro_drift(th, f, 0.0) == pytest.approx(undetected_cone_drift(th, f),
                                                          rel=1e-12)


def test_make_gyro_specifications():
    assert isinstance(make_gyro("ideal"), IdealGyro)
    assert make_gyro("brickwall:30").cutoff_hz == 30.0
    g = make_gyro("butter:40")
    assert abs(gyro_gain(g, 40.0)[0]) == pytest.approx(math.sqrt(0.5), rel=1e-9)
    w = 2 * math.pi * 10.0
    g = make_gyro(((w,), (1.0, w)))                        # first-order lag, 10 Hz
    assert abs(gyro_gain(g, 10.0)[0]) == pytest.approx(math.sqrt(0.5), rel=1e-12)
    assert make_gyro(f"tf:{w};1,{w}").num == (w,)
    with pytest.raises(ValueError):
        make_gyro("nonsense")
    with pytest.raises(ValueError):
        make_gyro("brickwall:-1")


def test_study_and_command(tmp_path):
    import json

    import typer
    from typer.testing import CliRunner

    from strapdown.cli.study import register
    from strapdown.workflows.study_bandwidth import run_bandwidth_study
    result, fig = run_bandwidth_study(freqs=(1, 40), workers=1, progress=False)
    th = result["thesis"]
    assert list(th["thesis_drift"]) == [0.006, 10.8]
    assert th["gain_implied_by_thesis"].iloc[1] == pytest.approx(0.975, abs=0.001)
    assert result["resolution"]["points"] == 4 and fig.axes

    app = typer.Typer()
    study = typer.Typer()
    app.add_typer(study, name="study")
    register(study)
    png, csv = tmp_path / "f.png", tmp_path / "t.csv"
    res = CliRunner().invoke(app, ["study", "bandwidth", "--freqs", "40", "--amplitudes",
                                   "10", "--gyro", "brickwall:20", "--workers", "1", "--json",
                                   "--plot", str(png), "--out", str(csv)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["fig_3_3"][0]["drift"] == pytest.approx(219.32, abs=0.01)
    assert png.stat().st_size > 0 and csv.stat().st_size > 0
    res = CliRunner().invoke(app, ["study", "bandwidth", "--num", "1", "--workers", "1"])
    assert res.exit_code == 2 and "--den" in res.output
