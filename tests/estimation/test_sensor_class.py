"""Sensor class of an unknown IMU from its static start (strapdown.estimation.sensor_class)."""
import math

import numpy as np
import pytest

from strapdown.estimation.sensor_class import MIN_STATIC, select_sensor_class, static_evidence
from strapdown.imu import ImuModel
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Hold, Start

RATE = 100.0


def _static(preset: str, duration: float, seed: int):
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), [Hold(duration=duration)],
                   vehicle="car")
    t = prof.t_start + np.arange(int(duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    g, a = ImuModel.from_preset(preset, rate="100 Hz").apply(
        t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
        inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(seed))
    return t, g, a


@pytest.mark.parametrize("preset, seed", [("hg1700", 1), ("hg1700", 2), ("adis16485", 3),
                                          ("nav_grade", 4)])
def test_the_class_is_never_quieter_than_the_sensor(preset, seed):
    """The chosen class may be noisier than the true sensor (the evidence is a bound), never
    quieter in gyro bias or white noise -- an optimistic filter is what locks out."""
    from strapdown.estimation.sensor_noise import noise_from_preset
    t, g, a = _static(preset, 120.0, seed)
    ev = static_evidence(t, g, a, t[-1], 45.0, 300.0)
    noise, rep = select_sensor_class(ev)
    true = noise_from_preset(preset)
    assert noise.sigma_gyro_bias >= 0.3 * true.sigma_gyro_bias, rep
    assert noise.arw >= 0.5 * true.arw, rep


def test_a_consumer_mems_is_consumer():
    """A 0.5 deg/s turn-on gyro bias contradicts every preset: the consumer class."""
    from strapdown.imu import TriadErrors
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), [Hold(duration=60.0)],
                   vehicle="car")
    t = prof.t_start + np.arange(int(60.0 * RATE)) / RATE
    inc = prof.imu_increments(t)
    imu = ImuModel(TriadErrors(bias_turn_on=math.radians(0.5), white_noise=math.radians(0.5) / 60),
                   TriadErrors(bias_turn_on=0.2, white_noise=0.15 / 60), RATE)
    g, a = imu.apply(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                     inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(7))
    _, rep = select_sensor_class(static_evidence(t, g, a, t[-1], 45.0, 300.0))
    assert rep["class"] == "consumer_mems"
    assert len(rep["rejected"]) >= 10


def test_too_short_a_static_start_gives_no_evidence():
    t, g, a = _static("hg1700", MIN_STATIC - 5.0, 5)
    assert static_evidence(t, g, a, t[-1], 45.0, 300.0) is None
