"""Tests of the segment profiles: kinematics against the segment specifications,
smoothness at joins, finite-difference consistency, an independent ODE solution of the
position, IMU increments against independent quadrature and the ECEF-form equations,
the zero test through the navigator, TOML and error messages."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scipy import integrate
from scipy.spatial.transform import Rotation

from strapdown import earth, rotation
from strapdown.analysis.metrics import error_summary, trajectory_errors
from strapdown.config import ConfigError
from strapdown.config.units import G0
from strapdown.errors import InputError
from strapdown.mechanization.navigator import NavigatorConfig, navigate
from strapdown.motion import _profile_kernels as pk
from strapdown.motion import profile_model as PM
from strapdown.motion.analytic_motion import AnalyticMotion
from strapdown.motion.columns import INCREMENT_COLUMNS, RATE_COLUMNS, TRAJECTORY_COLUMNS
from strapdown.motion.profile import Profile, load_profile
from strapdown.motion.segments import (Accelerate, Climb, ConingVibration, Cruise, Descend, Hold,
                                       Pitch, Roll, ScullingVibration, Start, Turn, Vibration,
                                       Waypoints)

D = math.radians
START = Start.from_deg(45.0, 7.0, 300.0, 0.0, 90.0)


def seg_row(prof, i):
    return prof.segment_times.loc[i]


def kin(prof, t):
    return prof.kinematics(np.atleast_1d(np.asarray(t, dtype=float)))


@pytest.fixture(scope="module")
def flight():
    """Five minutes with a take-off run, climb, turns (rate and radius), roll doublet,
    pitch manoeuvre, descent and sculling: the fast zero-test profile."""
    segs = [Hold(duration=10.0), Accelerate(speed=80.0, duration=30.0),
            Climb(altitude=800.0, vertical_speed=10.0),
            Turn(angle=D(90.0), radius=3000.0),
            Roll(angle=D(30.0), hold=2.0, doublet=True, transition=3.0),
            Pitch(angle=D(5.0), hold=2.0, transition=3.0),
            Descend(delta_altitude=200.0, flight_path_angle=D(3.0)),
            Turn(angle=D(-120.0), rate=D(2.0), transition=3.0),
            Cruise(duration=10.0)]
    prof = Profile(START, segs)
    assert prof.duration == pytest.approx(300.0, abs=40.0)
    return prof


# --------------------------------------------------------------------------------------
# segment kinematics as specified
# --------------------------------------------------------------------------------------
def test_hold_accelerate_cruise():
    prof = Profile(START, [Hold(duration=5.0), Accelerate(speed=20.0, duration=8.0),
                           Cruise(distance=400.0), Accelerate(delta_speed=-20.0, acceleration=2.0),
                           Hold(duration=3.0)], vehicle="car")
    st = prof.segment_times
    assert list(st["type"]) == ["hold", "accelerate", "cruise", "accelerate", "hold"]
    assert st.loc[2, "t_end"] - st.loc[2, "t_start"] == pytest.approx(20.0, rel=1e-14)
    assert st.loc[3, "t_end"] - st.loc[3, "t_start"] == pytest.approx(10.0, rel=1e-14)
    hold = kin(prof, np.linspace(0.0, 5.0, 11))
    np.testing.assert_array_equal(hold[["VN", "VE", "VD", "AN", "AE", "AD"]].to_numpy(), 0.0)
    np.testing.assert_array_equal(hold[["w_nb_x", "w_nb_y", "w_nb_z"]].to_numpy(), 0.0)
    k = kin(prof, [13.0, 23.0, 43.0, 45.0])
    np.testing.assert_allclose(k["speed"], [20.0, 20.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(k["VE"], [20.0, 20.0, 0.0, 0.0], atol=1e-12)   # heading east
    # quintic ramp: mean acceleration 20/8, peak 1.875 x mean at the middle
    assert kin(prof, 9.0)["AE"].iloc[0] == pytest.approx(1.875 * 20.0 / 8.0, rel=1e-13)
    # the cruise covers 400 m east: longitude change times the parallel's radius
    lon = kin(prof, [st.loc[2, "t_start"], st.loc[2, "t_end"]])["lon"].to_numpy()
    _, r_n = earth.radii_of_curvature(START.lat)
    assert (lon[1] - lon[0]) * (r_n + 300.0) * math.cos(START.lat) == pytest.approx(400.0,
                                                                                  rel=1e-12)
    # the stationary vehicle ends where the distance says: 20/2*8 + 400 + 20/2*10
    total = (kin(prof, prof.t_end)["lon"].iloc[0] - START.lon) * (r_n + 300.0) * math.cos(
        START.lat)
    assert total == pytest.approx(80.0 + 400.0 + 100.0, rel=1e-12)


@pytest.mark.parametrize("vehicle", ["aircraft", "car"])
def test_turn_by_radius(vehicle):
    u, radius, angle = 60.0, 1500.0, D(-135.0)
    prof = Profile(Start(START.lat, START.lon, 500.0, u, 0.3), [Turn(angle=angle, radius=radius,
                                                                    transition=4.0)],
                   vehicle=vehicle)
    k = kin(prof, [0.0, prof.t_end / 2, prof.t_end])
    assert k["yaw"].iloc[2] - k["yaw"].iloc[0] == pytest.approx(angle, rel=1e-13)
    r = u / radius
    assert k["turn_rate"].iloc[1] == pytest.approx(-r, rel=1e-14)
    assert prof.duration == pytest.approx(abs(angle) / r + 4.0, rel=1e-14)
    # lateral (centripetal) acceleration u r, perpendicular to the velocity
    a = k[["AN", "AE"]].to_numpy()[1]
    v = k[["VN", "VE"]].to_numpy()[1]
    assert np.hypot(*a) == pytest.approx(u * r, rel=1e-12)
    assert abs(a @ v) < 1e-10
    bank = math.atan(u * u / (radius * G0)) if vehicle == "aircraft" else 0.0
    assert k["roll"].iloc[1] == pytest.approx(-bank, abs=1e-15)
    assert k["roll"].iloc[2] == pytest.approx(0.0, abs=1e-15)
    assert k["speed"].iloc[1] == pytest.approx(u, rel=1e-15)


def test_short_turn_lowers_the_peak_rate():
    prof = Profile(Start(START.lat, START.lon, 0.0, 10.0, 0.0),
                   [Turn(angle=D(2.0), rate=D(10.0), transition=2.0)], vehicle="car")
    assert prof.duration == pytest.approx(4.0, rel=1e-15)
    k = kin(prof, [2.0, 4.0])
    assert k["turn_rate"].iloc[0] == pytest.approx(D(2.0) / 2.0, rel=1e-13)
    assert k["yaw"].iloc[1] == pytest.approx(D(2.0), rel=1e-13)


@pytest.mark.parametrize("seg,dh,w", [
    (Climb(altitude=1300.0, vertical_speed=5.0), 300.0, 5.0),
    (Climb(delta_altitude=100.0, flight_path_angle=D(4.0)), 100.0, 50.0 * math.tan(D(4.0))),
    (Descend(delta_altitude=250.0, vertical_speed=4.0, transition=5.0), -250.0, -4.0),
    (Descend(duration=40.0, vertical_speed=3.0), -3.0 * 38.0, -3.0),
])
def test_climb_descend(seg, dh, w):
    prof = Profile(Start(START.lat, START.lon, 1000.0, 50.0, D(10.0)), [seg])
    k = kin(prof, [0.0, prof.t_end / 2, prof.t_end])
    assert k["alt"].iloc[2] - 1000.0 == pytest.approx(dh, rel=1e-12)
    assert k["climb_rate"].iloc[1] == pytest.approx(w, rel=1e-13)
    assert k["VD"].iloc[1] == pytest.approx(-w, rel=1e-13)
    assert k["pitch"].iloc[1] == pytest.approx(math.atan2(w, 50.0), rel=1e-13)
    assert k["pitch"].iloc[2] == pytest.approx(0.0, abs=1e-15)
    assert k["speed"].iloc[1] == pytest.approx(50.0, rel=1e-15)


@pytest.mark.parametrize("kind", ["roll", "pitch"])
def test_attitude_manoeuvres(kind):
    cls = Roll if kind == "roll" else Pitch
    col = kind
    prof = Profile(Start(START.lat, START.lon, 2000.0, 100.0, D(45.0)),
                   [cls(angle=D(20.0), hold=1.0, transition=2.0),
                    cls(angle=D(-10.0), hold=0.5, rate=D(15.0), doublet=True)])
    s1 = seg_row(prof, 1)
    assert s1.t_start == pytest.approx(5.0, rel=1e-15)
    tb = 1.875 * 10.0 / 15.0
    assert s1.t_end - s1.t_start == pytest.approx(4 * tb + 1.0, rel=1e-14)
    k = kin(prof, [2.5, 5.0, s1.t_start + tb + 0.25, s1.t_start + 3 * tb + 0.75, prof.t_end])
    np.testing.assert_allclose(k[col], [D(20.0), 0.0, D(-10.0), D(10.0), 0.0], atol=1e-15)
    # peak rate of the doublet's first ramp is the given rate
    rate_col = "w_nb_x" if kind == "roll" else "w_nb_y"
    assert kin(prof, s1.t_start + tb / 2)[rate_col].iloc[0] == pytest.approx(-D(15.0), rel=1e-13)
    # velocity unchanged by attitude manoeuvres
    np.testing.assert_allclose(k["speed"], 100.0, rtol=1e-15)
    np.testing.assert_allclose(k["VD"], 0.0, atol=1e-15)


def test_coning_sculling_vibration():
    A, f = D(0.5), 4.0
    w = 2 * math.pi * f
    prof = Profile(START, [Hold(duration=10.0, coning=ConingVibration(amplitude=A, frequency=f,
                                                                     ramp=1.0)),
                           Hold(duration=10.0, sculling=ScullingVibration(
                               angular_amplitude=D(1.0), linear_amplitude=2.0, frequency=f,
                               phase=D(30.0))),
                           Hold(duration=10.0, vibration=Vibration(
                               frequency=f, angular=(0.0, 0.0, D(0.2)), linear=(0.0, 0.0, 1.5)))])
    tau = np.linspace(2.0, 8.0, 2001)                   # full envelope, 24 whole cycles
    k = kin(prof, tau)
    np.testing.assert_allclose(k["roll"], A * np.sin(w * tau), atol=1e-15)
    np.testing.assert_allclose(k["pitch"], -A * np.cos(w * tau), atol=1e-15)
    # rectified coning rate about the cone axis z: mean -A^2 W / 2 (to O(A^4))
    mean_wz = integrate.simpson(k["w_nb_z"].to_numpy(), x=tau) / 6.0
    assert mean_wz == pytest.approx(-A * A * w / 2, rel=1e-4)
    assert k["yaw"].to_numpy() == pytest.approx(D(90.0), abs=1e-15)
    # sculling: roll oscillation and body-y velocity -(B/W) cos(W tau + phase)
    k = kin(prof, 10.0 + tau)
    np.testing.assert_allclose(k["roll"], D(1.0) * np.sin(w * tau), atol=1e-15)
    c = rotation.mat_from_rph(k["roll"], k["pitch"], k["yaw"])
    nu_b = np.einsum("nji,nj->ni", c, k[["VN", "VE", "VD"]].to_numpy())
    np.testing.assert_allclose(nu_b[:, 1], -(2.0 / w) * np.cos(w * tau + D(30.0)), atol=1e-14)
    np.testing.assert_allclose(nu_b[:, [0, 2]], 0.0, atol=1e-15)
    # vibration: yaw oscillation, body-z velocity
    k = kin(prof, 20.0 + tau)
    np.testing.assert_allclose(k["yaw"], D(90.0) + D(0.2) * np.sin(w * tau), atol=1e-14)
    c = rotation.mat_from_rph(k["roll"], k["pitch"], k["yaw"])
    nu_b = np.einsum("nji,nj->ni", c, k[["VN", "VE", "VD"]].to_numpy())
    np.testing.assert_allclose(nu_b[:, 2], -(1.5 / w) * np.cos(w * tau), atol=1e-14)
    # envelopes: nothing at the joins
    k = kin(prof, [0.0, 10.0, 20.0, 30.0])
    np.testing.assert_allclose(k[["roll", "pitch", "VN", "VE", "VD"]].to_numpy(), 0.0,
                               atol=1e-15)


def test_waypoints_are_passed():
    pts = [(D(45.10), D(7.10), 1200.0), (D(45.15), D(6.95), None), (D(45.00), D(7.00), 800.0)]
    prof = Profile(Start(START.lat, START.lon, 1000.0, 100.0, 0.0),
                   [Waypoints(points=pts, speed=120.0, radius=2000.0, vertical_speed=4.0),
                    Cruise(duration=5.0)])
    wt = prof.waypoint_times
    assert list(wt["point"]) == [0, 1, 2]
    k = kin(prof, wt["t"].to_numpy())
    for j, (lat, lon, alt) in enumerate(pts):
        r_m, r_n = earth.radii_of_curvature(lat)
        north = (k["lat"].iloc[j] - lat) * r_m
        east = (k["lon"].iloc[j] - lon) * r_n * math.cos(lat)
        assert math.hypot(north, east) < 1e-5
        assert k["alt"].iloc[j] == pytest.approx(1200.0 if alt is None else alt, abs=1e-9)
    # the speed was reached first; the turns respect the radius
    assert kin(prof, prof.t_end)["speed"].iloc[0] == pytest.approx(120.0, rel=1e-15)
    tt = np.linspace(40.0, prof.t_end, 4001)
    k = kin(prof, tt)
    assert np.abs(k["turn_rate"]).max() == pytest.approx(120.0 / 2000.0, rel=1e-12)
    assert np.abs(k["climb_rate"]).max() <= 4.0 + 1e-12


# --------------------------------------------------------------------------------------
# smoothness and consistency
# --------------------------------------------------------------------------------------
def test_acceleration_and_rate_continuous_at_joins(flight):
    pt = flight._model.pt[1:-1]
    eps = 1e-6
    cols = ["AN", "AE", "AD", "w_nb_x", "w_nb_y", "w_nb_z", "VN", "VE", "VD"]
    lo = kin(flight, pt - eps)[cols].to_numpy()
    hi = kin(flight, pt + eps)[cols].to_numpy()
    # C1: the jump over 2 us is bounded by the jerk (< 10 m/s^3) and angular acceleration
    assert np.abs(hi - lo).max() < 2e-5
    w_lo = flight.imu_rates(pt - eps).to_numpy()
    w_hi = flight.imu_rates(pt + eps).to_numpy()
    assert np.abs(w_hi - w_lo).max() < 2e-5
    # for reference the jerk itself is not small: the test can fail
    assert np.abs(kin(flight, [40.6])["AD"].iloc[0] - kin(flight, [40.4])["AD"].iloc[0]) > 1.0


def _fd(func, t, h):
    """6th-order central difference."""
    c = {1: 45.0, 2: -9.0, 3: 1.0}
    return sum(ck * (func(t + k * h) - func(t - k * h)) for k, ck in c.items()) / (60.0 * h)


def _interior_times(prof, n, margin):
    pt = prof._model.pt
    t = np.linspace(pt[0], pt[-1], n)[1:-1]
    d = np.abs(t[:, None] - pt[None, :]).min(axis=1)
    return t[d > margin]


def test_finite_difference_consistency(flight):
    h = 1e-3
    t = _interior_times(flight, 600, 4 * h)
    k = kin(flight, t)
    # dv_n/dt
    dv = _fd(lambda s: kin(flight, s)[["VN", "VE", "VD"]].to_numpy(), t, h)
    np.testing.assert_allclose(dv, k[["AN", "AE", "AD"]].to_numpy(), atol=2e-9)
    # attitude kinematics dq/dt = 1/2 q (x) [0, w_nb_b], q from scipy (independent)

    def quat(s):
        kk = kin(flight, s)
        q = Rotation.from_euler("ZYX", kk[["yaw", "pitch", "roll"]].to_numpy()).as_quat()
        return np.roll(q, 1, axis=-1)

    q = quat(t)
    dq = _fd(lambda s: quat(s) * np.sign(np.sum(quat(s) * q, axis=1))[:, None], t, h)
    w = k[["w_nb_x", "w_nb_y", "w_nb_z"]].to_numpy()
    expected = 0.5 * rotation.quat_mult(q, np.column_stack([np.zeros(len(t)), w]))
    np.testing.assert_allclose(dq, expected, atol=2e-10)
    # position rates: lat' = VN/(R_M + h), lon' = VE/((R_N + h) cos lat), h' = -VD; a
    # longer step, since lat itself is rounded to 1e-16 rad (0.7 nm)
    h = 0.02
    t = _interior_times(flight, 600, 4 * h)
    k = kin(flight, t)
    pos = _fd(lambda s: kin(flight, s)[["lat", "lon", "alt"]].to_numpy(), t, h)
    r_m, r_n = earth.radii_of_curvature(k["lat"].to_numpy())
    alt = k["alt"].to_numpy()
    np.testing.assert_allclose(pos[:, 0] * (r_m + alt), k["VN"], atol=1e-7)
    np.testing.assert_allclose(pos[:, 1] * (r_n + alt) * np.cos(k["lat"]), k["VE"], atol=1e-7)
    np.testing.assert_allclose(pos[:, 2], -k["VD"], atol=1e-9)


def test_position_matches_independent_ode_solution():
    # DOP853 on the position deltas with the profile's velocity, segment by segment
    prof = Profile(Start.from_deg(60.0, -20.0, 100.0, 50.0, 300.0),
                   [Turn(angle=D(60.0), rate=D(4.0)),
                    Climb(delta_altitude=60.0, vertical_speed=6.0),
                    Cruise(duration=6.0, sculling=ScullingVibration(angular_amplitude=D(1.0),
                                                                    linear_amplitude=3.0,
                                                                    frequency=3.0))])
    base = np.array([prof.start.lat, prof.start.lon, prof.start.alt])

    def rhs(t, y):
        st = prof._state(np.array([t]))[0]
        lat, h = base[0] + y[0], base[2] + y[2]
        r_m, r_n = earth.radii_of_curvature(lat)
        return [st[3] / (r_m + h), st[4] / ((r_n + h) * math.cos(lat)), -st[5]]

    for _, row in prof.segment_times.iterrows():
        sol = integrate.solve_ivp(rhs, (row.t_start, row.t_end), np.zeros(3), method="DOP853",
                                  rtol=1e-13, atol=1e-20, max_step=0.2)
        base = base + sol.y[:, -1]
        st = prof._state(np.array([row.t_end]))[0]
        r_m, r_n = earth.radii_of_curvature(base[0])
        err = [(st[0] - base[0]) * r_m, (st[1] - base[1]) * r_n * math.cos(base[0]),
               st[2] - base[2]]
        assert np.abs(err).max() < 1e-8, (row.type, err)


# --------------------------------------------------------------------------------------
# ideal IMU
# --------------------------------------------------------------------------------------
def test_frames_and_columns(flight):
    t = flight.sample_times(10.0)
    assert t[0] == flight.t_start and t[-1] <= flight.t_end
    assert len(t) == int(flight.duration * 10) + 1
    traj = flight.trajectory(t)
    assert list(traj.columns) == TRAJECTORY_COLUMNS and traj.index.name == "t"
    assert list(flight.imu_rates(t).columns) == RATE_COLUMNS
    inc = flight.imu_increments(t)
    assert list(inc.columns) == INCREMENT_COLUMNS
    np.testing.assert_array_equal(inc.iloc[0].to_numpy(), 0.0)
    pva = flight.pva()
    assert pva["lat"] == pytest.approx(45.0) and pva["heading"] == pytest.approx(90.0)
    assert pva == flight.initial_state(flight.t_start)
    q = traj[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    np.testing.assert_allclose(q, rotation.quat_from_rph(*np.radians(
        traj[["roll", "pitch", "heading"]].to_numpy().T)) * np.sign(q[:, :1]), atol=1e-15)
    with pytest.raises(InputError, match="span"):
        flight.imu_increments([0.0, flight.t_end + 1.0])


def test_rates_ned_form_equal_ecef_form(flight):
    # the kernel's NED equations against the base class's ECEF equations on the hooks
    t = np.linspace(flight.t_start, flight.t_end, 997)
    for gravity in ("somigliana", "j2"):
        w1, f1 = flight._rates(t, gravity)
        w2, f2 = AnalyticMotion._rates(flight, t, gravity)
        np.testing.assert_allclose(w1, w2, atol=1e-17)
        np.testing.assert_allclose(f1, f2, atol=2e-14)
    assert np.abs(f1 - flight._rates(t, "somigliana")[1]).max() > 1e-6   # models differ


def test_increments_against_independent_quadrature(flight):
    t = flight.sample_times(100.0)[::37][:400]
    inc = flight.imu_increments(t).to_numpy()
    # adaptive scipy quadrature of the rate samples (NED form) on a few intervals, told
    # where the pieces join
    pt = flight._model.pt
    for i in (5, 60, 130, 250, 399):
        joins = pt[(pt > t[i - 1]) & (pt < t[i])]
        for c in range(6):
            val = integrate.quad(lambda s: flight._rates(np.array([s]), "somigliana")[c // 3][0,
                                                                                       c % 3],
                                 t[i - 1], t[i], epsabs=1e-17, epsrel=1e-13, limit=200,
                                 points=joins if joins.size else None)[0]
            assert inc[i, c] == pytest.approx(val, rel=1e-12, abs=1e-16)
    # ECEF-form generic quadrature of the base class (8 nodes) on intervals free of joins
    ref = flight.imu_increments(t, method="quadrature").to_numpy()
    clean = np.r_[False, np.searchsorted(pt, t[:-1], "right") == np.searchsorted(pt, t[1:], "left")]
    assert clean.sum() > 300
    np.testing.assert_allclose(inc[clean], ref[clean], atol=1e-15)
    # across joins the unsplit quadrature is worse: the splitting matters
    assert np.abs(inc - ref).max() > 1e-13


def test_quadrature_rule_converged():
    prof = Profile(START, [Hold(duration=2.0), Accelerate(speed=40.0, duration=10.0),
                           Turn(angle=D(60.0), rate=D(8.0), transition=1.0),
                           Cruise(duration=4.0, coning=ConingVibration(amplitude=D(1.0),
                                                                       frequency=9.0),
                                  vibration=Vibration(frequency=31.0, linear=(0.3, 0.0, 0.5)))])
    for rate in (100.0, 400.0):
        t = prof.sample_times(rate)
        auto = prof.imu_increments(t).to_numpy()
        ref = np.empty_like(auto)
        m = prof._model
        n = np.full(len(m.pt) - 1, 8)
        pk.increments(t, ref, *m.arrays, *m.cells, n, 4 * np.ones_like(n), PM._GLX, PM._GLW,
                      pk.GRAV_SOMIGLIANA)
        np.testing.assert_allclose(auto, ref, atol=1e-15)
        # fewer nodes than the rule would not do: the rule is not wastefully large
        rn, _ = PM._rules(m.bw, 1.0 / rate)
        assert rn.min() >= 2 and rn.max() == 8


# --------------------------------------------------------------------------------------
# zero test: exact increments through the navigator
# --------------------------------------------------------------------------------------
def _nav_errors(prof, rate, gravity="somigliana", **cfg):
    t = prof.sample_times(rate)
    imu = prof.imu_increments(t, gravity=gravity)
    est = navigate(imu, prof.pva(), NavigatorConfig(**cfg))
    return error_summary(trajectory_errors(est, prof.trajectory(est.index.to_numpy())))


def test_zero_test_fast(flight):
    # 2-sample updates at 100 Hz: within 1 mm and 1e-3 arcsec over 5 min, free height
    s = _nav_errors(flight, 100.0, coning_samples=2)
    assert s["pos_err_m"] < 1e-3
    assert s["vel_err_mps"] < 1e-5
    assert s["att_err_arcsec"] < 1e-3
    # ECI with the same (default) normal gravity as the synthesized increments
    s = _nav_errors(flight, 100.0, coning_samples=2, nav_frame="eci")
    assert s["pos_err_m"] < 1e-3 and s["att_err_arcsec"] < 1e-3


def test_zero_test_errors_are_the_navigators(flight):
    # With 4-sample updates the errors are the navigator's: they fall with the update
    # interval T as T^2 (position) and T^3 (attitude, the maneuver error of the
    # coning-tuned 4-sample algorithm). An error in the synthesized increments would
    # show as a floor.
    e = [_nav_errors(flight, r, coning_samples=4) for r in (100.0, 200.0, 400.0)]
    assert e[0]["pos_err_m"] < 2e-3 and e[0]["att_err_arcsec"] < 1e-2
    for a, b in zip(e[:-1], e[1:]):
        assert a["pos_err_m"] / b["pos_err_m"] > 3.5
        assert a["att_err_arcsec"] / b["att_err_arcsec"] > 6.0
    assert e[2]["pos_err_m"] < 1e-4 and e[2]["att_err_arcsec"] < 2e-4


# --------------------------------------------------------------------------------------
# TOML
# --------------------------------------------------------------------------------------
TOML = """
[trajectory]
vehicle = "aircraft"
[trajectory.start]
lat = "45 deg"
lon = "7 deg"
alt = "300 m"
heading = "90 deg"
[[trajectory.segments]]
type = "hold"
duration = "10 s"
[[trajectory.segments]]
type = "accelerate"
speed = "80 m/s"
duration = "30 s"
[[trajectory.segments]]
type = "climb"
altitude = "800 m"
vertical_speed = "10 m/s"
[[trajectory.segments]]
type = "turn"
angle = "90 deg"
radius = "3000 m"
[[trajectory.segments]]
type = "roll"
angle = "30 deg"
hold = "2 s"
doublet = true
transition = "3 s"
[[trajectory.segments]]
type = "cruise"
duration = "4 s"
coning = { amplitude = "0.1 deg", frequency = "5 Hz" }
[[trajectory.segments]]
type = "sculling"
duration = "3 s"
angular_amplitude = "0.2 deg"
linear_amplitude = "0.5 m/s^2"
frequency = "10 Hz"
[[trajectory.segments]]
type = "waypoints"
points = [{ lat = "45.02 deg", lon = "7.2 deg" },
          { lat = "45.0 deg", lon = "7.25 deg", alt = "700 m" }]
