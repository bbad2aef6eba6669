"""Lock-out recovery and the run verdict (strapdown.estimation.health), alone and in integrate."""
import math

import numpy as np
import pytest

from strapdown.estimation.health import (HealthConfig, HealthEvent, HealthMonitor,
                                         heading_error_from_increments, inflate_covariance,
                                         inflation_factor, reset_covariance)
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

D = math.radians
RATE = 100.0


# ----------------------------------------------------------------------------- recovery math
def test_inflation_factor_scalar_closed_form():
    # nis(lam) = nu^2 / (lam a + r) = m  ->  lam = (nu^2 / m - r) / a
    nu, a, r = np.array([12.0]), 4.0, 2.0
    lam = inflation_factor(nu, np.array([[a + r]]), np.array([[r]]))
    assert lam == pytest.approx((144.0 - r) / a, rel=1e-9)
    assert inflation_factor(np.array([0.5]), np.array([[a + r]]), np.array([[r]])) == 1.0


def test_inflation_factor_3d_reaches_the_target():
    rng = np.random.default_rng(1)
    A = rng.normal(size=(3, 3))
    A = A @ A.T
    R = np.diag([1.0, 2.0, 0.5])
    nu = np.array([30.0, -20.0, 10.0])
    lam = inflation_factor(nu, A + R, R)
    assert nu @ np.linalg.solve(lam * A + R, nu) == pytest.approx(3.0, rel=1e-6)
    # an innovation where H P H^T has no variance cannot be explained by inflating P
    assert inflation_factor(np.array([100.0, 0, 0]), np.diag([1.0, 5.0, 5.0]),
                            np.eye(3)) == math.inf


def test_inflate_and_reset_keep_the_covariance_psd():
    rng = np.random.default_rng(2)
    L = rng.normal(size=(15, 15))
    P = L @ L.T * 1e-3
    P0 = np.full(15, 1.0)
    inflate_covariance(P, 50.0, P0)
    assert np.linalg.eigvalsh(P).min() > -1e-12
    assert np.all(np.diagonal(P)[9:] >= 0.25 - 1e-12)
    reset_covariance(P, np.array([0, 1, 2]), np.array([4.0, 4.0, 9.0]))
    assert np.allclose(P[:3, 3:], 0) and np.allclose(np.diagonal(P)[:3], [4, 4, 9])
    assert np.linalg.eigvalsh(P).min() > -1e-12


@pytest.mark.parametrize("dpsi_deg", [-170.0, -20.0, 5.0, 90.0, 179.0])
def test_heading_error_from_increments(dpsi_deg):
    rng = np.random.default_rng(3)
    a = rng.normal(size=(15, 2)) * 2.0
    c, s = math.cos(D(dpsi_deg)), math.sin(D(dpsi_deg))
    b = np.column_stack([c * a[:, 0] - s * a[:, 1], s * a[:, 0] + c * a[:, 1]])
    b += rng.normal(size=b.shape) * 0.05
    dpsi, sigma, strength = heading_error_from_increments(b, a)
    assert abs(math.degrees(dpsi) - dpsi_deg) < 4 * math.degrees(sigma) + 1e-9
    assert math.degrees(sigma) < 1.0 and strength > 5.0


# ----------------------------------------------------------------------------- monitor
def test_monitor_inflates_waits_resets():
    mon = HealthMonitor(HealthConfig())
    assert not mon.observe("gnss_pos", False, 1.0) and not mon.observe("gnss_pos", False, 2.0)
    assert mon.observe("gnss_pos", False, 3.0)
    assert mon.action("gnss_pos", 3.0, lam=20.0) == "inflate"
    assert mon.action("gnss_pos", 3.0, lam=1e6) is None           # far off, not for long
    assert mon.observe("gnss_pos", False, 11.5)
    assert mon.action("gnss_pos", 11.5, lam=1e6) == "reset"        # persisted 10 s
    mon.record(HealthEvent(3.0, "gnss_pos", "inflate", "r", []))
    assert mon.action("gnss_pos", 20.0, lam=20.0) == "reset"       # inflation did not help
    # scattered outliers never trigger
    mon2 = HealthMonitor()
    hits = [mon2.observe("gnss_pos", k % 7 != 0, float(k)) for k in range(200)]
    assert not any(hits)
    # pseudo-measurements with GNSS in the run: never inflated
    assert HealthMonitor(absolute_aids=True).action("zupt", 5.0, 10.0) is None
    assert HealthMonitor(absolute_aids=False).action("zupt", 5.0, 10.0) == "inflate"


def test_reset_loop_is_failed():
    mon = HealthMonitor()
    for k in range(5):
        mon.record(HealthEvent(10.0 * k, "gnss_pos", "reset", "r", ["pos_n"]))
    import pandas as pd
    s = mon.summary(pd.DataFrame(columns=["t", "type", "accepted", "nis", "nu_1", "nu_2", "nu_3",
                                          "nnu_1", "nnu_2", "nnu_3"]), {})
    assert s["status"] == "failed" and "reset loop" in s["reasons"][0]


