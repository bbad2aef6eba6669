"""Damped horizontal channels of the NED navigator (thesis 2.5) against the closed form.

The errors are injected in the east channel at the equator: there the channel is
free of Earth-rate coupling (the east tilt-Earth rate and longitude terms vanish),
so the single-channel loop of strapdown.analysis.damping is exact to first order.
"""
import numpy as np
import pytest

from strapdown.analysis.damping import extrema, simulate_damping, steady_tilt
from strapdown.mechanization.navigator import Navigator, NavigatorConfig, navigate
from strapdown.motion.analytic import Coning, Stationary

ZETA = 0.3


@pytest.fixture(scope="module")
def velocity_error_runs():
    return simulate_damping(zeta=ZETA, duration=4 * 3600.0, rate=5.0, channel="east", dv0=1.0)


def _peak_ratios(err, col):
    tt, xx = extrema(err.index.to_numpy(), err[col].to_numpy())
    return tt, np.abs(xx)


def test_undamped_amplitude_constant(velocity_error_runs):
    tt, amp = _peak_ratios(velocity_error_runs["errors"], "dv_off")
    assert len(amp) >= 4
    assert np.all(np.abs(amp / 1.0 - 1.0) < 0.01)  # initial 1 m/s error, amplitude kept


@pytest.mark.parametrize("mode", ["feedback", "forward"])
def test_damped_amplitude_decays_as_predicted(velocity_error_runs, mode):
    r = velocity_error_runs
    loop = r["loops"][mode]
    tt, amp = _peak_ratios(r["errors"], f"dv_{mode}")
    assert len(amp) >= 4
    measured = amp[1:] / amp[:-1]
    predicted = np.exp(-loop.sigma * np.diff(tt))  # exp(-zeta w0 t) between extrema
    assert loop.zeta == pytest.approx(ZETA, rel=0.01)  # gains from the mean Schuler frequency
    np.testing.assert_allclose(measured, predicted, rtol=0.01)
    np.testing.assert_allclose(np.diff(tt), np.pi / loop.damped_frequency, rtol=0.01)
    # and the whole transient follows the closed form
    th = r["theory"][f"dv_{mode}"].to_numpy()
    assert np.max(np.abs(r["errors"][f"dv_{mode}"].to_numpy() - th)) < 0.01


def test_accelerometer_bias_transient_decays():
    b = 1e-3
    r = simulate_damping(modes=("off", "feedback"), zeta=ZETA, duration=4 * 3600.0, rate=5.0,
                         channel="east", accel_bias=b)
    e = r["errors"]
    _, amp_off = _peak_ratios(e, "dv_off")
    assert np.ptp(amp_off) / amp_off.mean() < 0.01
    tt, amp = _peak_ratios(e, "dv_feedback")
    np.testing.assert_allclose(amp[1:] / amp[:-1],
                               np.exp(-r["loops"]["feedback"].sigma * np.diff(tt)), rtol=0.01)
    # steady tilt b/g: the accelerometer bias is levelled out
    assert e["beta_feedback"].iloc[-1] == pytest.approx(b / r["g"], rel=0.01)


def test_steady_tilt_from_gyro_drift_versus_gain():
    eps = np.radians(0.01) / 3600  # 0.01 deg/h
    zetas = (0.5, 0.7, 1.0 / np.sqrt(2) * 1.2)
    for zeta in zetas:
        r = simulate_damping(modes=("feedback", "forward"), zeta=zeta, duration=5 * 3600.0,
                             rate=2.0, channel="east", gyro_drift=eps)
        e, loop = r["errors"], r["loops"]["feedback"]
        expected = steady_tilt(loop.k_v, eps, r["w0"], "feedback")  # k_v eps / w0^2
        assert e["beta_feedback"].iloc[-1] == pytest.approx(expected, rel=0.02), zeta
        # steady velocity error -R eps in both variants
        assert e["dv_feedback"].iloc[-1] == pytest.approx(-loop.radius * eps, rel=0.02)
        assert e["dv_forward"].iloc[-1] == pytest.approx(-loop.radius * eps, rel=0.02)
        # forward link: no steady tilt from a constant drift (thesis eq. 2.54)
        assert abs(e["beta_forward"].iloc[-1]) < 0.02 * expected


def test_held_low_rate_reference_still_damps():
    r = simulate_damping(modes=("feedback",), zeta=ZETA, duration=3 * 3600.0, rate=5.0,
                         channel="east", dv0=1.0, reference_rate=1.0)
    tt, amp = _peak_ratios(r["errors"], "dv_feedback")
    np.testing.assert_allclose(amp[1:] / amp[:-1],
                               np.exp(-r["loops"]["feedback"].sigma * np.diff(tt)), rtol=0.02)


def test_chunked_processing_bit_identical_with_damping():
    motion = Coning.from_deg(2.0, 1.5, 30.0, 10.0, 50.0, 1.0, 2.0, 3.0)
    t = np.arange(601) / 100.0
    x = motion.imu_increments(t)[["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y",
                                  "dv_z"]].to_numpy()
    v = motion.trajectory(t)[["VN", "VE"]].to_numpy() + 0.1
    for opts in (dict(horizontal_damping="feedback"), dict(horizontal_damping="forward"),
                 dict(horizontal_damping="forward", attitude="quaternion", nav_every=3)):
        cfg = NavigatorConfig(coning_samples=3, **opts)
        whole = Navigator(motion.pva(0.0), cfg).process_arrays(t, x[:, :3], x[:, 3:], v_ext=v)
        nav = Navigator(motion.pva(0.0), cfg)
        parts, start = [], 0
        for size in (1, 2, 7, 100, 491):
            sl = slice(start, start + size)
            parts.append(nav.process_arrays(t[sl], x[sl, :3], x[sl, 3:], v_ext=v[sl]))
            start += size
            saved = nav.get_state()
            nav = Navigator(motion.pva(0.0), cfg)
            nav.set_state(saved)
        assert np.array_equal(np.vstack(parts), whole), opts


def test_explicit_off_equals_default():
    motion = Stationary.from_deg(30.0, 10.0, 0.0, 1.0, 2.0, 40.0)
    t = np.arange(2001) / 100.0
    imu = motion.imu_increments(t)
    imu["dv_x"] += 1e-3 / 100
    a = navigate(imu, motion.pva(0.0), NavigatorConfig())
    b = navigate(imu, motion.pva(0.0), NavigatorConfig(horizontal_damping="off",
                                                       horizontal_damping_ratio=0.9))
    assert np.array_equal(a.to_numpy(), b.to_numpy())


def test_config_errors():
    with pytest.raises(ValueError, match="horizontal_damping_ratio"):
        NavigatorConfig(horizontal_damping="feedback", horizontal_damping_ratio=-0.1)
    with pytest.raises(ValueError, match="horizontal_damping_gain"):
        NavigatorConfig(horizontal_damping="forward", horizontal_damping_gain=-1.0)
    with pytest.raises(ValueError, match="horizontal_damping must be one of"):
        NavigatorConfig(horizontal_damping="lead")
    with pytest.raises(ValueError, match="horizontal_damping.*NED"):
        NavigatorConfig(horizontal_damping="feedback", nav_frame="eci")
    motion = Stationary.from_deg(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = np.arange(11) / 10.0
    with pytest.raises(ValueError, match="horizontal_damping='feedback' needs .*v_ext"):
        navigate(motion.imu_increments(t), motion.pva(0.0),
                 NavigatorConfig(horizontal_damping="feedback"))