rate = "3 deg/s"
"""


def test_toml_equals_python_api(tmp_path):
    path = tmp_path / "traj.toml"
    path.write_text(TOML)
    from_toml = load_profile(path)
    py = Profile(START, [Hold(duration=10.0), Accelerate(speed=80.0, duration=30.0),
                         Climb(altitude=800.0, vertical_speed=10.0),
                         Turn(angle=D(90.0), radius=3000.0),
                         Roll(angle=D(30.0), hold=2.0, doublet=True, transition=3.0),
                         Cruise(duration=4.0, coning=ConingVibration(amplitude=D(0.1),
                                                                     frequency=5.0)),
                         Cruise(duration=3.0, sculling=ScullingVibration(
                             angular_amplitude=D(0.2), linear_amplitude=0.5, frequency=10.0)),
                         Waypoints(points=[(D(45.02), D(7.2)), (D(45.0), D(7.25), 700.0)],
                                   rate=D(3.0))])
    assert from_toml.duration == pytest.approx(py.duration, rel=1e-14)
    t = py.sample_times(2.0)
    pd.testing.assert_frame_equal(from_toml.trajectory(t), py.trajectory(t), rtol=1e-13)
    assert list(from_toml.segment_times["type"]) == ["hold", "accelerate", "climb", "turn",
                                                     "roll", "cruise", "sculling", "waypoints"]


def _bad_toml(segment: str, vehicle: str = "car") -> dict:
    import tomllib
    head = (f'[trajectory]\nvehicle = "{vehicle}"\n[trajectory.start]\nlat = "45 deg"\n'
            'lon = "7 deg"\nspeed = "30 m/s"\n')
    return tomllib.loads(head + '[[trajectory.segments]]\ntype = "cruise"\nduration = "5 s"\n'
                         + "[[trajectory.segments]]\n" + segment)["trajectory"]


@pytest.mark.parametrize("segment,key,match", [
    ('type = "hold"\nduration = "0 s"\n', "duration", "must be > 0"),
    ('type = "cruise"\nduration = "-3 s"\n', "duration", "must be > 0"),
    ('type = "turn"\nangle = "90 deg"\nradius = "50 m"\n', "radius",
     "lateral acceleration of 18 m/s\\^2 .* use a radius >= 91.77"),
    ('type = "turn"\nangle = "90 deg"\nrate = "30 deg/s"\n', "rate", "lateral acceleration"),
    ('type = "turn"\nangle = "90 deg"\n', "rate", "needs one of rate, radius"),
    ('type = "turn"\nangle = "90 deg"\nrate = "1 deg/s"\nradius = "900 m"\n', "radius",
     "only one of"),
    ('type = "turn"\nangle = "0 deg"\nrate = "1 deg/s"\n', "angle", "non-zero"),
    ('type = "accelerate"\nspeed = "-1 m/s"\nduration = "3 s"\n', "speed", "must be >= 0"),
    ('type = "accelerate"\ndelta_speed = "-40 m/s"\nduration = "9 s"\n', "delta_speed",
     ">= 0"),
    ('type = "accelerate"\nspeed = "100 m/s"\nduration = "1 s"\n', "duration",
     "max_acceleration"),
    ('type = "descend"\naltitude = "-10 m"\nvertical_speed = "2 m/s"\n', "altitude",
     "through the ground"),
    ('type = "descend"\ndelta_altitude = "50 m"\nvertical_speed = "2 m/s"\n', "delta_altitude",
     "through the ground"),
    ('type = "climb"\naltitude = "-10 m"\nvertical_speed = "2 m/s"\n', "altitude",
     "not above"),
    ('type = "climb"\naltitude = "100 m"\nflight_path_angle = "80 deg"\n', "flight_path_angle",
     "75 deg"),
    ('type = "climb"\nduration = "3 s"\nvertical_speed = "2 m/s"\n', "duration",
     "two transitions"),
    ('type = "hold"\nduration = "3 s"\n', "type", "at rest"),
    ('type = "loop"\nduration = "3 s"\n', "type", "invalid choice 'loop'"),
    ('type = "turn"\nangle = "90 deg"\nraduis = "900 m"\n', "raduis", "did you mean 'radius'"),
    ('type = "turn"\nangle = "90 deg"\nradius = "3 s"\n', "radius", "wrong dimension"),
    ('type = "roll"\nhold = "3 s"\n', "angle", "missing required key"),
    ('type = "cruise"\nduration = "3 s"\nconing = { amplitude = "1 deg", frequency = "2 Hz", '
     'ramp = "2 s" }\n', "coning.ramp", "longer than half"),
    ('type = "cruise"\nduration = "3 s"\nvibration = { frequency = "0 Hz", '
     'linear = ["1 m/s^2", "0 m/s^2", "0 m/s^2"] }\n', "vibration.frequency", "must be > 0"),
    ('type = "vibration"\nduration = "3 s"\nfrequency = "5 Hz"\n', "angular", "no angular"),
    ('type = "waypoints"\npoints = [{ lat = "45 deg", lon = "7.0001 deg" }]\nradius = "800 m"\n',
     "points[0]", "too close"),
    ('type = "waypoints"\npoints = [{ lat = "45.1 deg", lon = "7 deg", alt = "-5 m" }]\n',
     "points[0].alt", "below ground_altitude"),
    ('type = "waypoints"\npoints = [{ lat = "46 deg", lon = "7 deg", alt = "4000 m" }]\n'
     'vertical_speed = "1 m/s"\n', "points[0].alt", "raise vertical_speed"),
])
def test_bad_segment_names_index_and_key(segment, key, match):
    with pytest.raises(ConfigError, match=match) as info:
        Profile.from_config(_bad_toml(segment), "f.toml")
    assert info.value.key == f"trajectory.segments[1].{key}"
    assert str(info.value).startswith(f"f.toml, key 'trajectory.segments[1].{key}': ")


def test_bad_trajectory_keys():
    with pytest.raises(ConfigError) as info:
        Profile.from_config(_bad_toml('type = "cruise"\nduration = "3 s"\n', "boat"))
    assert info.value.key == "trajectory.vehicle"
    table = _bad_toml('type = "cruise"\nduration = "3 s"\n')
    table["start"]["lat"] = "95 deg"
    with pytest.raises(ConfigError, match="89 deg") as info:
        Profile.from_config(table)
    assert info.value.key == "trajectory.start.lat"
    table["start"]["lat"] = "45 deg"
    table["start"]["speed"] = "-2 m/s"
    with pytest.raises(ConfigError, match=">= 0") as info:
        Profile.from_config(table)
    assert info.value.key == "trajectory.start.speed"
    table["start"]["speed"] = "0 m/s"
    table["segments"] = []
    with pytest.raises(ConfigError, match="at least one") as info:
        Profile.from_config(table)
    assert info.value.key == "trajectory.segments"


def test_python_api_errors_name_segment_and_key():
    with pytest.raises(InputError) as info:
        Profile(Start(START.lat, START.lon, 0.0, 30.0), [Cruise(duration=2.0),
                                                        Turn(angle=1.0, radius=50.0)],
                vehicle="car")
    assert info.value.column == "segments[1].radius"
    assert "1 g" in str(info.value)
    with pytest.raises(InputError) as info:
        Profile(START, [Hold(duration=1.0), {"type": "loop"}])
    assert info.value.column == "segments[1].type"
    with pytest.raises(InputError) as info:
        Profile(START, [Hold(duration=-1.0)])
    assert info.value.column == "segments[0].duration"
    # the car's limit is configurable
    Profile(Start(START.lat, START.lon, 0.0, 30.0), [Turn(angle=1.0, radius=50.0)],
            vehicle="car", max_lateral_acceleration=2 * G0)


def test_load_profile_reports_the_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TOML.replace('radius = "3000 m"', 'radius = "100 m"'))
    with pytest.raises(ConfigError) as info:
        load_profile(path)
    assert info.value.key == "trajectory.segments[3].radius"
    assert info.value.row == TOML.splitlines().index('radius = "3000 m"') + 1


def test_start_time_and_state_defaults():
    prof = Profile(Start(START.lat, START.lon, 50.0, 10.0, 0.0, time=100.0),
                   [Cruise(duration=3.0), Turn(angle=D(20.0), rate=D(5.0))], vehicle="car")
    t = prof.sample_times(50.0)
    assert t[0] == 100.0 and prof.t_start == 100.0
    assert prof.pva()["VN"] == pytest.approx(10.0)
    assert prof.init_arg().startswith("45")
    inc = prof.imu_increments(t)
    assert inc.index[0] == 100.0
    with pytest.raises(TypeError, match="Start.from_deg"):
        Profile.from_deg(1.0)
