"""Transfer alignment of a MEMS INS from a base INS on a simulated manoeuvring car."""
import math

import numpy as np
import pandas as pd
import pytest

from strapdown import rotation as rot
from strapdown.alignment.offset_imu import offset_imu_increments
from strapdown.alignment.transfer import transfer_align
from strapdown.alignment.transfer_config import UNKNOWN_MEMS_GRADE, TransferConfig, mems_grade
from strapdown.imu import ImuModel, TriadErrors
from strapdown.mechanization.navigator import navigate
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Roll, Start, Turn

D = math.radians
RATE = 100.0
# STIM300-class MEMS (turn-on gyro bias 5 deg/h, ARW 0.15 deg/sqrt(h); accel 0.75 mg)
GYRO = dict(bias_turn_on=D(5.0) / 3600, white_noise=D(0.15) / 60, random_walk=D(0.5) / 3600 / 30)
ACC = dict(bias_turn_on=7.5e-4 * 9.80665, white_noise=0.07 / 60, random_walk=5e-4 / 30)
MOUNT = np.radians([0.5, -1.0, 2.0])          # true MEMS mounting relative to the base axes
LEVER = np.array([1.5, -0.6, -0.4])           # true MEMS position in base axes [m]
SIG_MOUNT = D(3.0)
CFG = TransferConfig(lever_arm=LEVER + [0.2, -0.2, 0.1], sigma_lever_arm=0.3,
                     mounting=(0.0, 0.0, 0.0), sigma_mounting=SIG_MOUNT,
                     sigma_gyro_bias=D(10.0) / 3600, sigma_accel_bias=2e-2,
                     sigma_base_vel=0.01, sigma_base_pos=0.05,
                     arw=GYRO["white_noise"], vrw=ACC["white_noise"],
                     gyro_bias_instability=GYRO["random_walk"],
                     accel_bias_instability=ACC["random_walk"])
MANOEUVRE = [Cruise(duration=10.0), Turn(angle=D(90), radius=60.0),
             Accelerate(speed=18.0, duration=8.0), Turn(angle=D(-120), radius=50.0),
             Accelerate(speed=8.0, duration=8.0), Turn(angle=D(90), radius=40.0),
             Cruise(duration=10.0)]
STRAIGHT = [Cruise(duration=60.0)]


