"""Automatic initialization (strapdown.alignment.auto) on simulated car drives with known truth."""
import math
from pathlib import Path

import numpy as np
import pytest

from strapdown.alignment.auto import AutoInitOptions, auto_initialize
from strapdown.errors import AlgorithmError
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

D = math.radians
RATE = 100.0
G0 = 9.80665
# tactical (HG1700-like) and consumer MEMS triads
TACT = (dict(bias_turn_on=D(0.5) / 3600, white_noise=D(0.05) / 60),
        dict(bias_turn_on=3e-4 * G0, white_noise=0.02 / 60))
MEMS = (dict(bias_turn_on=D(30.0) / 3600, white_noise=D(0.3) / 60),
        dict(bias_turn_on=5e-3 * G0, white_noise=0.1 / 60))
GNSS = {"rate": 1.0, "sigma_horizontal": 1.5, "sigma_vertical": 3.0, "sigma_velocity": 0.05}
HEAD0 = 200.0
DRIVE = [Accelerate(speed=12.0, duration=8.0), Cruise(duration=6.0),
         Turn(angle=D(90), radius=60.0), Cruise(duration=10.0), Turn(angle=D(-90), radius=40.0),
         Accelerate(speed=6.0, duration=5.0), Cruise(duration=10.0)]


def simulate(segments, speed0=0.0, grade=TACT, seed=1, gnss=GNSS):
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, speed0, HEAD0), segments, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    g, a = ImuModel(TriadErrors(**grade[0]), TriadErrors(**grade[1]), RATE).apply(
        t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
        inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(seed))
    truth = prof.trajectory(t)
    fixes = simulate_gnss(truth.iloc[::10], gnss, np.random.default_rng(100 + seed))
    return t, g, a, fixes, truth


def att_err(init, truth):
    r = truth.loc[truth.index[np.argmin(np.abs(truth.index - init.t_start))]]
    e = np.array([init.pva0["roll"] - r.roll, init.pva0["pitch"] - r.pitch,
                  (init.pva0["heading"] - r.heading + 180) % 360 - 180])
    return np.radians(e)


@pytest.fixture(scope="module")
def static_tactical():
    return simulate([Hold(duration=60.0)] + DRIVE, grade=TACT)


@pytest.fixture(scope="module")
def static_mems():
    return simulate([Hold(duration=20.0)] + DRIVE, grade=MEMS, seed=2)


def test_static_start_tactical_gyrocompasses(static_tactical):
    t, g, a, fixes, truth = static_tactical
    init = auto_initialize(t, g, a, fixes, arw=D(0.05) / 60, vrw=0.02 / 60,
                           gyro_bias=D(0.5) / 3600, accel_bias=3e-4 * G0)
    assert init.method == "static" and init.t_start == t[0]
    assert 55.0 < init.report["static"]["t1"] - t[0] <= 60.0
    e = att_err(init, truth)
    assert np.all(np.abs(e) < 3 * init.sigma_att)
    assert init.sigma_att[2] < D(10.0) and init.sigma_att[0] < D(0.05)
    assert init.pva0["VN"] == 0.0
    # position: mean of the static fixes, within 3 σ of the truth
    dn = (init.pva0["lat"] - truth.lat.iloc[0]) * D(1) * 6.37e6
    assert abs(dn) < 3 * init.sigma_pos[0]


def test_unknown_bias_does_not_gyrocompass(static_tactical):
    # the same data without a bias: a 10 deg/h sensor is assumed, the heading comes from motion
    t, g, a, fixes, truth = static_tactical
    init = auto_initialize(t, g, a, fixes)
    assert init.method == "static-level+motion-heading"
    assert not init.report["gyrocompass"]["usable"]
    assert abs(att_err(init, truth)[2]) < 3 * init.sigma_att[2]


def test_consumer_mems_heading_from_motion_not_in_a_turn(static_mems):
    t, g, a, fixes, truth = static_mems
    init = auto_initialize(t, g, a, fixes, arw=D(0.3) / 60, vrw=0.1 / 60,
                           gyro_bias=D(30.0) / 3600, accel_bias=5e-3 * G0)
    assert init.method == "static-level+motion-heading"
    e = att_err(init, truth)
    assert abs(e[2]) < D(3.0) and abs(e[2]) < 3 * init.sigma_att[2]
    assert np.all(np.abs(e[:2]) < 3 * init.sigma_att[:2])
    tm = init.report["motion"]["t"]
    # never inside a turn: the true heading is constant over the window before tm
    w = (truth.index >= tm - 2.0) & (truth.index <= tm)
    hd = np.unwrap(np.radians(truth.heading[w].to_numpy()))
    assert np.ptp(hd) < D(1.0)


