"""Tests of strapdown.imu.model against closed forms and statistics (seeded)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

import strapdown.imu.model as imu_model
import strapdown.imu.triad_simulation as triad_simulation
from strapdown.analysis.allan_variance import allan_deviation
from strapdown.imu.model import ImuModel
from strapdown.imu.transfer_function import TransferFunction
from strapdown.imu.triad import TriadErrors

DEG = math.pi / 180.0
IDEAL = TriadErrors()


def gyro_only(rate: float = 100.0, **kw) -> ImuModel:
    return ImuModel(TriadErrors(**kw), IDEAL, rate)


def accel_only(rate: float = 100.0, **kw) -> ImuModel:
    return ImuModel(IDEAL, TriadErrors(**kw), rate)


def zeros(n: int) -> np.ndarray:
    return np.zeros((n, 3))


# ------------------------------------------------------------ stochastic terms
def test_gauss_markov_variance_and_correlation_time():
    sigma, tau, rate = 2e-4, 0.5, 100.0
    model = gyro_only(rate, gm_sigma=sigma, gm_tau=tau)
    n = 400_000  # 4000 s = 8000 tau
    y, _ = model.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(11))
    var = y.var(axis=0)
    np.testing.assert_allclose(var, sigma**2, rtol=0.08)
    lag = int(round(tau * rate))
    yc = y - y.mean(axis=0)
    rho = (yc[lag:] * yc[:-lag]).mean(axis=0) / var
    np.testing.assert_allclose(rho, math.exp(-1.0), atol=0.04)
    rho1 = (yc[1:] * yc[:-1]).mean(axis=0) / var
    np.testing.assert_allclose(rho1, math.exp(-1.0 / (tau * rate)), atol=2e-3)
    # driving intensity of the parametrization: q = 2 sigma^2 / tau
    np.testing.assert_allclose(model.gyro.gm_driving, sigma * math.sqrt(2 / tau), rtol=1e-12)


def test_gauss_markov_infinite_tau_is_random_walk_not_white():
    k, rate, n, runs = 3e-3, 100.0, 1001, 200
    model = gyro_only(rate, gm_driving=k, gm_tau=math.inf)
    finals = []
    for r in range(runs):
        y, _ = model.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(1000 + r))
        finals.append(y[[0, 250, 500, 1000]])
    b = np.array(finals)  # (runs, 4 times, 3 axes)
    assert np.all(b[:, 0] == 0.0)  # the walk starts at zero
    times = np.array([0.0, 2.5, 5.0, 10.0])
    var = (b**2).mean(axis=(0, 2))  # 600 realizations per time
    np.testing.assert_allclose(var[1:], k**2 * times[1:], rtol=0.15)
    slope = np.polyfit(times, var, 1)[0]
    np.testing.assert_allclose(slope, k**2, rtol=0.12)
    with pytest.raises(ValueError, match="random walk"):
        TriadErrors(gm_sigma=1e-3, gm_tau=math.inf)


def test_random_walk_term_variance_grows_linearly():
    k, rate, n, runs = 2e-3, 50.0, 501, 150
    model = accel_only(rate, random_walk=k)
    ends = []
    for r in range(runs):
        _, a = model.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(r))
        ends.append(a[[250, 500]])
    var = (np.array(ends) ** 2).mean(axis=(0, 2))
    np.testing.assert_allclose(var, k**2 * np.array([5.0, 10.0]), rtol=0.15)


@pytest.mark.parametrize("rate", [100.0, 2000.0])
def test_white_noise_on_increments_and_rates(rate):
    n_arw = 0.15 * DEG / 60.0
    n_vrw = 0.07 / 60.0
    model = ImuModel(TriadErrors(white_noise=n_arw), TriadErrors(white_noise=n_vrw), rate)
    n = 200_000
    dt = 1.0 / rate
    g, a = model.apply(None, zeros(n), zeros(n), "increments", rng=np.random.default_rng(5))
    assert np.all(g[0] == 0.0) and np.all(a[0] == 0.0)
    np.testing.assert_allclose(g[1:].std(axis=0), n_arw * math.sqrt(dt), rtol=0.01)
    np.testing.assert_allclose(a[1:].std(axis=0), n_vrw * math.sqrt(dt), rtol=0.01)
    rho = (g[2:] * g[1:-1]).mean(axis=0) / g[1:].var(axis=0)
    assert np.all(np.abs(rho) < 0.01)
    gr, _ = model.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(5))
    np.testing.assert_allclose(gr.std(axis=0), n_arw / math.sqrt(dt), rtol=0.01)


def test_bias_terms_on_increments_are_integrated():
    # fixed bias and a ramping random walk: increments = trapezoid of the bias
    rate, n = 10.0, 50
    dt = 1 / rate
    model = gyro_only(rate, bias=[1e-3, -2e-3, 0.0])
    g, _ = model.apply(None, zeros(n), zeros(n), "increments", rng=np.random.default_rng(0))
    np.testing.assert_allclose(g[1:], np.tile([1e-3 * dt, -2e-3 * dt, 0.0], (n - 1, 1)),
                               rtol=1e-12, atol=1e-20)
    for kw in ({"random_walk": 1e-3}, {"gm_sigma": 1e-3, "gm_tau": 2.0},
               {"gm_driving": 1e-3, "gm_tau": math.inf}, {"bias_instability": 1e-3}):
        m = gyro_only(rate, **kw)
        gi, _ = m.apply(None, zeros(n), zeros(n), "increments", rng=np.random.default_rng(3))
        gr, _ = m.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(3))
        # same streams: the increment is the trapezoid of the sampled process
        np.testing.assert_allclose(gi[1:], 0.5 * (gr[1:] + gr[:-1]) * dt, rtol=1e-12,
                                   atol=1e-18)
        assert np.std(np.diff(gr[:, 0])) > 0


def test_turn_on_bias_is_constant_within_a_run_and_varies_between_runs():
    model = accel_only(100.0, bias_turn_on=1e-3)
    runs = [model.apply(None, zeros(20), zeros(20), "rates", rng=np.random.default_rng(s))[1]
            for s in range(400)]
    for a in runs[:5]:
        assert np.all(a == a[0])
    first = np.array([a[0] for a in runs])
    np.testing.assert_allclose(first.std(axis=0), 1e-3, rtol=0.15)


# ------------------------------------------------------------ quantization
@pytest.mark.parametrize("output", ["increments", "rates"])
def test_quantization_residual_bounded_by_one_lsb(output):
    rate, n, lsb = 1000.0, 20_000, 1e-5
    dt = 1 / rate
    t = np.arange(n) * dt
    w = np.stack([0.3 * np.sin(2 * np.pi * 1.3 * t), 0.0133 + 0 * t, -0.2 * np.cos(7 * t)], axis=1)
    inc = np.zeros((n, 3))
    inc[1:] = 0.5 * (w[1:] + w[:-1]) * dt
    model = gyro_only(rate, quantization=lsb)
    g, _ = model.apply(t, inc, zeros(n), "increments", rng=np.random.default_rng(2),
                       output=output)
    q = g * dt if output == "rates" else g
    q[0] = 0.0
    np.testing.assert_allclose(q / lsb, np.round(q / lsb), atol=1e-6)  # multiples of the LSB
    assert np.max(np.abs(q[1:] - inc[1:])) < lsb
    cum_err = np.cumsum(q - inc, axis=0)
    assert np.max(np.abs(cum_err)) < lsb
    # the carried residual matters: plain rounding would drift on the constant axis
    plain = np.cumsum(lsb * np.round(inc / lsb) - inc, axis=0)
    assert np.max(np.abs(plain[:, 1])) > 10 * lsb


# ------------------------------------------------------------ bandwidth


@pytest.mark.parametrize("f0", [1.0, 10.0, 40.0, 100.0])
def test_bandwidth_applied_by_model(f0):
    rate = 2000.0
    tf = TransferFunction.thesis_gyro()
    model = gyro_only(rate, bandwidth=tf)
    n = 8000
    t = np.arange(n) / rate
    w = np.zeros((n, 3))
    w[:, 0] = np.sin(2 * np.pi * f0 * t)
    w[:, 1] = 0.3  # constant: steady state from the first sample
    y, _ = model.apply(t, w, zeros(n), "rates", rng=np.random.default_rng(0))
    np.testing.assert_allclose(y[:, 1], 0.3, rtol=1e-10)
    sl = slice(n // 2, n)
    basis = np.stack([np.sin(2 * np.pi * f0 * t[sl]), np.cos(2 * np.pi * f0 * t[sl])], axis=1)
    coef = np.linalg.lstsq(basis, y[sl, 0], rcond=None)[0]
    h_meas = coef[0] + 1j * coef[1]
    b, a = model.discrete_filters()["gyro"]
    hd = signal.freqz(b, a, worN=[f0], fs=rate)[1][0]
    hc = signal.freqs(tf.num, tf.den, worN=[2 * np.pi * f0])[1][0]
    np.testing.assert_allclose(h_meas, hd, rtol=1e-6, atol=1e-9)
    assert abs(h_meas - hc) / abs(hc) < 0.03


# ------------------------------------------------------------ deterministic errors
def test_misalignment_gives_thesis_cross_axis_readings():
    al = np.array([2e-3, -1e-3, 3e-3])
    be = np.array([-4e-3, 5e-3, 1e-3])
    model = gyro_only(100.0, misalignment_alpha=al, misalignment_beta=be)
    ux, uy, uz = np.eye(3)
    # independent construction of the tilted axes (module docstring geometry)
    e_x = np.cos(be[0]) * (np.cos(al[0]) * ux + np.sin(al[0]) * uy) + np.sin(be[0]) * uz
    e_y = np.cos(be[1]) * (np.cos(al[1]) * uy + np.sin(al[1]) * uz) + np.sin(be[1]) * ux
    e_z = np.cos(be[2]) * (np.cos(al[2]) * uz + np.sin(al[2]) * ux) + np.sin(be[2]) * uy
    for e in (e_x, e_y, e_z):
        np.testing.assert_allclose(np.linalg.norm(e), 1.0, rtol=1e-15)
    w = np.array([[0.7, 0.0, 0.0], [0.0, -0.4, 0.0], [0.0, 0.0, 1.1], [0.3, -0.2, 0.5]])
    y, _ = model.apply(None, w, zeros(4), "rates", rng=np.random.default_rng(0))
    expect = np.stack([w @ e_x, w @ e_y, w @ e_z], axis=1)
    np.testing.assert_allclose(y, expect, rtol=1e-14, atol=1e-17)
    # rotation about x only: the y and z readings are the tilt angles times w_x (1st order)
    wx = 0.7
    np.testing.assert_allclose(y[0, 1], be[1] * wx, rtol=1e-5)
    np.testing.assert_allclose(y[0, 2], al[2] * wx, rtol=1e-5)
    # plus a general cross-coupling matrix
    c = np.array([[1e-4, 2e-3, 0.0], [0.0, 0.0, -1e-3], [5e-4, 0.0, 0.0]])
    y2, _ = gyro_only(100.0, cross_coupling=c).apply(None, w, zeros(4), "rates",
                                                     rng=np.random.default_rng(0))
    np.testing.assert_allclose(y2, w @ (np.eye(3) + c).T, rtol=1e-14, atol=1e-17)


def test_scale_factor_linear_asymmetric_quadratic():
    k, asym, quad = 300e-6, 50e-6, 2e-4
    model = accel_only(100.0, scale_factor=k, scale_factor_asymmetry=asym,
                       scale_factor_quadratic=quad)
    f = np.array([[2.0, -2.0, 0.0], [-9.0, 9.0, 1e-3]])
    _, y = model.apply(None, zeros(2), f, "rates", rng=np.random.default_rng(0))
    expect = np.where(f > 0, f * (1 + k + asym), f * (1 + k - asym)) + quad * f**2
    np.testing.assert_allclose(y, expect, rtol=1e-15, atol=1e-18)
    np.testing.assert_allclose(y[0, 0] + y[0, 1], 2 * 2.0 * asym + 2 * quad * 4.0, rtol=1e-9)


def test_saturation_clips():
    rate = 100.0
    model = gyro_only(rate, measurement_range=[5.0, 5.0, 1.0])
    w = np.array([[10.0, -10.0, 0.5], [4.0, -7.0, -3.0]])
    y, _ = model.apply(None, w, zeros(2), "rates", rng=np.random.default_rng(0))
    np.testing.assert_array_equal(y, [[5.0, -5.0, 0.5], [4.0, -5.0, -1.0]])
    inc = np.vstack([np.zeros(3), w]) / rate
    yi, _ = model.apply(None, inc, zeros(3), "increments", rng=np.random.default_rng(0))
    np.testing.assert_allclose(yi[1:] * rate, [[5.0, -5.0, 0.5], [4.0, -5.0, -1.0]], rtol=1e-14)


def test_lever_arm_centripetal_for_constant_rate():
    rate, n = 200.0, 10
    r = np.array([[0.05, 0.01, -0.02], [-0.03, 0.04, 0.0], [0.0, 0.02, 0.06]])
    model = accel_only(rate, lever_arms=r)
    w = np.array([0.3, -0.2, 0.5])
    f = np.array([0.1, 0.0, -9.8])
    expect = np.array([f[i] + np.cross(w, np.cross(w, r[i]))[i] for i in range(3)])
    _, a = model.apply(None, np.tile(w, (n, 1)), np.tile(f, (n, 1)), "rates",
                       rng=np.random.default_rng(0))
    np.testing.assert_allclose(a, np.tile(expect, (n, 1)), rtol=1e-14, atol=1e-16)
    dt = 1 / rate
    gi = np.tile(w * dt, (n, 1))
    ai = np.tile(f * dt, (n, 1))
    gi[0] = ai[0] = 0.0
    _, a_inc = model.apply(None, gi, ai, "increments", rng=np.random.default_rng(0))
    np.testing.assert_allclose(a_inc[1:], np.tile(expect * dt, (n - 1, 1)), rtol=1e-13,
                               atol=1e-18)


def test_lever_arm_tangential_for_angular_acceleration():
    rate, n, alpha = 100.0, 50, 0.8
    t = np.arange(n) / rate
    r = np.array([[0.1, 0.2, 0.0], [0.3, -0.1, 0.0], [0.0, 0.05, 0.1]])
    w = np.zeros((n, 3))
    w[:, 2] = alpha * t  # spin-up about z
    model = accel_only(rate, lever_arms=r)
    _, a = model.apply(t, w, zeros(n), "rates", rng=np.random.default_rng(0))
    wdot = np.array([0.0, 0.0, alpha])
    expect = np.array([[(np.cross(wdot, r[i]) + np.cross(wk, np.cross(wk, r[i])))[i]
                        for i in range(3)] for wk in w])
    np.testing.assert_allclose(a, expect, rtol=1e-10, atol=1e-14)


def test_g_sensitivity_and_temperature():
    rate, n = 100.0, 5
    gs = np.array([[1e-5, 0.0, 2e-6], [0.0, -1e-5, 0.0], [0.0, 3e-6, 1e-5]])
    model = ImuModel(TriadErrors(g_sensitivity=gs, bias_temperature=1e-6,
                                 scale_factor_temperature=2e-5), IDEAL, rate,
                     reference_temperature=20.0)
    w = np.tile([0.1, -0.2, 0.3], (n, 1))
    f = np.tile([0.0, 1.0, -9.8], (n, 1))
    y, _ = model.apply(None, w, f, "rates", rng=np.random.default_rng(0), temperature=30.0)
    # the g-sensitivity term is part of the sensed input, so the scale factor applies to it
    expect = (w[0] + gs @ f[0]) * (1 + 10 * 2e-5) + 10 * 1e-6
    np.testing.assert_allclose(y, np.tile(expect, (n, 1)), rtol=1e-13)
    temp = np.linspace(20.0, 60.0, n)
    y2, _ = model.apply(None, w, f, "rates", rng=np.random.default_rng(0), temperature=temp)
    d = (temp - 20.0)[:, None]
    np.testing.assert_allclose(y2, (w + f @ gs.T) * (1 + 2e-5 * d) + 1e-6 * d, rtol=1e-13)


def test_kind_conversion_and_first_row():
    rate, n = 50.0, 6
    dt = 1 / rate
    w = np.arange(3 * n, dtype=float).reshape(n, 3) * 0.01
    model = ImuModel(IDEAL, IDEAL, rate)
    g, a = model.apply(None, w, w, "rates", rng=np.random.default_rng(0), output="increments")
    np.testing.assert_array_equal(g[0], 0.0)
    np.testing.assert_allclose(g[1:], 0.5 * (w[1:] + w[:-1]) * dt, rtol=1e-14)
    r, _ = model.apply(None, g, a, "increments", rng=np.random.default_rng(0), output="rates")
    np.testing.assert_allclose(r[1:], 0.5 * (w[1:] + w[:-1]), rtol=1e-13)
    with pytest.raises(ValueError, match="sensor rate"):
        model.apply(np.arange(n) * 0.03, w, w, "rates", rng=np.random.default_rng(0))
    with pytest.raises(TypeError):
        model.apply(None, w, w, "rates")


# ------------------------------------------------------------ reproducibility
def test_reproducible_and_seed_dependent(monkeypatch):
    model = ImuModel.from_preset("stim300")
    n = 40_000  # more than two chunks
    dt = model.dt
    g = np.tile([0.1 * dt, 0.0, 0.05 * dt], (n, 1))
    a = np.tile([0.0, 0.0, -9.8 * dt], (n, 1))
    g[0] = a[0] = 0.0
    o1 = model.apply(None, g, a, "increments", rng=np.random.default_rng(42))
    o2 = model.apply(None, g, a, "increments", rng=np.random.default_rng(42))
    o3 = model.apply(None, g, a, "increments", rng=np.random.default_rng(43))
    assert np.array_equal(o1[0], o2[0]) and np.array_equal(o1[1], o2[1])
    assert not np.array_equal(o1[0], o3[0]) and not np.array_equal(o1[1], o3[1])
    # the chunk size does not change the result; a shorter run is a prefix
    monkeypatch.setattr(imu_model, "CHUNK", 1000)
    monkeypatch.setattr(triad_simulation, "CHUNK", 1000)
    o4 = model.apply(None, g, a, "increments", rng=np.random.default_rng(42))
    assert np.array_equal(o1[0], o4[0]) and np.array_equal(o1[1], o4[1])
    o5 = model.apply(None, g[:3000], a[:3000], "increments", rng=np.random.default_rng(42))
    assert np.array_equal(o1[0][:3000], o5[0]) and np.array_equal(o1[1][:3000], o5[1])


def test_switching_a_term_keeps_other_realizations():
    base = ImuModel(TriadErrors(white_noise=1e-4), IDEAL, 100.0)
    more = ImuModel(TriadErrors(white_noise=1e-4, random_walk=1e-5), IDEAL, 100.0)
    y1, _ = base.apply(None, zeros(100), zeros(100), "rates", rng=np.random.default_rng(9))
    y2, _ = more.apply(None, zeros(100), zeros(100), "rates", rng=np.random.default_rng(9))
    assert y1[0, 0] == y2[0, 0]  # row 0: the walk is still zero
    assert not np.array_equal(y1, y2)
    # the flicker components have their own stream: GM + flicker = GM alone + flicker alone
    n = 3000
    kw = {"gm_sigma": 2e-4, "gm_tau": 5.0}
    both = ImuModel(TriadErrors(bias_instability=1e-4, **kw), TriadErrors(bias_instability=1e-3),
                    100.0)
    gm = ImuModel(TriadErrors(**kw), IDEAL, 100.0)
    fl = ImuModel(TriadErrors(bias_instability=1e-4), TriadErrors(bias_instability=1e-3), 100.0)
    runs = [m.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(4))
            for m in (both, gm, fl)]
    np.testing.assert_allclose(runs[0][0], runs[1][0] + runs[2][0], rtol=0, atol=1e-18)
    assert np.array_equal(runs[0][1], runs[2][1])
    assert np.std(runs[2][0]) > 0 and np.std(runs[1][0]) > 0


# ------------------------------------------------------------ Allan relations


def test_flicker_is_linear_between_nodes():
    # at 2000 Hz every flicker component has nodes every L >= 2 samples (L dt <= tau/100 with
    # tau >= 0.1 s), all at even rows: the rate output is linear across every odd row
    model = ImuModel(TriadErrors(bias_instability=1e-5), IDEAL, 2000.0)
    n = 4001
    y, _ = model.apply(None, zeros(n), zeros(n), "rates", rng=np.random.default_rng(8))
    d2 = y[2:] - 2 * y[1:-1] + y[:-2]  # at rows 1 .. n-2
    odd, even = d2[0::2], d2[1::2]
    assert np.max(np.abs(odd)) < 1e-12 * np.max(np.abs(y))
    assert np.min(np.max(np.abs(even), axis=0)) > 1e-6 * np.max(np.abs(y))


def test_simulated_flicker_allan_deviation_matches_theory_within_confidence_intervals():
    # 6 h at 10 Hz of a flicker floor plus white noise (crossing at 20 s); the components
    # with tau >= 20 s are advanced at nodes L dt <= tau/100 apart, up to 1638 s
    b, arw, rate = 1e-5, 3e-5, 10.0
    triad = TriadErrors(bias_instability=b, white_noise=arw)
    model = ImuModel(triad, IDEAL, rate)
    n = 6 * 3600 * 10 + 1
    g, _ = model.apply(None, zeros(n), zeros(n), "increments", rng=np.random.default_rng(2024))
    # from 10 samples on: at T ~ dt the trapezoid of the tau = 0.1 s = dt component is a few
    # per cent off its own Allan variance (module docstring), visible at edf ~ 1e5
    taus = np.logspace(0.0, math.log10((n - 1) / 9 / rate), 31)
    wide = allan_deviation(g[1:], rate, "increments", taus=taus, ci=0.9999)
    mid = allan_deviation(g[1:], rate, "increments", taus=taus, ci=0.99)
    theory = triad.allan_deviation(wide["tau"].to_numpy())
    outside = 0
    for i, ax in enumerate("xyz"):
        th = theory[:, i]
        assert np.all((wide[f"lower_{ax}"] <= th) & (th <= wide[f"upper_{ax}"])), ax
        outside += int(np.sum((th < mid[f"lower_{ax}"]) | (th > mid[f"upper_{ax}"])))
    assert outside <= 0.05 * 3 * len(taus)
    # the floor is there: the rms ADEV over 100 .. 1000 s and the three axes is that of the
    # theory (mostly 0.664 B) within 12 % (its spread over 31 seeds: 2.9 % rms, 6 % max)
    tau = wide["tau"].to_numpy()
    sel = (tau >= 100) & (tau <= 1000)
    measured = np.mean(wide.loc[sel, ["adev_x", "adev_y", "adev_z"]].to_numpy() ** 2)
    np.testing.assert_allclose(math.sqrt(measured / np.mean(theory[sel, 0] ** 2)), 1.0, atol=0.12)
