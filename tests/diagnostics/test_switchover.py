"""Navigation with a redundant gyro block: switch-over after a gyro fault.

Scenario (numbers from this test, seed 1): aircraft, 45 N 7 E, 1000 m, 100 m/s,
cruise and two 90 deg turns at 3 deg/s; 600 s of exact increments at 100 Hz
(:class:`~strapdown.motion.profile.Profile`); gyro and accelerometer blocks
``cone6`` with HG1700-like white noise per sensor, ARW 0.125 deg/sqrt(h)
(σ = 3.64e-6 rad per increment) and VRW 0.0198 m/s/sqrt(h) (σ = 3.3e-5 m/s);
parity detector pfa = 1e-6, window 10. Fault: bias step of 0.01 rad/s
(~2060 deg/h, 1e-4 rad per increment) on gyro 1 (0-based) at t = 300 s.

Horizontal position error at 600 s (free inertial):

- fault-free: 382 m;
- fault with switch-over (alarm and isolation at 300.00 s, exclusion at
  300.05 s): 399 m (+4 %);
- fault without switch-over (all six sensors in the least squares, the
  triad drift is ``(H^T H)^{-1} h_j b = h_j b / 2`` for cone6): 136 km.

A 100 deg/h bias (4.85e-6 rad per increment, 1.3 σ) is found by the χ² energy
test only after ~59 s (window 10): 4.3 km with switch-over, 6.6 km without;
see the report of issue 8 -- detection delay, not the reconfiguration,
dominates then.
"""
from __future__ import annotations

import numpy as np
import pytest

from strapdown.analysis.metrics import trajectory_errors
from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.faults import Fault, inject
from strapdown.diagnostics.parity import ParityDetector
from strapdown.diagnostics.switchover import (healthy_triads, navigate_redundant,
                                              exclusion_events)
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Cruise, Start, Turn

RATE = 100.0
T_FAULT = 300.0
BIAS = 0.01 / RATE  # rad per increment (0.01 rad/s)
SIG_G = np.radians(0.125) / 60 * np.sqrt(1 / RATE)
SIG_A = 0.0198 / 60 * np.sqrt(1 / RATE)


def _horizontal(err):
    return np.hypot(err["north"].to_numpy(), err["east"].to_numpy())


@pytest.fixture(scope="module")
def scenario():
    d = np.radians
    prof = Profile(Start.from_deg(45.0, 7.0, 1000.0, 100.0, 30.0),
                   [Cruise(duration=120.0), Turn(angle=d(90), rate=d(3)), Cruise(duration=200),
                    Turn(angle=d(-90), rate=d(3)), Cruise(duration=300)], vehicle="aircraft")
    t = prof.t_start + np.arange(int(600 * RATE) + 1) / RATE
    inc = prof.imu_increments(t)
    truth = prof.trajectory(t)
    bg, ba = RedundantBlock.from_preset("cone6"), RedundantBlock.from_preset("cone6")
    rng = np.random.default_rng(1)
    gm = bg.simulate(inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(), SIG_G, rng)
    am = ba.simulate(inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), SIG_A, rng)
    gmf = inject(t, gm, [Fault("bias", 1, T_FAULT, BIAS)], rng)
    dets = (ParityDetector(bg, SIG_G, pfa=1e-6, window=10),
            ParityDetector(ba, SIG_A, pfa=1e-6, window=10))
    pva = prof.pva()
    # a 100 deg/h bias (1.3 sigma per increment) on the same gyro, for the bias-GLR test
    gm_small = inject(t, gm, [Fault("bias", 1, T_FAULT, np.radians(100 / 3600) / RATE)], rng)
    clean = navigate_redundant(t, gm, am, bg, ba, pva, *dets)
    switched = navigate_redundant(t, gmf, am, bg, ba, pva, *dets)
    stuck = navigate_redundant(t, gmf, am, bg, ba, pva, *dets, switchover=False)
    return dict(t=t, truth=truth, clean=clean, switched=switched, stuck=stuck, bg=bg, gm=gm,
                inc=inc, am=am, ba=ba, pva=pva, gm_small=gm_small)


def test_switchover_keeps_fault_free_accuracy(scenario):
    e0 = _horizontal(trajectory_errors(scenario["clean"].trajectory, scenario["truth"]))
    e1 = _horizontal(trajectory_errors(scenario["switched"].trajectory, scenario["truth"]))
    assert e0[-1] > 50.0  # the noise matters, so the 10 % comparison is not trivial
    assert abs(e1[-1] - e0[-1]) <= 0.10 * e0[-1]
    assert e1.max() <= 1.10 * e0.max()