def simulate(segments, seed):
    """Base = the truth at the base point (plus small white velocity / attitude noise);
    MEMS = increments of the point LEVER, axes rotated by MOUNT, with sensor errors."""
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 10.0, 30.0), segments, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    tm = np.r_[t[0], 0.5 * (t[1:] + t[:-1])]
    gm, am = offset_imu_increments(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                                   inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), prof.w_ib_b(t),
                                   prof.w_ib_b(tm), LEVER, MOUNT)
    rng = np.random.default_rng(seed)
    g, a = ImuModel(TriadErrors(**GYRO), TriadErrors(**ACC), RATE).apply(t, gm, am, rng=rng)
    base = prof.trajectory(t)
    base[["VN", "VE", "VD"]] += 0.005 * rng.standard_normal((len(t), 3))
    q = base[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    dq = rot.quat_from_rotvec(D(0.003) * rng.standard_normal((len(t), 3)))
    base[["q_w", "q_x", "q_y", "q_z"]] = rot.quat_mult(dq, q)
    return prof, (t, g, a), base


def mems_attitude_error(prof, res):
    """phi (n, 3) of the MEMS attitude against the truth C_nm = C_nb C_bm."""
    ep = res.epochs
    tr = prof.trajectory(ep.index.to_numpy())
    c_nm = rot.mat_from_quat(tr[["q_w", "q_x", "q_y", "q_z"]].to_numpy()) @ rot.mat_from_rph(*MOUNT)
    qe = ep[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    dq = rot.quat_mult(qe, rot.quat_conj(rot.quat_from_mat(c_nm)))
    return -rot.rotvec_from_quat(rot.quat_normalize(dq))


@pytest.fixture(scope="module")
def manoeuvre():
    prof, imu, base = simulate(MANOEUVRE, 1)
    return prof, transfer_align(imu, base, CFG)


def test_offset_increments_reduce_to_rotation_without_lever_arm():
    w = np.array([[0.0, 0.0, 0.1]] * 3)
    dth, dv = offset_imu_increments(np.arange(3.0), w, np.ones((3, 3)), w, w, np.zeros(3),
                                    (0.0, 0.0, D(90)))
    # yaw +90 deg: MEMS x = base y; a base vector (1, 1, 1) is (1, -1, 1) in MEMS axes
    assert np.allclose(dv[1], [1.0, -1.0, 1.0])
    # centripetal term at a lever arm: w x (w x l) = -0.01 * l for w = 0.1 z, l along x
    _, dv2 = offset_imu_increments(np.arange(3.0), w, np.zeros((3, 3)), w, w, [2.0, 0, 0])
    assert np.allclose(dv2[1], [-0.02, 0.0, 0.0])


def test_mounting_and_attitude_recovered_after_manoeuvre(manoeuvre):
    prof, res = manoeuvre
    err_mount = res.mounting - MOUNT
    assert np.all(np.abs(err_mount) < 3 * res.sigma_mounting), (np.degrees(err_mount),
                                                                np.degrees(res.sigma_mounting))
    # the mounting is really estimated: σ well below the initial 3 deg on all axes
    assert np.all(res.sigma_mounting < 0.05 * SIG_MOUNT), np.degrees(res.sigma_mounting)
    assert np.degrees(res.sigma_mounting[2]) < 0.1
    # the MEMS attitude error after the manoeuvre within its predicted 3σ, and small
    phi = mems_attitude_error(prof, res)
    sig = res.epochs[["sigma_att_n", "sigma_att_e", "sigma_att_d"]].to_numpy()
    late = res.epochs.index.to_numpy() > 40.0
    assert np.all(np.abs(phi[-1]) < 3 * sig[-1]), (np.degrees(phi[-1]), np.degrees(sig[-1]))
    assert np.mean(np.abs(phi[late]) < 3 * sig[late]) > 0.95
    assert np.all(np.degrees(sig[-1]) < 0.1)
    # before the first turn the heading is not yet known (σ still about the initial value)
    early = res.epochs.index.to_numpy() < 9.0
    assert np.all(sig[early, 2] > 0.8 * SIG_MOUNT)
    # lever arm: horizontal components recovered (the vertical one needs roll/pitch motion)
    assert np.all(np.abs(res.lever_arm - LEVER) < 3 * res.sigma_lever_arm)
    assert np.all(res.sigma_lever_arm[:2] < 0.05)
    assert res.info["rejected"] == 0


def test_yaw_mounting_unobservable_without_manoeuvre():
    prof, imu, base = simulate(STRAIGHT, 2)
    res = transfer_align(imu, base, CFG)
    # tilt mounting is observed through f_n x phi (gravity), the yaw mounting is not
    assert np.all(res.sigma_mounting[:2] < 0.1 * SIG_MOUNT)
    assert res.sigma_mounting[2] > 0.8 * SIG_MOUNT, np.degrees(res.sigma_mounting)
    assert np.all(np.abs(res.mounting - MOUNT) < 3 * res.sigma_mounting)


def test_attitude_matching(manoeuvre):
    """Velocity + attitude matching: consistent too, and at least as accurate in yaw."""
    prof, res_v = manoeuvre
    _, imu, base = simulate(MANOEUVRE, 1)
    cfg = TransferConfig(**{**CFG.__dict__, "match": ("position", "velocity", "attitude"),
                            "sigma_base_att": D(0.01)})
    res = transfer_align(imu, base, cfg)
    assert np.all(np.abs(res.mounting - MOUNT) < 3 * res.sigma_mounting)
    assert res.sigma_mounting[2] <= 1.05 * res_v.sigma_mounting[2]


def test_bad_match_option():
    with pytest.raises(ValueError):
        TransferConfig(match=("heading",))
    with pytest.raises(ValueError):
        TransferConfig(match=())
    assert TransferConfig(match="attitude").match == ("attitude",)


# ----------------------------------------------------------------------------- MEMS grade
DEG_H = D(1.0) / 3600


def test_mems_grade_from_presets():
    g = mems_grade("stim300")
    assert g["arw"] == pytest.approx(D(0.15) / 60)
    # sqrt(turn-on^2 + (10 B)^2): 0.75 mg turn-on, B = 0.05 mg -> 0.901 mg; gyro 10 x 0.5 deg/h
    assert g["sigma_accel_bias"] == pytest.approx(math.hypot(0.75, 0.5) * 9.80665e-3)
    assert g["sigma_gyro_bias"] == pytest.approx(5.0 * DEG_H)
    assert g["gyro_bias_instability"] == pytest.approx(0.5 * DEG_H / 30)
    from strapdown.imu import preset_names
    for name in preset_names():
        v = mems_grade(name)
        assert all(math.isfinite(x) and x > 0 for x in v.values()), name
    # the default grade is the pessimistic one of an unknown MEMS
    assert TransferConfig().sigma_gyro_bias == UNKNOWN_MEMS_GRADE["sigma_gyro_bias"]
    assert UNKNOWN_MEMS_GRADE["sigma_gyro_bias"] >= 500 * DEG_H


# ----------------------------------------------------------------------------- rolling car
R_MOUNT = np.radians([0.8, -1.2, 2.5])
R_LEVER = np.array([1.2, -0.5, -0.3])
R_GB = np.array([500.0, -500.0, 500.0]) * DEG_H        # MEMS gyro biases
R_AB = np.array([5.0, -4.0, 6.0]) * 9.80665e-3          # MEMS accelerometer biases
ROLLING = [Cruise(duration=5.0), Roll(angle=D(30), transition=3.0, doublet=True),
           Turn(angle=D(90), radius=40.0), Roll(angle=D(-30), transition=3.0, doublet=True),
           Accelerate(speed=15.0, duration=6.0), Turn(angle=D(-120), radius=50.0),
           Roll(angle=D(30), transition=2.0, hold=2.0, doublet=True),
           Accelerate(speed=8.0, duration=6.0), Turn(angle=D(90), radius=30.0),
           Roll(angle=D(-30), transition=2.0, doublet=True), Cruise(duration=5.0)]


def simulate_rolling(seed=0):
    """A car rolling +-30 deg and turning for 91 s. Base: a navigation-grade IMU
    (preset ``nav_grade``) navigated from the true start (its errors are real, correlated
    INS errors); MEMS at ``R_LEVER`` with mounting ``R_MOUNT``: 500 deg/h gyro and 4-6 mg
    accelerometer biases, ARW 0.5 deg/sqrt(h), VRW 0.1 m/s/sqrt(h)."""
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 10.0, 30.0), ROLLING, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    g0 = inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()
    a0 = inc[["dv_x", "dv_y", "dv_z"]].to_numpy()
    tm = np.r_[t[0], 0.5 * (t[1:] + t[:-1])]
    gm, am = offset_imu_increments(t, g0, a0, prof.w_ib_b(t), prof.w_ib_b(tm), R_LEVER, R_MOUNT)
    rng = np.random.default_rng(seed)
    mems = ImuModel(TriadErrors(bias=R_GB, white_noise=D(0.5) / 60),
                    TriadErrors(bias=R_AB, white_noise=0.1 / 60), RATE)
    g, a = mems.apply(t, gm, am, rng=rng)
    gb, ab = ImuModel.from_preset("nav_grade", rate=RATE).apply(t, g0, a0, rng=rng)
    tr0 = prof.trajectory(t[:1]).iloc[0]
    pva = [float(tr0[c]) for c in ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch",
                                   "heading")]
    frame = pd.DataFrame(np.hstack([gb, ab]), index=pd.Index(t, name="t"),
                         columns=["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"])
    base = navigate(frame, pva)
    base = base[~base.index.duplicated(keep="last")]
    return prof, (t, g, a), base


