"""Navigator against closed-form truth: stationary, coning, sculling, turn, Schuler."""
import numpy as np
import pytest

from strapdown import earth
from strapdown.analysis.metrics import error_summary, trajectory_errors
from strapdown.errors import AlgorithmError
from strapdown.mechanization.coning import coning_drift_theory
from strapdown.mechanization.navigator import Navigator, NavigatorConfig, navigate
from strapdown.motion.analytic import Coning, ConstantTurn, Sculling, Stationary

ARCSEC = np.pi / 180 / 3600
ALGOS = [("rotvec", "coning"), ("quaternion", "rk4"), ("dcm", "rk4"), ("euler", "rk4")]


def _run(motion, t, gravity="somigliana", **opts):
    imu = motion.imu_increments(t, gravity=gravity)
    est = navigate(imu, motion.pva(t[0]), NavigatorConfig(gravity=gravity, **opts))
    return est, trajectory_errors(est, motion.trajectory(est.index.to_numpy()))


@pytest.fixture(scope="module")
def stationary_hour():
    motion = Stationary.from_deg(45.0, 30.0, 0.0, 2.0, -3.0, 60.0)
    t = np.arange(360_001) / 100.0
    return motion, t, {g: motion.imu_increments(t, gravity=g) for g in ("somigliana", "j2")}


@pytest.mark.parametrize("frame", ["ned", "eci"])
@pytest.mark.parametrize("attitude,integrator", ALGOS)
def test_stationary_one_hour_no_drift(stationary_hour, frame, attitude, integrator):
    # ideal IMU at rest, h = 0, 1 h at 100 Hz, free vertical channel
    motion, t, imu = stationary_hour
    gravity = "j2" if frame == "eci" else "somigliana"
    cfg = NavigatorConfig(attitude=attitude, integrator=integrator, nav_frame=frame,
                          gravity=gravity)
    est = navigate(imu[gravity], motion.pva(t[0]), cfg)
    s = error_summary(trajectory_errors(est, motion.trajectory(est.index.to_numpy())))
    assert len(est) == 180_001
    assert s["pos_err_m"] < 0.01
    assert s["att_err_arcsec"] < 1e-3


def _drift_rate(err, component="att_d"):
    """Slope [arcsec/s] of an attitude-error component by least squares."""
    x = err.index.to_numpy()
    return np.polyfit(x, err[component].to_numpy(), 1)[0]


@pytest.mark.parametrize("n,theta,f,rtol", [(1, 1.0, 1.0, 0.01), (2, 1.0, 1.0, 0.01),
                                             (3, 0.1, 4.0, 0.01), (4, 0.05, 5.0, 0.02)])
def test_coning_drift_matches_theory(n, theta, f, rtol):
    # pure coning about the down axis of a level base: the coning error of the
    # n-sample algorithm is a drift about the cone axis (here NED down). Theory:
    # coning_drift_theory, the second-order (in theta) residual of the n-sample
    # rotation vector, exact in Omega*dt. Cone angles for n >= 3 are small so that
    # the neglected O(theta^4) Bortz terms stay below 1 % of the tested residual.
    dt = 0.01
    motion = Coning.from_deg(theta, f, 0.0, 0.0, 0.0)
    t = np.arange(int(30 / dt) + 1) * dt
    _, err = _run(motion, t, coning_samples=n, altitude="fixed")
    theory = coning_drift_theory(np.radians(theta), f, dt, n) / ARCSEC
    measured = _drift_rate(err)
    # the algorithm under-rotates about the cone axis: the error drifts negative
    assert measured < 0
    assert -measured == pytest.approx(theory, rel=rtol)
    if n == 1:
        assert -measured == pytest.approx(0.1298, rel=0.01)


def test_coning_error_order_when_step_halves():
    # two-sample algorithm: drift ~ (Omega T)^4, ratio 16 when the step halves
    motion = Coning.from_deg(1.0, 2.0, 0.0, 0.0, 0.0)
    rates = []
    for dt in (0.01, 0.005):
        t = np.arange(int(30 / dt) + 1) * dt
        _, err = _run(motion, t, coning_samples=2, altitude="fixed")
        rates.append(abs(_drift_rate(err)))
    assert rates[0] / rates[1] == pytest.approx(16.0, rel=0.05)