def test_start_in_motion_and_filter_converges():
    t, g, a, fixes, truth = simulate([Cruise(duration=5.0)] + DRIVE, speed0=8.0, grade=MEMS,
                                     seed=3)
    init = auto_initialize(t, g, a, fixes, arw=D(0.3) / 60, vrw=0.1 / 60,
                           gyro_bias=D(30.0) / 3600, accel_bias=5e-3 * G0)
    assert init.method == "in-motion" and init.t_start > t[0]
    e = att_err(init, truth)
    assert np.all(np.abs(e) < 3 * init.sigma_att)
    k = np.searchsorted(t, init.t_start)
    cfg = IntegrationConfig(sigma_pos=tuple(init.sigma_pos), sigma_vel=tuple(init.sigma_vel),
                            sigma_att=tuple(init.sigma_att), arw=D(0.3) / 60, vrw=0.1 / 60,
                            sigma_gyro_bias=D(30.0) / 3600, sigma_accel_bias=5e-3 * G0)
    res = integrate((t[k:], g[k:], a[k:]), fixes[fixes.index > t[k]], init.pva0, cfg)
    ep = res.epochs
    tr = truth.loc[ep.index]
    herr = np.radians((ep.heading - tr.heading + 180) % 360 - 180).to_numpy()
    sig = res.sigma["att_d"].to_numpy()
    assert np.mean(np.abs(herr) < 3 * sig) > 0.95
    assert np.all(np.abs(herr[-10:]) < D(1.0))


def test_given_fields_are_kept(static_mems):
    t, g, a, fixes, _ = static_mems
    init = auto_initialize(t, g, a, fixes, given={"heading": HEAD0, "lat": 45.0})
    assert init.method == "static"
    assert init.pva0["heading"] == pytest.approx(HEAD0) and init.pva0["lat"] == 45.0
    full = dict(lat=45, lon=7, alt=300, VN=0, VE=0, VD=0, roll=0, pitch=0, heading=HEAD0)
    assert auto_initialize(t, g, a, fixes, given=full).method == "given"
    import json
    json.dumps(init.report)


def test_never_moves_and_cannot_gyrocompass():
    t, g, a, fixes, _ = simulate([Hold(duration=30.0)], grade=MEMS, seed=4)
    with pytest.raises(AlgorithmError, match="give the heading"):
        auto_initialize(t, g, a, fixes, gyro_bias=D(30.0) / 3600)


def test_options_are_validated():
    from strapdown.errors import InputError
    with pytest.raises(InputError, match="motion_speed"):
        AutoInitOptions(motion_speed=0.0)


DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "kingston-2008"


@pytest.mark.skipif(not (DATA / "f_w_IMSseconds_dt.mat").is_file(),
                    reason=f"Kingston 2008 data set not found at {DATA}")
def test_kingston_static_start_heading_from_motion():
    from strapdown.alignment.imu_input import imu_increments
    from strapdown.io.kingston import read_kingston
    k = read_kingston(DATA)
    t, g, a = imu_increments(k.imu)
    sel = t < t[0] + 700
    t, g, a = t[sel], g[sel], a[sel]
    fx = k.gnss[~k.gnss["stale"]]
    fx = fx[(fx.index >= t[0]) & (fx.index <= t[-1])][["lat", "lon", "alt", "sigma_n", "sigma_e",
                                                       "sigma_d", "VN", "VE", "VD"]]
    init = auto_initialize(t, g, a, fx, gyro_bias=D(1.0) / 3600, arw=D(0.125) / 60)
    r = k.reference.iloc[np.argmin(np.abs(k.reference.index - t[0]))]
    assert init.method == "static-level+motion-heading"     # Earth rate off by ~1.9 deg/h
    assert abs(init.pva0["roll"] - r.roll) < 0.1 and abs(init.pva0["pitch"] - r.pitch) < 0.1
    dh = (init.pva0["heading"] - r.heading + 180) % 360 - 180
    assert abs(math.radians(dh)) < 3 * init.sigma_att[2]


def test_sideways_imu_heading_from_velocity_matching():
    """An IMU yawed 90° in the vehicle (x to the right of travel, as a hand-held device may
    be): the GNSS track is 90° off its heading; the mounting-free velocity matching finds it
    and is preferred over the track when they disagree."""
    t, g, a, fixes, truth = simulate([Hold(duration=20.0)] + DRIVE, grade=MEMS, seed=4)
    # sensor axes in body: x_s = y_b, y_s = -x_b, z_s = z_b  ->  heading_s = heading_b + 90
    g_s = np.column_stack([g[:, 1], -g[:, 0], g[:, 2]])
    a_s = np.column_stack([a[:, 1], -a[:, 0], a[:, 2]])
    init = auto_initialize(t, g_s, a_s, fixes, arw=D(0.3) / 60, vrw=0.1 / 60,
                           gyro_bias=D(30.0) / 3600, accel_bias=5e-3 * G0)
    assert init.method == "static-level+velocity-matching-heading"
    assert abs(init.report["track_vs_velocity_matching_deg"] - 90.0) < 10.0
    err = (init.pva0["heading"] - (HEAD0 + 90.0) + 180.0) % 360.0 - 180.0
    assert abs(err) < 3.0 * math.degrees(init.sigma_att[2]) and abs(err) < 10.0


def test_forward_imu_keeps_the_track_heading(static_mems):
    """IMU along the direction of travel: track and velocity matching agree, the track
    (more precise at speed) is kept."""
    t, g, a, fixes, truth = static_mems
    init = auto_initialize(t, g, a, fixes, arw=D(0.3) / 60, vrw=0.1 / 60,
                           gyro_bias=D(30.0) / 3600, accel_bias=5e-3 * G0)
    assert init.method == "static-level+motion-heading"
    assert abs(init.report["track_vs_velocity_matching_deg"]) < 10.0
