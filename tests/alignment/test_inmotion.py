"""In-motion alignment from the GNSS track on a simulated car that never stops."""
import math

import numpy as np
import pytest

from strapdown.alignment.inmotion import (InMotionAlignmentError, InMotionConfig,
                                          inmotion_align)
from strapdown.estimation.integration import IntegrationConfig
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Start, Turn

D = math.radians
RATE = 100.0
GYRO = dict(bias_turn_on=D(1.0) / 3600, white_noise=D(0.15) / 60, random_walk=D(0.5) / 3600 / 30)
ACC = dict(bias_turn_on=7.5e-4 * 9.80665, white_noise=0.07 / 60, random_walk=5e-4 / 30)
LEV = [1.0, 0.3, -1.2]
GNSS = {"rate": 1.0, "sigma_horizontal": 1.5, "sigma_vertical": 3.0, "sigma_velocity": 0.05,
        "lever_arm": LEV}
ICFG = IntegrationConfig(sigma_gyro_bias=D(3.0) / 3600, sigma_accel_bias=2e-2,
                         arw=GYRO["white_noise"], vrw=ACC["white_noise"],
                         gyro_bias_instability=GYRO["random_walk"],
                         accel_bias_instability=ACC["random_walk"], lever_arm=LEV)
DRIVE = [Cruise(duration=15.0), Accelerate(speed=15.0, duration=8.0),
         Turn(angle=D(90), radius=80.0), Cruise(duration=15.0), Turn(angle=D(-90), radius=60.0),
         Accelerate(speed=10.0, duration=6.0), Turn(angle=D(120), radius=50.0),
         Cruise(duration=30.0)]


def simulate(segments, speed0, heading0, seed):
    # the car is already moving at t = 0 (no standstill anywhere)
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, speed0, heading0), segments, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    g, a = ImuModel(TriadErrors(**GYRO), TriadErrors(**ACC), RATE).apply(
        t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
        inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(seed))
    truth = prof.trajectory(t[::10])
    gnss = simulate_gnss(truth, GNSS, np.random.default_rng(100 + seed))
    return (t, g, a), gnss, truth


@pytest.mark.parametrize("level", ["accelerometers", "assume_level"])
def test_heading_converges_while_driving(level):
    # true heading 200 deg; nothing about it is given to the alignment (a 0-deg start guess
    # would be 160 deg off): it comes from the GNSS track
    imu, gnss, truth = simulate(DRIVE, 8.0, 200.0, 3)
    res = inmotion_align(imu, gnss, InMotionConfig(integration=ICFG, level=level), truth=truth)
    assert res.speed_align > 5.0
    c = res.convergence
    h0_err = (res.heading - D(200.0) + np.pi) % (2 * np.pi) - np.pi
    assert abs(h0_err) < 3 * res.info["track_sigma"] + D(0.5)      # track = heading
    assert np.degrees(c["sigma_heading"].iloc[0]) > 5.0              # handed over with large σ
    err, sig = c["heading_error"].to_numpy(), c["sigma_heading"].to_numpy()
    assert np.mean(np.abs(err) < 3 * sig) > 0.95
    after = c.index.to_numpy() > res.t_align + 30.0                 # after the first manoeuvres
    assert np.all(np.abs(np.degrees(err[after])) < 1.0)
    assert np.all(np.degrees(sig[after]) < 0.5)
    assert 0.0 < res.convergence_time < 30.0
    assert res.error_convergence_time < 30.0
    if level == "accelerometers":
        assert abs(res.roll) < 3 * res.sigma_level and abs(res.pitch) < 3 * res.sigma_level


def test_too_slow_drive_raises():
    imu, gnss, _ = simulate([Cruise(duration=20.0), Turn(angle=D(90), radius=10.0),
                             Cruise(duration=10.0)], 2.0, 30.0, 4)
    with pytest.raises(InMotionAlignmentError, match="never exceeds 5 m/s"):
        inmotion_align(imu, gnss, InMotionConfig(integration=ICFG))


def test_gnss_without_velocity_is_rejected():
    imu, gnss, _ = simulate([Cruise(duration=10.0)], 10.0, 0.0, 5)
    from strapdown.errors import InputError
    with pytest.raises(InputError):
        inmotion_align(imu, gnss.drop(columns=["VN", "VE", "VD"]))


def test_alignment_epoch_never_inside_a_turn():
    # the car turns hard from the start: the first epochs above 5 m/s are inside the turn
    segs = [Turn(angle=D(270), rate=D(20.0)), Cruise(duration=10.0), Turn(angle=D(90), radius=60.0),
            Cruise(duration=20.0)]
    imu, gnss, truth = simulate(segs, 8.0, 200.0, 6)
    res = inmotion_align(imu, gnss, InMotionConfig(integration=ICFG), truth=truth)
    tt = truth.index.to_numpy()
    w = (tt >= res.t_align - 2.0) & (tt <= res.t_align)
    assert np.ptp(np.unwrap(np.radians(truth["heading"].to_numpy()[w]))) < D(1.0)
    assert res.info["window"]["course_rate_max"] < D(3.0)
    r = truth.iloc[np.argmin(np.abs(tt - res.t_align))]
    assert abs(res.roll - D(r["roll"])) < 3 * res.sigma_level
    assert abs(res.pitch - D(r["pitch"])) < 3 * res.sigma_level


def test_never_straight_raises():
    imu, gnss, _ = simulate([Turn(angle=D(720), rate=D(10.0))], 8.0, 0.0, 7)
    with pytest.raises(InMotionAlignmentError, match="without turning"):
        inmotion_align(imu, gnss, InMotionConfig(integration=ICFG))


def test_gnss_track_from_positions_only():
    from strapdown.alignment.inmotion import gnss_track
    _, gnss, truth = simulate([Cruise(duration=20.0)], 10.0, 60.0, 8)
    tr = gnss_track(gnss.drop(columns=["VN", "VE", "VD", "sigma_vn", "sigma_ve", "sigma_vd"]))
    assert tr.source == "positions"
    mid = slice(3, -3)
    assert np.all(np.abs(tr.speed[mid] - 10.0) < 4 * tr.sigma_vel[mid] + 0.05)
    assert np.all(np.abs(np.degrees(tr.course[mid]) - 60.0) < 10.0)