def test_sculling_correction():
    # sculling: 1 deg angular and 2 m/s^2 linear vibration at 2 Hz, in phase. The base
    # is rolled 90 deg so that the rectified sculling term lies along East.
    motion = Sculling.from_deg(1.0, 2.0, 2.0, 45.0, 10.0, 0.0, roll=90.0)
    t = np.arange(3001) / 100.0
    drift = {}
    for n in (1, 2):
        _, err = _run(motion, t, coning_samples=n, altitude="fixed")
        drift[n] = np.polyfit(err.index.to_numpy(), err["VE"].to_numpy(), 1)[0]
    # 1-sample: rotation correction only, no sculling term: the closed-form
    # rectification error of the motion (Bessel-function form, Savage 7.2.2.2)
    theory = motion.uncompensated_velocity_error_rate(0.01, frame="ned")[1]
    assert drift[1] == pytest.approx(theory, rel=0.02)
    assert abs(drift[2]) < abs(drift[1]) / 100


@pytest.mark.parametrize("frame", ["ned", "eci"])
@pytest.mark.parametrize("attitude,integrator", ALGOS)
def test_constant_turn(frame, attitude, integrator):
    motion = ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 100.0, 10.0, 200.0)
    t = np.arange(12_001) / 100.0
    gravity = "j2" if frame == "eci" else "somigliana"
    _, err = _run(motion, t, gravity, attitude=attitude, integrator=integrator, nav_frame=frame)
    s = error_summary(err)
    assert s["pos_err_m"] < 1e-3
    assert s["vel_err_mps"] < 1e-4
    assert s["att_err_arcsec"] < 0.01


