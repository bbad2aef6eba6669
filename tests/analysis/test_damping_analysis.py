"""Closed forms of the damped Schuler loop (strapdown.analysis.damping)."""
import numpy as np
import pytest
from matplotlib.figure import Figure

from strapdown.analysis.damping import (SchulerLoop, loop_from_ratio, plot_damping,
                                        simulate_damping, steady_tilt, steady_tilt_table)

W0 = 1.24e-3
G = 9.78


def _rk4(loop, t, x0, u):
    a, b = loop._matrices()
    x = np.array(x0, float)
    out = [x.copy()]
    for h in np.diff(t):
        f = lambda y: a @ y + b @ u  # noqa: E731
        k1 = f(x); k2 = f(x + h / 2 * k1); k3 = f(x + h / 2 * k2); k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return np.array(out)


@pytest.mark.parametrize("mode", ["off", "feedback", "forward"])
def test_transient_solves_the_loop(mode):
    loop = loop_from_ratio(mode, 0.4, W0, G)
    t = np.linspace(0.0, 20000.0, 4001)
    th = loop.transient(t, dv0=0.5, beta0=1e-5, accel_bias=1e-3, gyro_drift=5e-8)
    ref = _rk4(loop, t, [0.0, 0.5, 1e-5], np.array([1e-3, 5e-8]))
    got = th[["dx", "dv", "beta"]].to_numpy()
    for c in range(3):  # per column: the scales differ by 10 orders of magnitude
        np.testing.assert_allclose(got[:, c], ref[:, c], rtol=1e-6,
                                   atol=1e-9 * np.abs(ref[:, c]).max())


def test_damping_ratio_and_undamped_oscillation():
    assert loop_from_ratio("feedback", 0.3, W0).zeta == pytest.approx(0.3)
    assert loop_from_ratio("forward", 0.3, W0).zeta == pytest.approx(0.3)
    off = SchulerLoop(W0, G)
    t = np.linspace(0, 4 * np.pi / W0, 2001)
    dv = off.transient(t, dv0=1.0)["dv"].to_numpy()
    np.testing.assert_allclose(dv, np.cos(W0 * t), atol=1e-9)  # amplitude kept
    on = loop_from_ratio("feedback", 0.3, W0)
    assert on.peak_ratio() == pytest.approx(np.exp(-0.3 * np.pi / np.sqrt(1 - 0.09)))


@pytest.mark.parametrize("mode", ["feedback", "forward"])
def test_steady_state_is_the_final_value(mode):
    loop = loop_from_ratio(mode, 0.7, W0, G)
    eps, b = 5e-8, 1e-3
    th = loop.transient([40.0 / (0.7 * W0)], accel_bias=b, gyro_drift=eps)
    ss = loop.steady_state(b, eps)
    assert th["beta"].iloc[-1] == pytest.approx(ss["beta"], rel=1e-6)
    assert th["dv"].iloc[-1] == pytest.approx(-G / W0 ** 2 * eps, rel=1e-6)
    gain = loop.k_v if mode == "feedback" else loop.k_f
    assert ss["beta"] == pytest.approx(steady_tilt(gain, eps, W0, mode, accel_bias=b, g=G))
    # DC gain of beta/eps: k_v / w0^2
    num, den = loop.transfer_functions()["beta/eps"]
    assert np.polyval(num, 0) / np.polyval(den, 0) == pytest.approx(loop.k_v / W0 ** 2)


def test_steady_tilt_grows_with_feedback_gain_not_forward():
    tab = steady_tilt_table([0.1, 0.5, 1.0], 5e-8, W0)
    assert np.all(np.diff(tab["feedback_arcsec"]) > 0)
    np.testing.assert_allclose(tab["feedback_arcsec"], 2 * tab["zeta"] * 5e-8 / W0
                               * 180 / np.pi * 3600)
    assert np.all(tab["forward_arcsec"] == 0.0)
    # forward link: only a drift ramp leaves a steady tilt, eps' / w0^2
    assert steady_tilt(10.0, 0.0, W0, "forward", drift_rate=1e-12) == pytest.approx(
        1e-12 / W0 ** 2)


def test_bad_gain_errors():
    with pytest.raises(ValueError, match="gain"):
        SchulerLoop(W0, G, k_v=-1e-3)
    with pytest.raises(ValueError, match="gain"):
        steady_tilt(-1.0, 1e-8, W0)
    with pytest.raises(ValueError, match="zeta"):
        loop_from_ratio("feedback", -0.2, W0)


def test_simulation_and_figure():
    r = simulate_damping(zeta=0.5, duration=3600.0, rate=2.0, channel="east", dv0=0.5)
    assert set(r["errors"].columns) >= {"dv_off", "dv_feedback", "dv_forward"}
    fig = plot_damping(r)
    assert isinstance(fig, Figure)
