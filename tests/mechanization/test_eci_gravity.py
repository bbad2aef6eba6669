"""ECI navigation with the gravity model of the NED frame (normal gravity by default).

Truth is closed form (:mod:`strapdown.motion.analytic`); the ideal IMU is made
with WGS-84 normal gravity, ``g_e = mat_en [0, 0, g(lat, h)]``.
"""
import numpy as np
import pytest

from strapdown import earth
from strapdown.analysis.metrics import error_summary, trajectory_errors
from strapdown.mechanization.navigator import NavigatorConfig, navigate
from strapdown.motion.analytic import ConstantTurn, Stationary


@pytest.fixture(scope="module")
def stationary_hour():
    motion = Stationary.from_deg(45.0, 30.0, 0.0, 2.0, -3.0, 60.0)
    t = np.arange(72_001) / 20.0  # 1 h at 20 Hz
    return motion, motion.imu_increments(t, gravity="somigliana")


def _errors(motion, imu, **opts):
    est = navigate(imu, motion.pva(0.0), NavigatorConfig(**opts))
    return est, error_summary(trajectory_errors(est, motion.trajectory(est.index.to_numpy())))


def test_default_gravity_is_the_same_in_both_frames():
    assert NavigatorConfig(nav_frame="eci").gravity == NavigatorConfig().gravity == "somigliana"


def test_eci_stationary_hour_normal_gravity(stationary_hour):
    # free vertical channel: any gravity mismatch grows as cosh(sqrt(2) w_s t)
    motion, imu = stationary_hour
    est_i, s_i = _errors(motion, imu, nav_frame="eci")
    assert s_i["pos_err_m"] < 0.01
    assert s_i["att_err_arcsec"] < 1e-3
    # the NED navigator on the same record: the two trajectories agree
    est_n, s_n = _errors(motion, imu, nav_frame="ned")
    assert s_n["pos_err_m"] < 0.01
    r_m, r_n = earth.radii_of_curvature(np.radians(45.0))
    d_lat = np.radians(est_i["lat"] - est_n["lat"]).abs().max() * r_m
    d_lon = np.radians(est_i["lon"] - est_n["lon"]).abs().max() * r_n * np.cos(np.radians(45))
    assert max(d_lat, d_lon, (est_i["alt"] - est_n["alt"]).abs().max()) < 0.01


def test_eci_j2_remains_selectable(stationary_hour):
    # J2 gravitation on normal-gravity data: the 1e-5 m/s^2 model difference shows
    motion, imu = stationary_hour
    _, s = _errors(motion, imu, nav_frame="eci", gravity="j2", altitude="fixed")
    assert s["pos_err_m"] > 1.0


def test_normal_gravitation_plus_centrifugal_is_normal_gravity():
    # independent: geodetic point -> ECEF, add the centrifugal term back, compare
    # with the Somigliana vector along the ellipsoid normal
    lat, lon, alt = np.radians(37.0), np.radians(-122.0), 1500.0
    r_e = earth.lla_to_ecef(lat, lon, alt)
    g_e = earth.normal_gravitation_ecef(r_e) + earth.RATE ** 2 * np.array([r_e[0], r_e[1], 0.0])
    g_n = earth.mat_en(lat, lon).T @ g_e
    np.testing.assert_allclose(g_n, [0.0, 0.0, earth.normal_gravity(lat, alt)], atol=1e-12)


def test_eci_constant_turn_normal_gravity():
    motion = ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 100.0, 10.0, 200.0)
    t = np.arange(6_001) / 100.0
    imu = motion.imu_increments(t, gravity="somigliana")
    _, s = _errors(motion, imu, nav_frame="eci")
    assert s["pos_err_m"] < 1e-3
    assert s["vel_err_mps"] < 1e-4
    assert s["att_err_arcsec"] < 0.01