# ----------------------------------------------------------------------------- in integrate
@pytest.fixture(scope="module")
def car():
    segs = [Hold(duration=10.0), Accelerate(speed=12.0, duration=10.0), Cruise(duration=20.0),
            Turn(angle=D(90), radius=40.0), Cruise(duration=30.0), Turn(angle=D(-90), radius=40.0),
            Accelerate(speed=16.0, duration=8.0), Cruise(duration=40.0),
            Turn(angle=D(180), radius=50.0), Cruise(duration=40.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    imu = ImuModel(TriadErrors(bias_turn_on=D(1.0) / 3600, white_noise=D(0.15) / 60),
                   TriadErrors(bias_turn_on=1e-2, white_noise=0.07 / 60), RATE)
    g, a = imu.apply(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                     inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(5))
    truth = prof.trajectory(t[::10])
    gnss = simulate_gnss(truth, {"rate": 1.0, "sigma_horizontal": 1.5, "sigma_vertical": 3.0,
                                 "sigma_velocity": 0.05}, np.random.default_rng(6))
    return dict(prof=prof, imu=(t, g, a), gnss=gnss, pva=dict(prof.pva(t[0])))


CFG = IntegrationConfig(sigma_pos=3.0, sigma_vel=0.3, sigma_att=(D(0.5), D(0.5), D(3.0)),
                        sigma_gyro_bias=D(3.0) / 3600, sigma_accel_bias=2e-2,
                        arw=D(0.15) / 60, vrw=0.07 / 60)


def _horizontal_error(car, res):
    ep = res.epochs
    tr = car["prof"].trajectory(ep.index.to_numpy())
    dn = np.radians(ep["lat"].to_numpy() - tr["lat"].to_numpy()) * 6.37e6
    de = (np.radians(ep["lon"].to_numpy() - tr["lon"].to_numpy()) * 6.37e6
          * math.cos(D(45.0)))
    return ep.index.to_numpy(), np.hypot(dn, de)


@pytest.mark.parametrize("heading_error", [90.0, 180.0])
def test_large_heading_error_is_reset_from_the_velocity_increments(car, heading_error):
    pva = dict(car["pva"], heading=car["pva"]["heading"] + heading_error)
    res = integrate(car["imu"], car["gnss"], pva, CFG)
    ev = res.events
    assert (ev["action"] == "reset").any() and any("att_d" in s for s in ev["states"])
    t, e = _horizontal_error(car, res)
    sig = np.hypot(res.sigma["pos_n"], res.sigma["pos_e"]).to_numpy()
    t_reset = float(ev[ev["action"] == "reset"]["t"].iloc[0])
    late = t > t_reset + 30.0
    assert np.all(e[late] < 3.0 * sig[late] + 1.0)
    assert res.health["status"] != "failed"
    head = res.epochs["heading"].to_numpy()
    tr = car["prof"].trajectory(t)["heading"].to_numpy()
    dh = (head - tr + 180.0) % 360.0 - 180.0
    assert np.abs(dh[late]).max() < 2.0


def test_position_off_by_kilometres_is_reset(car):
    pva = dict(car["pva"], lat=car["pva"]["lat"] + 2000.0 / 111e3)
    res = integrate(car["imu"], car["gnss"], pva, CFG)
    reset = res.events[res.events["action"] == "reset"]
    assert len(reset) >= 1 and reset["aid"].iloc[0] == "gnss_pos"
    assert float(reset["t"].iloc[0]) <= 15.0               # after reset_persist (10 s)
    t, e = _horizontal_error(car, res)
    assert e[t > 40.0].max() < 5.0


def test_gnss_jump_of_5_s_is_not_followed(car):
    g = car["gnss"].copy()
    sel = (g.index >= 80.0) & (g.index < 85.0)
    g.loc[sel, "lat"] += 500.0 / 111e3
    res = integrate(car["imu"], g, car["pva"], CFG)
    rej = res.rejected[res.rejected["type"] == "gnss_pos"]
    assert set(np.round(rej["t"])) >= set(np.round(g.index[sel]))
    t, e = _horizontal_error(car, res)
    assert e.max() < 10.0 and not (res.events["action"] == "reset").any()


def test_unmodelled_bias_step_recovers_without_lock_out(car):
    """A 10 mg accelerometer bias step at 60 s that a constant-bias filter cannot follow:
    the plain gate locks out (most fixes rejected, hundreds of metres), recovery does not."""
    from dataclasses import replace
    t, g, a = car["imu"]
    a = a.copy()
    a[t > 60.0, 0] += 0.1 / RATE
    tight = replace(CFG, gyro_bias_instability=1e-12, accel_bias_instability=1e-12)
    off = integrate((t, g, a), car["gnss"], car["pva"],
                    replace(tight, health=HealthConfig(enabled=False)))
    on = integrate((t, g, a), car["gnss"], car["pva"], tight)
    assert len(off.rejected) / len(off.innovations) > 0.5 and off.health["status"] == "failed"
    assert len(on.rejected) / len(on.innovations) < 0.05 and on.health["status"] != "failed"
    _, e_on = _horizontal_error(car, on)
    _, e_off = _horizontal_error(car, off)
    assert e_on.max() < 10.0 and e_off.max() > 100.0
    assert len(on.events) >= 1 and float(on.events["t"].iloc[0]) < 80.0


def test_aided_run_without_any_absolute_update_is_failed():
    """GNSS given (absolute_aids) but no fix reached the gate -- every one lost before the
    filter: the run is free-inertial and must not pass as ok; without absolute aids an
    empty innovation record stays ok."""
    import pandas as pd
    cols = ["t", "type", "accepted", "nis", "nu_1", "nu_2", "nu_3", "nnu_1", "nnu_2", "nnu_3"]
    zupt = pd.DataFrame([[1.0, "zupt", True, 1.0, 0.1, 0.1, 0.1, 0.5, 0.5, 0.5]], columns=cols)
    s = HealthMonitor(absolute_aids=True).summary(zupt, {})
    assert s["status"] == "failed" and "no update of an absolute aid" in s["reasons"][0]
    assert HealthMonitor(absolute_aids=False).summary(zupt, {})["status"] == "ok"
    assert HealthMonitor(absolute_aids=False).summary(pd.DataFrame(columns=cols),
                                                      {})["status"] == "ok"
