"""Calibration of a used SINS against a reference SINS (strapdown.calibration.reference).

Manoeuvre: an aircraft profile (250 s, 100 Hz) with take-off acceleration, coordinated
turns of both signs (rotation about z, bank entries about x), roll doublets to +-45..50 deg
(rotation about x, specific force along y) and pitch doublets to +-12..20 deg (rotation
about y, specific force along x), a climb and a descent: rotation about all axes and
varied specific-force directions. Used unit: STIM300-class triads (ARW 0.15 deg/sqrt(h),
VRW 0.07 m/s/sqrt(h), K off-identity ~1e-3, biases 10 deg/h / 5 mg) at lever arm
(3, -1.5, 0.8) m, mounting (2, -3, 30) deg; reference ideal (or with given errors).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown import rotation as rot
from strapdown.alignment.offset_imu import offset_imu_increments
from strapdown.calibration.reference import (ObservabilityError, ReferenceErrors,
                                             calibrate_against_reference,
                                             reference_error_propagation)
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Climb, Descend, Pitch, Roll, Start, Turn

d = math.radians
LEVER = np.array([3.0, -1.5, 0.8])
MOUNT = np.radians([2.0, -3.0, 30.0])
RATE = 100.0
ARW = math.radians(0.15) / 60
VRW = 0.07 / 60


def _truth(seed: int = 1):
    rng = np.random.default_rng(seed)
    Kg = np.eye(3) + rng.normal(0, 1e-3, (3, 3))
    Ka = np.eye(3) + rng.normal(0, 1e-3, (3, 3))
    bg = np.radians(rng.normal(0, 10, 3)) / 3600
    ba = rng.normal(0, 5e-3, 3)
    return Kg, bg, Ka, ba


def _ideal(profile: Profile):
    t = profile.sample_times(RATE)
    inc = profile.imu_increments(t).to_numpy()
    w = profile.w_ib_b(t)
    wm = np.vstack([np.zeros(3), profile.w_ib_b(0.5 * (t[1:] + t[:-1]))])
    dth_u, dv_u = offset_imu_increments(t, inc[:, :3], inc[:, 3:], w, wm, LEVER, MOUNT)
    return t, inc[:, :3], inc[:, 3:], dth_u, dv_u


@pytest.fixture(scope="module")
def sim():
    segs = [Accelerate(speed=100, duration=20), Turn(angle=d(90), rate=d(6)),
            Roll(angle=d(45), hold=3, rate=d(20), doublet=True),
            Pitch(angle=d(15), hold=3, rate=d(8), doublet=True),
            Turn(angle=d(-120), rate=d(8)), Climb(delta_altitude=300, vertical_speed=10),
            Roll(angle=d(-40), hold=3, rate=d(20)), Accelerate(speed=150, duration=15),
            Pitch(angle=d(-12), hold=3, rate=d(8)), Turn(angle=d(180), rate=d(7)),
            Descend(delta_altitude=200, vertical_speed=10),
            Roll(angle=d(50), hold=2, rate=d(25), doublet=True),
            Pitch(angle=d(20), hold=2, rate=d(10), doublet=True)]
    return _ideal(Profile(Start(d(50), d(30), 1000.0, 0.0, 0.0), segs))


def _used(t, dth_u, dv_u, truth, rng):
    Kg, bg, Ka, ba = truth
    dt = np.r_[0.0, np.diff(t)][:, None]
    ug = dth_u @ Kg.T + bg * dt + ARW * np.sqrt(dt) * rng.standard_normal((t.size, 3))
    ua = dv_u @ Ka.T + ba * dt + VRW * np.sqrt(dt) * rng.standard_normal((t.size, 3))
    return ug, ua


def _truth_vector(truth):
    Kg, bg, Ka, ba = truth
    return np.r_[Kg.ravel(), bg, Ka.ravel(), ba, MOUNT, LEVER]


def test_recovery_within_3_sigma(sim):
    t, dth, dv, dth_u, dv_u = sim
    truth = _truth()
    ug, ua = _used(t, dth_u, dv_u, truth, np.random.default_rng(7))
    r = calibrate_against_reference(t, dth, dv, ug, ua, mounting=MOUNT)
    sd = np.sqrt(np.diagonal(r.covariance))
    err = r.estimate - _truth_vector(truth)
    free = sd > 0                                   # mounting given: σ = 0, exact
    assert np.all(np.abs(err[free]) <= 3 * sd[free]), dict(zip(np.array(r.names)[free],
                                                               err[free] / sd[free]))
    assert np.allclose(r.mounting, MOUNT)
    assert r.calibration.gyro.covariance.shape == (12, 12)
    assert set(r.calibration.gyro.sigma) >= {"K_xx", "b_z"}


def test_unknown_mounting_polar_convention(sim):
    t, dth, dv, dth_u, dv_u = sim
    truth = _truth()
    Kg, bg, Ka, ba = truth
    ug, ua = _used(t, dth_u, dv_u, truth, np.random.default_rng(8))
    r = calibrate_against_reference(t, dth, dv, ug, ua)
    C = rot.mat_from_rph(*MOUNT).T
    g, a = r.calibration.gyro, r.calibration.accel
    assert np.allclose(g.matrix, g.matrix.T, atol=1e-12)          # K_g symmetric by definition
    # the observable products A = K C_ur are recovered (≈ 1e-4 level)
    assert np.max(np.abs(g.matrix @ r.mat_ur - Kg @ C)) < 5 * max(g.sigma.values())
    assert np.max(np.abs(a.matrix @ r.mat_ur - Ka @ C)) < 5 * max(a.sigma.values())
    # mounting differs from the true one by the antisymmetric part of K_g only (~1e-3 rad)
    dC = r.mat_ur @ C.T
    assert rot.rotvec_from_mat(dC).max() < 3e-3
    assert np.all(r.sigma["mounting.yaw"] > 0)


def test_sigma_consistent_with_monte_carlo(sim):
    t, dth, dv, dth_u, dv_u = sim
    truth = _truth()
    tv = _truth_vector(truth)
    errs, sds = [], []
    for seed in range(24):
        ug, ua = _used(t, dth_u, dv_u, truth, np.random.default_rng(100 + seed))
        r = calibrate_against_reference(t, dth, dv, ug, ua, mounting=MOUNT)
        errs.append(r.estimate - tv)
        sds.append(np.sqrt(np.diagonal(r.covariance)))
    errs, sds = np.array(errs), np.array(sds)
    free = sds[0] > 0
    ratio = np.sqrt(np.mean(errs[:, free] ** 2, axis=0)) / np.mean(sds[:, free], axis=0)
    # 24 seeds: the RMS/σ ratio of one parameter has ~15 % sampling spread
    assert 0.8 < np.median(ratio) < 1.2, ratio
    assert np.all((ratio > 0.5) & (ratio < 1.6)), ratio


def _reference_with_errors(t, dth, dv, e: ReferenceErrors):
    dt = np.r_[0.0, np.diff(t)][:, None]
    Sg = np.diag(np.broadcast_to(e.gyro_matrix, 3)) if np.ndim(e.gyro_matrix) < 2 \
        else np.asarray(e.gyro_matrix)
    Sa = np.diag(np.broadcast_to(e.accel_matrix, 3)) if np.ndim(e.accel_matrix) < 2 \
        else np.asarray(e.accel_matrix)
    return (dth @ (np.eye(3) + Sg).T + np.asarray(e.gyro_bias) * dt,
            dv @ (np.eye(3) + Sa).T + np.asarray(e.accel_bias) * dt)


def test_non_ideal_reference_matches_propagation(sim):
    t, dth, dv, dth_u, dv_u = sim
    truth = _truth()
    ug, ua = _used(t, dth_u, dv_u, truth, np.random.default_rng(9))
    Sg = np.diag([100e-6, -100e-6, 100e-6]) + np.array([[0, 50e-6, -30e-6],
                                                        [20e-6, 0, 40e-6],
                                                        [-60e-6, 10e-6, 0]])
    e = ReferenceErrors(gyro_bias=np.radians([0.01, -0.02, 0.5]) / 3600, gyro_matrix=Sg,
                        accel_bias=np.array([25e-6, -50e-6, 1e-4]) * 9.80665,
                        accel_matrix=np.array([100e-6, -50e-6, 80e-6]))
    r0 = calibrate_against_reference(t, dth, dv, ug, ua, mounting=MOUNT)
    dth_e, dv_e = _reference_with_errors(t, dth, dv, e)
    r1 = calibrate_against_reference(t, dth_e, dv_e, ug, ua, mounting=MOUNT)
    actual = r1.estimate - r0.estimate
    prop = reference_error_propagation(r0, e)
    pred = np.array([prop.delta[n] for n in r0.names])
    big = np.abs(actual) > 1e-3 * np.max(np.abs(actual[:12]))
    big[-6:-3] = False                                    # mounting given
    rel = np.abs(pred[big] - actual[big]) / np.abs(actual[big])
    assert np.all(rel < 0.1), dict(zip(np.array(r0.names)[big], rel))
    # the leading terms: dA_g = -A_g S_g, db_g = -A_g b_g
    Kg = r0.calibration.gyro.matrix
    assert np.allclose(actual[:9].reshape(3, 3), -Kg @ rot.mat_from_rph(*MOUNT).T @ Sg
                       @ rot.mat_from_rph(*MOUNT), rtol=0.1, atol=2e-6)


def test_reference_noise_sigma(sim):
    t, dth, dv, dth_u, dv_u = sim
    ug, ua = _used(t, dth_u, dv_u, _truth(), np.random.default_rng(10))
    r = calibrate_against_reference(t, dth, dv, ug, ua, mounting=MOUNT)
    arw = math.radians(0.002) / 60
    prop = reference_error_propagation(r, ReferenceErrors(gyro_noise=arw, accel_noise=1e-4))
    # the reference noise enters like the used-unit noise, scaled by the noise ratio
    for name in ("gyro.b_x", "gyro.K_zz"):
        assert prop.noise_sigma[name] == pytest.approx(r.sigma[name] * arw / ARW, rel=0.15)
    for name in ("accel.b_y", "accel.K_xx"):
        assert prop.noise_sigma[name] == pytest.approx(r.sigma[name] * 1e-4 / VRW, rel=0.15)


def test_unobservable_without_roll_and_pitch():
    # a car with flat turns only: rotation about z only (plus the Earth rate), gravity
    # always along body z -> gyro x/y columns and accel z column vs bias not determined
    segs = [Accelerate(speed=15, duration=10), Turn(angle=d(90), rate=d(10)),
            Turn(angle=d(-180), rate=d(12)), Accelerate(speed=5, duration=10),
            Turn(angle=d(270), rate=d(15))]
    t, dth, dv, dth_u, dv_u = _ideal(Profile(Start(d(50), d(30), 100.0, 0.0, 0.0), segs,
                                             vehicle="car"))
    ug, ua = _used(t, dth_u, dv_u, _truth(), np.random.default_rng(11))
    with pytest.raises(ObservabilityError) as exc:
        calibrate_against_reference(t, dth, dv, ug, ua, mounting=MOUNT)
    bad = exc.value.parameters
    assert any(p.startswith("accel.K_") and p.endswith("z") for p in bad), bad
    assert any(p.startswith("gyro.K_") for p in bad), bad
    assert "accel.K_zz" in str(exc.value)
