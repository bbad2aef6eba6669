"""Stationarity of an alignment interval (:mod:`strapdown.alignment.stationarity`): a turning
base and a coning vibration are refused, a vibrating parked car (engine on) levels while real
motion is still refused, and the limits follow from the sensor class.

Truth: exact ideal increments of closed-form motions and of a segment profile with vibration;
sensor errors of known size added by :class:`strapdown.imu.ImuModel`.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.alignment.analytic import analytic_alignment
from strapdown.errors import InputError
from strapdown.imu import ImuModel
from strapdown.imu.triad import TriadErrors
from strapdown.motion.analytic import Coning, ConstantTurn

DEG_H = math.radians(1.0) / 3600
G0 = 9.80665
RATE = 100.0


def _ideal(motion, T=60.0, rate=100.0):
    t = np.arange(int(T * rate) + 1) / rate
    inc = motion.imu_increments(t).to_numpy()
    return t, inc[:, :3], inc[:, 3:]


def test_turning_base_is_rejected():
    t, g, a = _ideal(ConstantTurn.from_deg(45.0, 0.0, 0.0, 0.0, 0.5, 0.0))
    with pytest.raises(InputError, match="not stationary.*mean angular rate"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0)


def test_coning_vibration_is_rejected():
    # 0.5 deg half-angle at 2 Hz: the coning rectifies into a mean rate of ~100 deg/h
    t, g, a = _ideal(Coning.from_deg(0.5, 2.0, 45.0, 0.0), rate=200.0)
    with pytest.raises(InputError, match="not stationary.*mean angular rate"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0)
    # a small cone with the sensor noise given: angular vibration -> levels, no heading
    t, g, a = _ideal(Coning.from_deg(0.05, 2.0, 45.0, 0.0), rate=200.0)
    p = ImuModel.from_preset("stim300")
    r = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=p.gyro.white_noise,
                           vrw=p.accel.white_noise)
    assert r.stationarity.rate_vibration and "scatter" in r.stationarity.vibration[0]
    assert math.isnan(r.heading) and "angular vibration" in r.extra["heading_unknown"]
    assert r.method == "analytic-level" and r.sigma[2] == math.inf
    # gyrocompassing demanded: an error naming why
    with pytest.raises(InputError, match="heading cannot be computed.*vibration"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=p.gyro.white_noise,
                           vrw=p.accel.white_noise, level_only=False)


def _vibrating_car(T=60.0, seed=0, accel_bias=(0.0, 0.0, 0.0), moving=False):
    """A parked car with the engine on (25 Hz angular + linear vibration, per-sample rate
    scatter ~0.02 rad/s as measured) and a MEMS IMU (500 deg/h gyro biases); ``moving``:
    the car drives off half-way."""
    from strapdown.motion.profile import Profile
    from strapdown.motion.segments import Accelerate, Hold, Start, Vibration
    vib = Vibration(frequency=25.0, angular=(math.radians(0.012), math.radians(0.008),
                                             math.radians(0.006)),
                    linear=(0.8, 0.5, 1.0), angular_phase=(0.0, 1.0, 2.0))
    segs = [Hold(duration=T, vibration=vib)]
    if moving:
        segs = [Hold(duration=T / 2, vibration=vib), Accelerate(speed=5.0, duration=10.0),
                Accelerate(speed=0.0, duration=10.0), Hold(duration=T / 2 - 20.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 120.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE) + 1) / RATE
    inc = prof.imu_increments(t).to_numpy()
    m = ImuModel(TriadErrors(bias=np.array([500.0, -400.0, 450.0]) * DEG_H,
                             white_noise=math.radians(0.5) / 60),
                 TriadErrors(bias=np.asarray(accel_bias) * 1e-3 * G0, white_noise=0.1 / 60),
                 RATE)
    g, a = m.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(seed))
    return t, g, a


def test_vibrating_parked_car_levels_and_motion_is_still_refused():
    t, g, a = _vibrating_car()
    assert (g[1:] * RATE).std(axis=0)[0] > 0.02          # above the old absolute limit
    r = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True)
    assert r.stationarity.stationary and r.stationarity.rate_vibration
    assert abs(math.degrees(r.roll)) < 3 * math.degrees(r.sigma[0]) + 1e-4
    assert abs(math.degrees(r.pitch)) < 3 * math.degrees(r.sigma[1]) + 1e-4
    assert math.isnan(r.heading) and r.sigma[2] == math.inf
    # automatic fallback: the gyro class (500 deg/h) cannot gyrocompass
    r2 = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, gyro_bias=500 * DEG_H)
    assert math.isnan(r2.heading) and "cannot gyrocompass" in r2.extra["heading_unknown"]
    assert r2.roll == pytest.approx(r.roll, abs=1e-12)
    # an accelerometer bias gives its predicted levelling error
    t, g, a = _vibrating_car(accel_bias=(2.0, -1.5, 1.0), seed=1)
    ab = np.array([2.0, -1.5, 1.0]) * 1e-3 * G0
    r3 = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True,
                            accel_bias=ab)
    err = np.array([r3.roll, r3.pitch]) - r3.bias_error[:2]
    assert np.all(np.abs(err) < 3 * r3.sigma[:2] + 1e-6), (np.degrees(err), r3.sigma)
    assert math.degrees(abs(r3.bias_error[1])) > 0.1
    # real motion is refused even in level-only mode (block means drift)
    t, g, a = _vibrating_car(moving=True)
    with pytest.raises(InputError, match="not stationary.*specific force drifts"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True)


def test_stationarity_limits_from_the_sensor_class():
    from strapdown.alignment.stationarity import stationarity_limits
    p = ImuModel.from_preset("stim300")
    lim = stationarity_limits(float(p.gyro.white_noise[0]), float(p.accel.white_noise[0]),
                              5 * DEG_H, 1e-2, rate=100.0)
    assert lim.max_rate_scatter == pytest.approx(5 * p.gyro.white_noise[0] * 10.0)
    assert lim.gyro_bias == pytest.approx(2 * 7.292115e-5)     # 2 u > 2 x 5 deg/h
    assert lim.accel_bias == pytest.approx(0.05)
    assert stationarity_limits().max_rate_scatter == 0.02
    assert stationarity_limits(gyro_bias=500 * DEG_H).gyro_bias == pytest.approx(1000 * DEG_H)
    with pytest.raises(InputError, match="arw"):
        stationarity_limits(arw=-1.0)
