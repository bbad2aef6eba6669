"""Tests of strapdown.estimation.zupt: SHOE standstill detection on simulated IMU data."""
import math

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.estimation.zupt import detect_standstill, shoe_statistic, standstill_epochs
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Hold, Start, Turn

RATE = 100.0
ARW, VRW = math.radians(0.15) / 60, 0.07 / 60
SG, SA = ARW * math.sqrt(RATE), VRW * math.sqrt(RATE)


@pytest.fixture(scope="module")
def stop_and_go():
    segs = [Hold(duration=20.0), Accelerate(speed=10.0, duration=10.0),
            Turn(angle=math.radians(90), radius=50.0), Accelerate(speed=0.0, duration=8.0),
            Hold(duration=15.0), Accelerate(speed=5.0, duration=5.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    imu = ImuModel(TriadErrors(white_noise=ARW), TriadErrors(white_noise=VRW), RATE)
    g, a = imu.apply(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                     inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(0))
    return prof, t, g, a


def test_statistic_at_rest_is_chi2_over_w(stop_and_go):
    """White noise only: W T ~ chi2(6 W), so T has mean 6 and variance 12 / W."""
    _, t, g, a = stop_and_go
    rest = t < 19.0
    T = shoe_statistic(t[rest], g[rest], a[rest], 0.5, SG, SA)
    W = 50
    assert T[W:-W].mean() == pytest.approx(6.0, abs=0.3)
    assert T[::W].std() == pytest.approx(math.sqrt(12 / W), rel=0.3)


def test_detects_both_stops_and_nothing_in_motion(stop_and_go):
    prof, t, g, a = stop_and_go
    st = detect_standstill(t, g, a, sigma_gyro=SG, sigma_accel=SA)
    truth = prof.trajectory(t)
    speed = np.linalg.norm(truth[["VN", "VE", "VD"]].to_numpy(), axis=1)
    assert len(st) == 2
    # the first stop: 0..20 s; the second ends where the car pulls away again
    assert st["t_start"].iloc[0] == 0.0 and abs(st["t_end"].iloc[0] - 20.0) < 0.5
    t_stop = t[np.flatnonzero((speed[:-1] > 0) & (speed[1:] == 0))[-1] + 1]
    t_go = t[np.flatnonzero((speed[:-1] == 0) & (speed[1:] > 0))[-1]]
    assert abs(st["t_start"].iloc[1] - t_stop) < 0.5 and abs(st["t_end"].iloc[1] - t_go) < 0.5
    # every epoch handed to the ZUPT is a true standstill (margin = half the window)
    ep = standstill_epochs(st, 10.0, sigma_v=0.01, margin=0.25)
    k = np.searchsorted(t, ep.index.to_numpy())
    assert np.all(speed[np.clip(k, 0, len(t) - 1)] < 1e-9)
    assert (ep["sigma_v"] == 0.01).all() and len(ep) > 300


def test_bad_input():
    t = np.array([0.0, 0.01, 0.01, 0.03])
    with pytest.raises(InputError, match="increasing"):
        shoe_statistic(t, np.zeros((4, 3)), np.zeros((4, 3)), 0.02, 1e-3, 1e-3)
    with pytest.raises(ValueError, match="> 0"):
        shoe_statistic(np.arange(4.0), np.zeros((4, 3)), np.zeros((4, 3)), 1.0, 0.0, 1e-3)


def test_gnss_gate_removes_standstills_while_moving(stop_and_go):
    """A far too permissive detector (100x noise) fires while driving; the GNSS gate stops it."""
    from strapdown.motion.aiding import simulate_gnss
    prof, t, g, a = stop_and_go
    truth = prof.trajectory(t[::10])
    fixes = simulate_gnss(truth, {"rate": 1.0, "sigma_velocity": 0.05}, np.random.default_rng(1))
    loose = dict(sigma_gyro=100 * SG, sigma_accel=100 * SA)
    speed = np.hypot(truth["VN"], truth["VE"]).to_numpy()
    tt = truth.index.to_numpy()
    raw = standstill_epochs(detect_standstill(t, g, a, **loose), 10.0)
    assert np.interp(raw.index, tt, speed).max() > 3.0           # fires while moving
    # positions only: the differenced-position speed noise (2 m at 1 Hz) widens the gate, and
    # in the last seconds of the record the one-sided line fit is too noisy to gate
    for gn, vmax, t_end in ((fixes, 1.0, t[-1]),
                            (fixes.drop(columns=["VN", "VE", "VD", "sigma_vn", "sigma_ve",
                                                 "sigma_vd"]), 3.0, t[-1] - 5.0)):
        st = detect_standstill(t, g, a, **loose, gnss=gn, gnss_speed_threshold=0.5)
        ep = standstill_epochs(st, 10.0)
        te = ep.index.to_numpy()
        assert np.interp(te[te < t_end], tt, speed).max() < vmax
        # both true stops survive (the first 0..20 s, the second >= 10 s long)
        assert ((st["t_start"] < 1.0) & (st["t_end"] > 17.0)).any()
        assert ((st["t_end"] - st["t_start"]) > 8.0).sum() >= 2
    # with the right noise the gate changes nothing
    st0 = detect_standstill(t, g, a, sigma_gyro=SG, sigma_accel=SA)
    st1 = detect_standstill(t, g, a, sigma_gyro=SG, sigma_accel=SA, gnss=fixes)
    assert len(st0) == len(st1) == 2


DATA = __import__("pathlib").Path(__file__).resolve().parents[2].parent / "shared" / "data" \
    / "kingston-2008"


@pytest.mark.skipif(not (DATA / "f_w_IMSseconds_dt.mat").is_file(),
                    reason=f"Kingston 2008 data set not found at {DATA}")
def test_kingston_gate_no_zupt_while_moving():
    from strapdown.alignment.analytic import imu_increments
    from strapdown.io.kingston import read_kingston
    k = read_kingston(DATA)
    t, g, a = imu_increments(k.imu)
    sel = t < t[0] + 1500
    t, g, a = t[sel], g[sel], a[sel]
    fx = k.gnss[~k.gnss["stale"]]
    s = 3 * math.sqrt(10.0)
    st = detect_standstill(t, g, a, sigma_gyro=s * math.radians(1.0) / 60, sigma_accel=s * 0.5 / 60,
                           gnss=fx)
    ep = standstill_epochs(st, 10.0, margin=0.25)
    ref = k.reference
    v = np.interp(ep.index, ref.index, np.hypot(ref["VN"], ref["VE"]))
    assert len(ep) > 4000 and v.max() < 0.5
