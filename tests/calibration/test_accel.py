"""Tests of strapdown.calibration.accel: pairs, least squares and norm calibration."""
import numpy as np
import pytest

from strapdown.calibration import TriadCalibration
from strapdown.calibration import stand
from strapdown.calibration.accel import (calibrate_accel, local_gravity,
                                         lower_triangular_equivalent)
from strapdown.errors import InputError

LAT_DEG = 50.45
LAT = np.deg2rad(LAT_DEG)
G = local_gravity(LAT_DEG)
MG = 9.80665e-3
ARCMIN = np.deg2rad(1 / 60)

# STIM300-class: bias ~0.75 mg, scale 300 ppm, misalignment 1 arcmin..1 mrad;
# white noise 0.06 m/s/sqrt(h) = 1e-3 m/s^2/sqrt(Hz), 60 s per position
STIM = TriadCalibration("accel", np.eye(3) + np.diag([3e-4, -2.5e-4, 1.5e-4])
                        + np.array([[0, ARCMIN, -1e-3], [5e-4, 0, 2 * ARCMIN],
                                    [-1e-3, 3e-4, 0]]), 0.75 * MG * np.array([1, -0.8, 0.6]))
STIM_NOISE, STIM_DWELL = 1e-3, 60.0
# MEMS-class: bias 20 mg, scale 1 %, misalignment 0.5 deg
D05 = np.deg2rad(0.5)
MEMS = TriadCalibration("accel", np.eye(3) + np.diag([1e-2, -8e-3, 6e-3])
                        + D05 * np.array([[0, 1, -0.7], [0.5, 0, 1], [-1, 0.8, 0]]),
                        20 * MG * np.array([1, -0.7, 0.4]))
MEMS_NOISE, MEMS_DWELL = 2e-3, 30.0


def _data(cal, kind, noise, dwell, seed):
    f = stand.static_specific_force(stand.positions(kind), LAT)
    u = stand.simulate_outputs(cal, f, noise, dwell, np.random.default_rng(seed))
    return u, f, noise / np.sqrt(dwell)


def _err(est, cal, lower=False):
    K = lower_triangular_equivalent(cal.matrix) if lower else cal.matrix
    return np.r_[est.matrix.ravel() - K.ravel(), est.bias - cal.bias]


@pytest.mark.parametrize("cal,noise,dwell", [(STIM, STIM_NOISE, STIM_DWELL),
                                             (MEMS, MEMS_NOISE, MEMS_DWELL)])
@pytest.mark.parametrize("kind,method", [("6", "pairs"), ("6", "lsq"), ("12", "lsq"),
                                         ("24", "lsq"), ("single_axis", "pairs")])
def test_recovery_within_3_sigma(cal, noise, dwell, kind, method):
    u, f, sd = _data(cal, kind, noise, dwell, 11)
    est = calibrate_accel(u, f, G, sigma=sd, method=method)
    s = np.sqrt(np.diagonal(est.covariance))
    assert np.all(np.abs(_err(est, cal)) < 3 * s)
    assert est.info["outliers"] == []
    # without sigma: estimated from the residuals, the same estimate
    est2 = calibrate_accel(u, f, G, method=method)
    np.testing.assert_allclose(est2.matrix, est.matrix, atol=1e-12)


@pytest.mark.parametrize("cal,noise,dwell", [(STIM, STIM_NOISE, STIM_DWELL),
                                             (MEMS, MEMS_NOISE, MEMS_DWELL)])
def test_reported_sigma_matches_monte_carlo(cal, noise, dwell):
    errs, errs_est, var_est, errs_p = [], [], [], []
    for seed in range(200):
        u, f, sd = _data(cal, "18", noise, dwell, 1000 + seed)
        e = calibrate_accel(u, f, G, sigma=sd)
        errs.append(_err(e, cal))
        e2 = calibrate_accel(u, f, G)
        errs_est.append(_err(e2, cal))
        var_est.append(np.diagonal(e2.covariance))
        u6, f6, _ = _data(cal, "6", noise, dwell, 5000 + seed)
        errs_p.append(_err(calibrate_accel(u6, f6, G, sigma=sd, method="pairs"), cal))
    s = np.sqrt(np.diagonal(e.covariance))
    ratio = np.std(errs, axis=0) / s
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio
    # estimated sigma (dof = 14 per sensor): RMS of the reported sigma
    ratio2 = np.std(errs_est, axis=0) / np.sqrt(np.mean(var_est, axis=0))
    assert np.all((ratio2 > 0.8) & (ratio2 < 1.25)), ratio2
    ep = calibrate_accel(u6, f6, G, sigma=sd, method="pairs")
    ratio3 = np.std(errs_p, axis=0) / np.sqrt(np.diagonal(ep.covariance))
    assert np.all((ratio3 > 0.8) & (ratio3 < 1.25)), ratio3