@pytest.fixture(scope="module")
def rolling():
    return simulate_rolling()


def test_rolling_mems_default_grade(rolling):
    """500 deg/h MEMS gyros: the default (pessimistic) grade accepts every update."""
    _, imu, base = rolling
    res = transfer_align(imu, base, TransferConfig(lever_arm=R_LEVER + [0.2, -0.2, 0.1]))
    assert np.all(np.abs(res.mounting - R_MOUNT) < 3 * res.sigma_mounting)
    assert res.info["rejected"] == 0 and not res.info["degraded"] and res.events.empty
    rep = res.info["report"]
    assert rep["updates"] == 2 * res.info["epochs"] and rep["max_nis"] < 30
    # the old optimistic grade (5 deg/h) locks the filter out without the health monitor
    cfg = TransferConfig(lever_arm=R_LEVER + [0.2, -0.2, 0.1], sigma_gyro_bias=5 * DEG_H,
                         arw=D(0.15) / 60, vrw=0.07 / 60, recovery=False)
    bad = transfer_align(imu, base, cfg)
    assert bad.info["report"]["rejected_fraction"] > 0.5 and bad.info["degraded"]
    assert "rejected" in bad.info["warnings"][0]
    # with the health monitor it keeps running, but the 500 deg/h bias ends ~100 prior
    # sigma from its prior: the result is flagged inconsistent (the mounting is degrees off)
    bad = transfer_align(imu, base, TransferConfig(**{**cfg.__dict__, "recovery": True}))
    assert not bad.events.empty and bad.info["degraded"]
    assert any("gyro bias estimate" in w and "prior sigma" in w for w in bad.info["warnings"])
    assert bad.info["report"]["prior_ratio_max"]["gyro bias"] > 50
    assert res.info["report"]["prior_ratio_max"]["gyro bias"] < 2


def test_glitch_recovered_and_reported(rolling):
    """A 5 s glitch of the reference (3 m/s, 5 m): rejected, lock-out detected, inflation
    then re-initialisation from the reference; afterwards the filter recovers."""
    _, imu, base = rolling
    b = base.copy()
    m = (b.index >= 40.0) & (b.index < 45.0)
    b.loc[m, "VN"] += 3.0
    b.loc[m, "lat"] += math.degrees(5.0 / 6.37e6)
    res = transfer_align(imu, b, TransferConfig(lever_arm=R_LEVER + [0.2, -0.2, 0.1]))
    ev = res.events
    assert len(ev) >= 2 and set(ev["action"]) >= {"inflate", "reinit"}
    assert ev["t"].between(40.0, 47.0).all()
    assert "velocity (changed by" in ev[ev["action"] == "reinit"]["reset"].iloc[0]
    assert np.all(np.abs(res.mounting - R_MOUNT) < 3 * res.sigma_mounting)
    assert not res.info["degraded"]
    late = res.innovations[res.innovations["t"] > 50.0]
    assert late["accepted"].all()