def test_schuler_oscillation_from_accelerometer_bias():
    # equator: no Foucault rotation; 1e-4 g north accelerometer bias, fixed altitude
    motion = Stationary.from_deg(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = np.arange(int(2 * 3600 * 10) + 1) / 10.0
    imu = motion.imu_increments(t)
    b = 1e-4 * 9.80665
    imu["dv_x"] += np.r_[0.0, np.diff(t)] * b
    est = navigate(imu, motion.pva(0.0), NavigatorConfig(altitude="fixed"))
    err = trajectory_errors(est, motion.trajectory(est.index.to_numpy()))
    r_m, _ = earth.radii_of_curvature(0.0)
    w0 = np.sqrt(earth.normal_gravity(0.0, 0.0) / r_m)
    assert 2 * np.pi / w0 / 60 == pytest.approx(84.4, abs=0.5)
    x = err.index.to_numpy()
    expected = 2 * b / w0 ** 2 * np.sin(w0 * x / 2) ** 2
    first = x <= np.pi / w0 * 1.05  # up to the first peak: Earth-rate coupling < 2%
    assert np.max(np.abs(err["north"].to_numpy()[first] - expected[first])) < 0.02 * expected.max()
    # period from the zero crossings of the north velocity error
    v = err["VN"].to_numpy()
    cross = x[1:][(v[:-1] < 0) & (v[1:] >= 0)]  # - to +: after a full period
    assert cross[0] == pytest.approx(2 * np.pi / w0, rel=0.01)


def test_gyro_bias_textbook_growth():
    # 0.01 deg/h east gyro bias at the equator: dN = -R eps (t - sin(w0 t)/w0)
    motion = Stationary.from_deg(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = np.arange(3600 * 10 + 1) / 10.0
    imu = motion.imu_increments(t)
    eps = np.radians(0.01) / 3600
    imu["dtheta_y"] += np.r_[0.0, np.diff(t)] * eps
    est = navigate(imu, motion.pva(0.0), NavigatorConfig(altitude="fixed"))
    err = trajectory_errors(est, motion.trajectory(est.index.to_numpy()))
    r_m, _ = earth.radii_of_curvature(0.0)
    w0 = np.sqrt(earth.normal_gravity(0.0, 0.0) / r_m)
    x = err.index.to_numpy()
    expected = -r_m * eps * (x - np.sin(w0 * x) / w0)
    # neglected Earth-rate coupling of order (u t)^2 / 2 = 3.4 % after 1 h
    assert np.max(np.abs(err["north"].to_numpy() - expected)) < 0.05 * np.abs(expected).max()


def test_chunked_processing_is_bit_identical():
    motion = Coning.from_deg(2.0, 1.5, 30.0, 10.0, 50.0, 1.0, 2.0, 3.0)
    t = np.arange(1001) / 100.0
    imu = motion.imu_increments(t)
    x = imu[["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"]].to_numpy()
    for opts in (dict(coning_samples=3), dict(attitude="quaternion", integrator="abm4"),
                 dict(nav_frame="eci"), dict(nav_every=4), dict(attitude="dcm")):
        cfg = NavigatorConfig(**opts)
        whole = Navigator(motion.pva(0.0), cfg).process_arrays(t, x[:, :3], x[:, 3:])
        nav = Navigator(motion.pva(0.0), cfg)
        parts, start = [], 0
        for size in (1, 2, 7, 100, 333, 1000):
            parts.append(nav.process_arrays(t[start:start + size], x[start:start + size, :3],
                                            x[start:start + size, 3:]))
            start += size
            saved = nav.get_state()
            nav = Navigator(motion.pva(0.0), cfg)
            nav.set_state(saved)
        assert np.array_equal(np.vstack(parts), whole), opts


def test_rates_input_matches_increments():
    motion = Coning.from_deg(1.0, 1.0, 45.0, 0.0, 0.0)
    t = np.arange(6001) / 100.0
    for n in (1, 2):
        est = navigate(motion.imu_rates(t), motion.pva(0.0),
                       NavigatorConfig(coning_samples=n, altitude="fixed"))
        err = trajectory_errors(est, motion.trajectory(est.index.to_numpy()))
        # sampled rates: trapezoid (n=1) or Simpson (n=2) increments; bounded error
        assert error_summary(err)["att_err_arcsec"] < (20.0 if n == 1 else 1.0)


def test_euler_singularity_is_reported():
    motion = Stationary.from_deg(45.0, 0.0, 0.0, 0.0, 90.0, 0.0)
    t = np.arange(11) / 100.0
    with pytest.raises(AlgorithmError, match="pitch"):
        navigate(motion.imu_increments(t), motion.pva(0.0), NavigatorConfig(attitude="euler"))


def test_config_errors():
    with pytest.raises(ValueError, match="attitude must be one of"):
        NavigatorConfig(attitude="gimbal")
    with pytest.raises(ValueError, match="coning_samples"):
        NavigatorConfig(coning_samples=7)
    with pytest.raises(ValueError, match="rotvec"):
        NavigatorConfig(attitude="dcm", integrator="coning")


@pytest.mark.parametrize("frame", ["ned", "eci"])
def test_vertical_channel_modes(frame):
    # 1e-3 m/s^2 downward accelerometer bias at rest, 1 h at 10 Hz
    motion = Stationary.from_deg(45.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = np.arange(36_001) / 10.0
    imu = motion.imu_increments(t, gravity="j2" if frame == "eci" else "somigliana")
    b = 1e-3
    imu["dv_z"] += np.r_[0.0, np.diff(t)] * b
    alt = {}
    for mode in ("free", "fixed", "damped"):
        cfg = NavigatorConfig(altitude=mode, damping_period=100.0, nav_frame=frame,
                              gravity="j2" if frame == "eci" else "somigliana")
        est = navigate(imu, motion.pva(0.0), cfg, h_ext=np.zeros(len(t)) if mode == "damped"
                       else None)
        alt[mode] = est["alt"].to_numpy()
    w_s2 = earth.normal_gravity(np.radians(45.0), 0.0) / earth.A
    # free: unstable, d(dh)/dt^2 = 2 w_s^2 dh - b -> dh = -b/(2 w_s^2) (cosh(sqrt(2) w_s t) - 1)
    ws = np.sqrt(2 * w_s2)
    expected_free = -b / ws ** 2 * (np.cosh(ws * 3600.0) - 1)
    assert alt["free"][-1] == pytest.approx(expected_free, rel=0.02)
    assert np.all(alt["fixed"] == 0.0)
    # damped: second-order loop of natural frequency w_v: steady error -b / w_v^2
    w_v = 2 * np.pi / 100.0
    # (ECI: the correction is applied after the inertial update, an O(k1 T) = 1 % lag)
    assert alt["damped"][-1] == pytest.approx(-b / w_v ** 2, rel=1e-3 if frame == "ned" else 0.02)


def test_slow_navigation_update():
    # attitude at 50 Hz (2-sample), velocity/position at 10 Hz
    motion = ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 100.0, 10.0, 200.0)
    t = np.arange(6001) / 100.0
    _, err = _run(motion, t, nav_every=5)
    s = error_summary(err[::5])  # rows at navigation updates
    assert s["pos_err_m"] < 5e-3
    assert s["att_err_arcsec"] < 0.01