def test_pairs_and_lsq_agree_on_six_positions():
    # On the 6 canonical positions the LSQ normal matrix is diag(2 g^2 I, 6): K is the
    # same closed form (rounding only); LSQ's b_j averages all three pairs (var s^2/6)
    # while pairs uses axis j's own pair (var s^2/2). LSQ being efficient, the
    # difference has var s^2/2 - s^2/6 = s^2/3.
    d = []
    for seed in range(200):
        u, f, sd = _data(MEMS, "6", MEMS_NOISE, MEMS_DWELL, seed)
        p = calibrate_accel(u, f, G, method="pairs")
        q = calibrate_accel(u, f, G, method="lsq")
        np.testing.assert_allclose(p.matrix, q.matrix, rtol=0, atol=1e-14)
        d.append(p.bias - q.bias)
        assert np.all(np.abs(p.bias - q.bias) < 5 * sd / np.sqrt(3))
    ratio = np.std(d, axis=0) / (sd / np.sqrt(3))
    assert np.all((ratio > 0.8) & (ratio < 1.25)), ratio


@pytest.mark.parametrize("cal", [STIM, MEMS])
@pytest.mark.parametrize("kind", ["12", "18", "24"])
def test_norm_method_without_orientations(cal, kind):
    u, f, sd = _data(cal, kind, STIM_NOISE, STIM_DWELL, 21)
    est = calibrate_accel(u, None, G, sigma=sd)
    assert est.info["method"] == "norm"
    s = np.sqrt(np.diagonal(est.covariance))
    e = _err(est, cal, lower=True)
    free = s > 0
    assert free.sum() == 9
    assert np.all(np.abs(e[free]) < 3 * s[free]), e / np.where(free, s, 1)
    np.testing.assert_array_equal(np.triu(est.matrix, 1), 0.0)
    # the scale factors: diag(L) = diag(K) to second order in the misalignment
    s_diag = s[[0, 4, 8]]
    np.testing.assert_array_less(np.abs(est.scale_factor - cal.scale_factor),
                                 3 * s_diag + np.sum(cal.misalignment ** 2))
    # the calibrated norm is g in every position
    np.testing.assert_allclose(np.linalg.norm(est.correct(u), axis=1), G, atol=5 * sd)


def test_wrong_orientation_and_motion_are_flagged():
    u, f, sd = _data(MEMS, "18", MEMS_NOISE, MEMS_DWELL, 3)
    f_bad = f.copy()
    f_bad[7] = -f[7]                           # entered up/down swapped
    u_bad = u.copy()
    u_bad[11] += 30 * sd * f[11] / G          # moved during the static interval
    for s in (sd, None):
        est = calibrate_accel(u_bad, f_bad, G, sigma=s)
        assert est.info["outliers"] == [7, 11]
        assert np.all(np.abs(_err(est, MEMS)) < 4 * np.sqrt(np.diagonal(est.covariance)))
    with pytest.raises(InputError, match="position 7"):
        calibrate_accel(u_bad, f_bad, G, sigma=sd, raise_on_outlier=True)
    # the norm method sees motion (not a swapped attitude, which has the same norm)
    est = calibrate_accel(u_bad, None, G, sigma=sd)
    assert est.info["outliers"] == [11]


def test_bad_input():
    u, f, sd = _data(STIM, "6", STIM_NOISE, STIM_DWELL, 0)
    with pytest.raises(InputError, match="at least 6"):
        calibrate_accel(u[:5], f[:5], G)
    with pytest.raises(InputError, match="at least 9"):
        calibrate_accel(u, None, G)
    us, fs, _ = _data(STIM, "single_axis", STIM_NOISE, STIM_DWELL, 0)
    keep = np.array(stand.position_labels("single_axis")) != "-y up"
    with pytest.raises(InputError, match=r"missing: -y up"):
        calibrate_accel(us[keep], fs[keep], G, method="pairs")
    u2 = u.copy()
    u2[2, 1] = np.nan
    with pytest.raises(InputError, match=r"position\(s\) \[2\]"):
        calibrate_accel(u2, f, G)
    f2 = f.copy()
    f2[4, 0] = np.inf
    with pytest.raises(InputError, match="f_true"):
        calibrate_accel(u, f2, G)
    with pytest.raises(InputError, match="span"):
        calibrate_accel(np.r_[u[:2], u[:2], u[:2]], np.r_[f[:2], f[:2], f[:2]], G)
    with pytest.raises(InputError, match="method"):
        calibrate_accel(u, f, G, method="kalman")
    with pytest.raises(InputError, match="sigma"):
        calibrate_accel(u, f, G, sigma=-1.0)
    with pytest.raises(InputError, match="gravity"):
        calibrate_accel(u, f, float("nan"))
    # the 6 faces only (repeated) do not determine K from the norm
    m = stand.positions("6")
    uu = np.r_[u, u + 1e-6]
    with pytest.raises(InputError, match="norm"):
        calibrate_accel(uu, None, G)
    assert m.shape == (6, 3, 3)