def test_without_switchover_the_fault_propagates(scenario):
    e0 = _horizontal(trajectory_errors(scenario["clean"].trajectory, scenario["truth"]))
    e2 = _horizontal(trajectory_errors(scenario["stuck"].trajectory, scenario["truth"]))
    t = scenario["clean"].trajectory.index.to_numpy()
    before = t <= T_FAULT
    # identical until the fault, then the drift h_j b / 2 of the triad takes over
    assert np.allclose(e2[before], e0[before], rtol=0, atol=1e-6)
    assert e2[-1] > 100 * e0[-1]
    # the triad error is exactly the propagated fault (H^T H)^-1 h_j b
    bg = scenario["bg"]
    expect = np.linalg.solve(bg.H.T @ bg.H, bg.H[1]) * BIAS
    k = np.searchsorted(scenario["t"], 400.0)
    d = scenario["stuck"].triad_gyro[k] - scenario["clean"].triad_gyro[k]
    assert np.allclose(d, expect, rtol=1e-9, atol=1e-15)
    assert scenario["stuck"].healthy_gyro.all()


def test_exclusion_recorded_at_fault_time_and_sensor(scenario):
    ex = scenario["switched"].exclusions
    g = ex[ex.block == "gyro"]
    excluded = g[g.event == "excluded"]
    assert list(excluded.sensor) == [1]
    assert T_FAULT <= excluded.t.iloc[0] <= T_FAULT + 0.2
    alarm = g[g.event == "alarm"]
    assert T_FAULT <= alarm.t.iloc[0] <= T_FAULT + 0.05 and alarm.sensor.iloc[0] == 1
    assert not (ex.block == "accel").any()
    hg = scenario["switched"].healthy_gyro
    k = np.searchsorted(scenario["t"], excluded.t.iloc[0])
    assert hg[:k].all() and not hg[k:, 1].any() and hg[k:, [0, 2, 3, 4, 5]].all()
    assert scenario["switched"].healthy_accel.all()
    assert scenario["clean"].exclusions.empty


def test_least_squares_of_increments_is_exact():
    blk = RedundantBlock.from_preset("cone6")
    x = np.random.default_rng(3).normal(size=(50, 3))
    healthy = np.ones((50, 6), dtype=bool)
    healthy[20:, 2] = False
    healthy[35:, 4] = False
    m = blk.simulate(x, 1.0, np.random.default_rng(0)) * 0 + x @ blk.H.T
    m[20:, 2] += 1e3  # excluded sensors may carry anything
    assert np.allclose(healthy_triads(blk, m, healthy), x, rtol=0, atol=1e-12)
    few = np.zeros((50, 6), dtype=bool)
    few[:, :2] = True
    assert np.isnan(healthy_triads(blk, m, few)).all()


def test_exclusion_events_from_masks():
    t = np.arange(5.0)
    h = np.ones((5, 4), dtype=bool)
    h[2:, 3] = False
    ev = exclusion_events(t, h, "gyro")
    assert ev == [{"t": 2.0, "block": "gyro", "sensor": 3, "event": "excluded"}]


def test_shape_mismatch_is_an_error(scenario):
    bg = scenario["bg"]
    t = scenario["t"][:10]
    with pytest.raises(ValueError, match="6-sensor"):
        navigate_redundant(t, np.zeros((10, 5)), np.zeros((10, 6)), bg, bg,
                           scenario["clean"].trajectory.iloc[0])


def test_small_bias_needs_the_bias_glr(scenario):
    """100 deg/h on one gyro (1.3 sigma per increment): the energy test (window 10) alarms
    ~59 s late (4.3 km at 600 s, measured); the bias GLR (test="both", window 100) alarms at
    300.8 s, excludes at 301.3 s and stays within 10 % of the fault-free error (411 m vs 382 m)."""
    s = scenario
    dets = (ParityDetector(s["bg"], SIG_G, pfa=1e-6, window=100, test="both"),
            ParityDetector(s["ba"], SIG_A, pfa=1e-6, window=100, test="both"))
    clean = navigate_redundant(s["t"], s["gm"], s["am"], s["bg"], s["ba"], s["pva"], *dets)
    res = navigate_redundant(s["t"], s["gm_small"], s["am"], s["bg"], s["ba"], s["pva"], *dets)
    ex = res.exclusions[res.exclusions["event"] == "excluded"]
    assert len(ex) == 1 and ex["sensor"].iloc[0] == 1 and ex["block"].iloc[0] == "gyro"
    assert T_FAULT < ex["t"].iloc[0] < T_FAULT + 3.0

    def h_end(r):
        tr = r.trajectory
        e = trajectory_errors(tr, s["truth"].reindex(tr.index, method="nearest"))
        return float(np.hypot(e["north"].iloc[-1], e["east"].iloc[-1]))
    assert h_end(res) < 1.1 * h_end(clean)
