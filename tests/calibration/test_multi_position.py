"""Tests of strapdown.calibration.multi_position on simulated hand-held sessions."""
import json

import numpy as np
import pytest
from handheld import G, simulate

from strapdown.calibration.accel import lower_triangular_equivalent
from strapdown.calibration.multi_position import (
    calibrate_accel_norm,
    calibrate_gyro_between_poses,
)
from strapdown.calibration.static_detect import detect_static_intervals
from strapdown.errors import InputError


def _true_intervals(s, trim=0.4):
    out = []
    for a, b in s.poses:
        i0, i1 = np.searchsorted(s.t, a + trim), np.searchsorted(s.t, b - trim)
        out.append((s.t[i0], s.t[i1 - 1], int(i0), int(i1)))
    return out


def _means(s, ivs):
    return np.array([s.accel[a:b].mean(0) for _, _, a, b in ivs])


def _z_accel(res, s):
    L = lower_triangular_equivalent(s.K_a)
    c = res.calibration
    err = np.r_[c.matrix.ravel() - L.ravel(), c.bias - s.b_a]
    sd = np.sqrt(np.diagonal(c.covariance))
    keep = sd > 0
    return err[keep] / sd[keep]


def _z_gyro(res, s, L):
    Q = np.linalg.solve(L, s.K_a)                      # accel frame = Q (true body)
    c = res.calibration
    err = np.r_[c.matrix.ravel() - (s.K_g @ Q.T).ravel(), c.bias - s.b_g]
    return err / np.sqrt(np.diagonal(c.covariance))


def test_pipeline_within_3_sigma():
    s = simulate(11, n_poses=20)
    det = detect_static_intervals(s.t, s.gyro, s.accel)
    acc = calibrate_accel_norm(_means(s, det.intervals), G)
    assert acc.rejected == [] and len(acc.used) == 21
    assert np.all(np.abs(_z_accel(acc, s)) < 3)
    gyr = calibrate_gyro_between_poses(s.t, s.gyro, acc.calibration.correct(s.accel),
                                       det.intervals)
    assert gyr.rejected == []
    assert np.all(np.abs(_z_gyro(gyr, s, acc.calibration.matrix)) < 3)
    json.dumps(acc.to_dict())
    json.dumps(gyr.to_dict())
    rep = acc.report()
    assert list(rep.columns) == ["parameter", "value", "sigma", "estimated"]
    assert rep["estimated"].sum() == 9
    assert gyr.report()["estimated"].sum() == 12


def test_accel_sigma_with_pose_sigma_matches_monte_carlo():
    """With each pose's sigma from its own |f| scatter (as calibrate multi-position does)
    the reported sigma has no few-degrees-of-freedom inflation: RMS error/sigma ~1."""
    zs = []
    for s in (simulate(100 + k, n_poses=16, params_seed=7) for k in range(100)):
        ivs = _true_intervals(s)
        sig = np.array([np.std(np.linalg.norm(s.accel[a:b], axis=1)) / np.sqrt(b - a)
                        for _, _, a, b in ivs])
        zs.append(_z_accel(calibrate_accel_norm(_means(s, ivs), G, sigma=sig), s))
    z = np.array(zs)
    assert 0.8 < np.sqrt(np.mean(z ** 2)) < 1.25
    per = np.sqrt(np.mean(z ** 2, axis=0))
    assert np.all((per > 0.8) & (per < 1.25)), per


def test_accel_sigma_matches_monte_carlo():
    z = np.array([_z_accel(calibrate_accel_norm(_means(s, _true_intervals(s)), G), s)
                  for s in (simulate(100 + k, n_poses=16, params_seed=7)
                            for k in range(100))])
    rms = np.sqrt(np.mean(z ** 2))
    assert 0.8 < rms < 1.25, rms
    per = np.sqrt(np.mean(z ** 2, axis=0))
    assert np.all((per > 0.6) & (per < 1.6)), per


def test_gyro_sigma_matches_monte_carlo():
    zs = []
    for k in range(30):
        s = simulate(200 + k, n_poses=12, params_seed=8)
        L = lower_triangular_equivalent(s.K_a)
        f_cal = np.linalg.solve(L, (s.accel - s.b_a).T).T     # true accel calibration
        res = calibrate_gyro_between_poses(s.t, s.gyro, f_cal, _true_intervals(s))
        zs.append(_z_gyro(res, s, L))
    z = np.array(zs)
    rms = np.sqrt(np.mean(z[:, :9] ** 2))
    assert 0.8 < rms < 1.25, rms
    # the bias sigma (white noise + the tremor's share of the mean) against its spread
    rms_b = np.sqrt(np.mean(z[:, 9:] ** 2))
    assert 0.8 < rms_b < 1.25, rms_b
    assert np.all(np.abs(z) < 4.5)


def test_too_few_poses():
    s = simulate(1, n_poses=7)
    with pytest.raises(InputError, match="needs >= 9 poses"):
        calibrate_accel_norm(_means(s, _true_intervals(s)), G)
    with pytest.raises(InputError, match="static intervals"):
        calibrate_gyro_between_poses(s.t, s.gyro, s.accel, _true_intervals(s)[:5])


def test_coplanar_poses():
    s = simulate(2, n_poses=14, coplanar=True)
    with pytest.raises(InputError, match="coplanar") as e:
        calibrate_accel_norm(_means(s, _true_intervals(s)), G)
    assert "\n" not in str(e.value)


def test_outlier_pose_rejected_and_listed():
    s = simulate(5, n_poses=20, outlier=(7, 0.3 * np.array([0.6, -0.48, 0.64])))
    res = calibrate_accel_norm(_means(s, _true_intervals(s)), G)
    assert [i for i, _ in res.rejected] == [7]
    assert "norm residual" in res.rejected[0][1]
    assert 7 not in res.used
    assert np.all(np.abs(_z_accel(res, s)) < 3.5)


def test_full_model_symmetric_gauge():
    s = simulate(3, n_poses=18)
    res = calibrate_accel_norm(_means(s, _true_intervals(s)), G, model="full")
    K = res.calibration.matrix
    assert np.allclose(K, K.T)
    U, sv, _ = np.linalg.svd(s.K_a)
    S = U @ np.diag(sv) @ U.T                              # polar factor K = S Q
    sd = np.sqrt(np.diagonal(res.calibration.covariance))[:9].reshape(3, 3)
    assert np.all(np.abs(K - S) < 3.5 * sd)
