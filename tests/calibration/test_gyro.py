"""Gyro calibration: rate table (thesis 3.5), static second stage, Ferraris rotations.

Truth is the simulated stand (strapdown.calibration.stand): known K, b, G; every
coefficient must lie within its reported 3σ, and the reported σ must match the
Monte Carlo spread over 200 seeds (ratio 0.8-1.25).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.calibration import stand
from strapdown.calibration.gyro import (calibrate_gyro_rate_table, calibrate_gyro_rotations,
                                        gyro_bias_g_sensitivity)
from strapdown.calibration.model import PARAMETER_NAMES, TriadCalibration

D2R = math.pi / 180
LAT = math.radians(50.45)
G0 = 9.81

# (K errors, bias [rad/s], G [rad/s per m/s^2], white noise density [rad/s/sqrt(Hz)])
GRADES = {
    "stim300": dict(
        K=np.eye(3) + np.array([[5e-4, 1e-3, -8e-4], [-6e-4, -3e-4, 5e-4], [9e-4, -4e-4, 2e-4]]),
        b=np.array([10.0, -6.0, 3.0]) * D2R / 3600,
        G=np.array([[1.0, -0.5, 0.3], [0.2, 0.8, -0.4], [-0.6, 0.1, 1.2]]) * D2R / 3600 / G0,
        N=0.15 * D2R / 60),
    "mems": dict(
        K=np.eye(3) + np.array([[2e-2, 1e-2, -6e-3], [-8e-3, -1.5e-2, 4e-3], [7e-3, 9e-3, 1e-2]]),
        b=np.array([0.5, -0.3, 0.1]) * D2R,
        G=np.array([[0.1, -0.05, 0.02], [0.03, 0.08, -0.04], [-0.06, 0.01, 0.12]]) * D2R / G0,
        N=0.3 * D2R / 60),
}


def _truth(grade: str) -> TriadCalibration:
    p = GRADES[grade]
    return TriadCalibration("gyro", p["K"], p["b"], p["G"])


def _rate_table(grade: str, rng: np.random.Generator, dwell: float = 10.0):
    """7 rates -300..300 deg/s about each axis with the Earth rate, dwell-averaged."""
    w = stand.rate_table_programme(lat=LAT)
    truth = TriadCalibration("gyro", GRADES[grade]["K"], GRADES[grade]["b"])
    u = stand.simulate_outputs(truth, w, GRADES[grade]["N"], dwell, rng)
    return u, w, GRADES[grade]["N"] / math.sqrt(dwell)


def _z(est: TriadCalibration, truth: TriadCalibration, npar: int) -> np.ndarray:
    x = np.r_[est.matrix.ravel(), est.bias]
    t = np.r_[truth.matrix.ravel(), truth.bias]
    if npar == 21:
        x = np.r_[x, est.g_sensitivity.ravel()]
        t = np.r_[t, truth.g_sensitivity.ravel()]
    sd = np.sqrt(np.diagonal(est.covariance))[:npar]
    keep = sd > 0
    return (x - t)[keep] / sd[keep]


@pytest.mark.parametrize("grade", ["stim300", "mems"])
@pytest.mark.parametrize("given_sigma", [True, False])
def test_rate_table_recovers_k_and_b_within_3_sigma(grade, given_sigma):
    u, w, sig = _rate_table(grade, np.random.default_rng(11))
    est = calibrate_gyro_rate_table(u, w, sigma=sig if given_sigma else None)
    z = _z(est, _truth(grade), 12)
    assert np.all(np.abs(z) < 3.0), dict(zip(PARAMETER_NAMES, z.round(2)))
    assert est.covariance.shape == (12, 12)
    assert est.info["residuals"].shape == (21, 3)
    assert est.info["outliers"] == []


def test_rate_table_flags_an_outlier():
    u, w, sig = _rate_table("stim300", np.random.default_rng(3))
    u[5, 1] += 30 * sig
    est = calibrate_gyro_rate_table(u, w, sigma=sig)
    assert est.info["outliers"] == [5]


def test_rate_table_needs_two_rates_per_axis():
    w = np.diag([1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="at least two different inputs"):
        calibrate_gyro_rate_table(w, w, sigma=1e-5)


@pytest.mark.parametrize("grade", ["stim300", "mems"])
def test_rate_table_sigma_matches_monte_carlo(grade):
    """Reported σ (residual-based, the harder case) vs the spread over 200 seeds."""
    est, sds = [], []
    for seed in range(200):
        u, w, _ = _rate_table(grade, np.random.default_rng(1000 + seed))
        c = calibrate_gyro_rate_table(u, w)
        est.append(np.r_[c.matrix.ravel(), c.bias])
        sds.append(np.diagonal(c.covariance))
    spread = np.std(est, axis=0, ddof=1)
    reported = np.sqrt(np.mean(sds, axis=0))
    ratio = spread / reported
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio.round(3)


def _static_stage(grade: str, rng: np.random.Generator, dwell: float = 30.0):
    mats = stand.positions("6")
    f = stand.static_specific_force(mats, LAT)
    we = stand.static_earth_rate(mats, LAT)
    u = stand.simulate_outputs(_truth(grade), we, GRADES[grade]["N"], dwell, rng, f_true=f)
    return u, f, we, GRADES[grade]["N"] / math.sqrt(dwell)


@pytest.mark.parametrize("grade", ["stim300", "mems"])
def test_static_stage_recovers_bias_and_g_sensitivity(grade):
    truth = _truth(grade)
    u, f, we, sig = _static_stage(grade, np.random.default_rng(5))
    est = gyro_bias_g_sensitivity(u, f, we, truth.matrix, sigma=sig)
    z = _z(est, truth, 21)
    assert est.covariance.shape == (21, 21)
    assert np.all(np.abs(z) < 3.0), z.round(2)


def _rotations(grade: str, rng: np.random.Generator, fs: float = 200.0, t_rot: float = 4.0,
               pad: float = 0.5, signs=(1, -1, 1)):
    """Full-rate samples of three 360 deg turns about x, y, z (axis up, f = +g e_j):
    w(t) = (θ/T)(1 - cos 2π t/T), sampled mid-interval so that the sum is exactly θ."""
    p = GRADES[grade]
    truth = _truth(grade)
    dt = 1.0 / fs
    n, npad = int(t_rot * fs), int(pad * fs)
    k = np.arange(n) + 0.5
    out, f_rot = [], []
    for j, s in enumerate(signs):
        w = np.zeros((n + 2 * npad, 3))
        w[npad:npad + n, j] = s * 2 * np.pi / t_rot * (1 - np.cos(2 * np.pi * k / n))
        f = np.zeros(3)
        f[j] = G0
        u = truth.apply(w, np.tile(f, (len(w), 1)))
        out.append(u + p["N"] / math.sqrt(dt) * rng.standard_normal(u.shape))
        f_rot.append(f)
    return out, dt, np.array(f_rot)


def _ferraris(grade: str, rng: np.random.Generator):
    # statics without the Earth rate (unknown site: the session neglects it)
    mats = stand.positions("6")
    f = stand.static_specific_force(mats, LAT)
    dwell = 20.0
    u = stand.simulate_outputs(_truth(grade), np.zeros((6, 3)), GRADES[grade]["N"], dwell,
                               rng, f_true=f)
    s2 = gyro_bias_g_sensitivity(u, f, None, None, sigma=GRADES[grade]["N"] / math.sqrt(dwell))
    s2.info["noise_density"] = np.full(3, GRADES[grade]["N"])
    rots, dt, f_rot = _rotations(grade, rng)
    return calibrate_gyro_rotations(rots, dt, s2, f_rotation=f_rot)


@pytest.mark.parametrize("grade", ["stim300", "mems"])
def test_rotations_recover_k_within_3_sigma(grade):
    est = _ferraris(grade, np.random.default_rng(21))
    z = _z(est, _truth(grade), 21)
    assert np.all(np.abs(z) < 3.0), dict(zip(PARAMETER_NAMES, z.round(2)))
    np.testing.assert_allclose(est.info["rotation_angles_calibrated_deg"],
                               [360, -360, 360], atol=1e-9)


def test_rotations_sigma_matches_monte_carlo():
    est, sds = [], []
    for seed in range(200):
        c = _ferraris("mems", np.random.default_rng(500 + seed))
        est.append(c.matrix.ravel())
        sds.append(np.diagonal(c.covariance)[:9])
    ratio = np.std(est, axis=0, ddof=1) / np.sqrt(np.mean(sds, axis=0))
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio.round(3)
