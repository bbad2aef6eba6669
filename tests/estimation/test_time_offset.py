"""GNSS-minus-IMU time offset by cross-correlation (strapdown.estimation.time_offset)."""
import math

import numpy as np
import pytest

from strapdown.estimation.time_offset import estimate_time_offset
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

D = math.radians
RATE = 100.0
SEGS = [Accelerate(speed=12.0, duration=6.0), Turn(angle=D(90), radius=40.0), Cruise(duration=5),
        Turn(angle=D(-120), radius=30.0), Accelerate(speed=6.0, duration=4.0),
        Turn(angle=D(150), radius=20.0), Accelerate(speed=14.0, duration=5.0),
        Turn(angle=D(-90), radius=50.0), Cruise(duration=5)]


def drive(segs, speed0=5.0, seed=1):
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, speed0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    g, a = ImuModel(TriadErrors(bias_turn_on=D(1.0) / 3600, white_noise=D(0.15) / 60),
                    TriadErrors(bias_turn_on=7e-3, white_noise=0.07 / 60), RATE).apply(
        t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
        inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(seed))
    return t, g, a, prof.trajectory(t[::10])


@pytest.fixture(scope="module")
def turns():
    return drive(SEGS)


@pytest.mark.parametrize("latency", [0.0, 0.2, 0.45])
def test_recovers_reception_tag_latency(turns, latency):
    t, g, a, truth = turns
    fixes = simulate_gnss(truth, {"rate": 5.0, "sigma_horizontal": 1.5, "sigma_velocity": 0.05,
                                  "latency": latency, "time_tag": "reception"},
                          np.random.default_rng(2))
    r = estimate_time_offset(t, g, a, fixes)
    assert r.usable, r.reason
    assert r.offset == pytest.approx(latency, abs=0.02)
    assert abs(r.offset - latency) < 4 * r.sigma and r.sigma < 0.02
    assert r.correlation > 0.9


def test_shifted_time_stamps_either_sign(turns):
    t, g, a, truth = turns
    fixes = simulate_gnss(truth, {"rate": 5.0, "sigma_horizontal": 1.5, "sigma_velocity": 0.05},
                          np.random.default_rng(3))
    for shift in (-0.3, 0.3):
        f = fixes.copy()
        f.index = f.index + shift             # tag = IMU time + shift
        r = estimate_time_offset(t, g, a, f)
        assert r.usable and r.offset == pytest.approx(shift, abs=0.02)


def test_one_hz_gnss_within_its_sigma(turns):
    t, g, a, truth = turns
    fixes = simulate_gnss(truth, {"rate": 1.0, "sigma_velocity": 0.05, "latency": 0.2,
                                  "time_tag": "reception"}, np.random.default_rng(2))
    r = estimate_time_offset(t, g, a, fixes)
    assert r.usable and abs(r.offset - 0.2) < 3 * r.sigma + 0.005


def test_straight_constant_speed_is_not_usable():
    t, g, a, truth = drive([Cruise(duration=60.0)], speed0=10.0)
    fixes = simulate_gnss(truth, {"rate": 5.0, "sigma_velocity": 0.05}, np.random.default_rng(4))
    r = estimate_time_offset(t, g, a, fixes)
    assert not r.usable and "uninformative" in r.reason


def test_standing_still_is_not_usable():
    t, g, a, truth = drive([Hold(duration=40.0)], speed0=0.0)
    fixes = simulate_gnss(truth, {"rate": 1.0}, np.random.default_rng(5))
    r = estimate_time_offset(t, g, a, fixes)
    assert not r.usable and "hardly moves" in r.reason and math.isnan(r.offset)
