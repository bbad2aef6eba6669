"""Tests of strapdown.imu.noise_processes against closed forms (autocovariance integrals, the
flicker PSD h_{-1}/f of IEEE 952 Annex C)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate, optimize

from strapdown.imu.noise_processes import (FLICKER_FLOOR, FLICKER_RANGE, GM_ALLAN_PEAK,
                                           GM_ALLAN_PEAK_TAU, flicker_components,
                                           gauss_markov_allan_variance)
from strapdown.imu.triad import TriadErrors

DEG = math.pi / 180.0


def test_gauss_markov_allan_variance_formula_and_peak():
    sigma, tau = 1.7, 3.0

    def avar_numeric(T):  # from the autocovariance R(u) = sigma^2 exp(-u/tau)
        R = lambda u: sigma**2 * math.exp(-u / tau)  # noqa: E731
        var = 2 / T**2 * integrate.quad(lambda u: (T - u) * R(u), 0, T)[0]
        cov = 1 / T**2 * integrate.quad(lambda u: min(u, 2 * T - u) * R(u), 0, 2 * T,
                                        points=[T])[0]
        return var - cov

    for T in (0.01, 0.5, 3.0, 5.7, 40.0):
        np.testing.assert_allclose(gauss_markov_allan_variance(T, sigma, tau), avar_numeric(T),
                                   rtol=1e-7)
    res = optimize.minimize_scalar(lambda T: -avar_numeric(T), bounds=(0.5 * tau, 5 * tau),
                                   method="bounded", options={"xatol": 1e-9})
    np.testing.assert_allclose(res.x / tau, GM_ALLAN_PEAK_TAU, rtol=1e-5)
    np.testing.assert_allclose(math.sqrt(-res.fun) / sigma, GM_ALLAN_PEAK, rtol=1e-8)


@pytest.mark.parametrize("t_range", [FLICKER_RANGE, (0.3, 2.0e4)])
def test_flicker_components_give_a_flat_allan_floor(t_range):
    b = 0.5 * DEG / 3600
    tau, unit, flatness = flicker_components(*t_range)
    lo, hi = t_range
    assert np.all(np.diff(tau) > 0) and tau[0] <= lo / 3 and tau[-1] >= 3 * hi
    # 2 per decade: ratio sqrt(10) between neighbours
    np.testing.assert_allclose(tau[1:] / tau[:-1], math.sqrt(10.0), rtol=1e-9)
    triad = TriadErrors(bias_instability=b, bias_instability_range=t_range)
    np.testing.assert_allclose(triad.flicker_tau, tau)
    np.testing.assert_allclose(triad.flicker_sigma, np.outer(unit, [b, b, b]), rtol=1e-15)
    T = np.logspace(math.log10(lo), math.log10(hi), 301)
    # the sum of the components' Allan variances (closed form, checked against the
    # autocovariance integral above) is the IEEE-952 flicker floor 0.664 B, +-2 %
    avar = (gauss_markov_allan_variance(T[:, None], b * unit[None, :], tau[None, :])).sum(axis=1)
    assert np.max(np.abs(np.sqrt(avar) / (0.664 * b) - 1)) < 0.02
    assert np.max(np.abs(np.sqrt(avar) / (0.664 * b) - 1)) < 1e-3  # what is achieved
    assert flatness < 1e-3 and FLICKER_FLOOR == 0.664
    np.testing.assert_allclose(triad.allan_deviation(T), np.sqrt(avar)[:, None] * [1, 1, 1],
                               rtol=1e-12)
    # independent truth: one-sided PSD of the sum of Lorentzians = h_{-1} / f with the flicker
    # relation sigma_A^2 = 2 ln2 h_{-1} (IEEE 952 Annex C; NIST SP 1065 Table 5)
    f = np.logspace(math.log10(3.0 / (2 * np.pi * hi)), math.log10(0.3 / (2 * np.pi * lo)), 50)
    psd = (4 * (b * unit) ** 2 * tau / (1 + (2 * np.pi * f[:, None] * tau) ** 2)).sum(axis=1)
    h_m1 = (0.664 * b) ** 2 / (2 * math.log(2))
    np.testing.assert_allclose(psd * f / h_m1, 1.0, atol=0.01)
    # outside the range the floor falls off (sqrt(T) below, 1/sqrt(T) above)
    out = np.sqrt(gauss_markov_allan_variance(np.array([[lo / 100], [hi * 100]]), b * unit,
                                              tau).sum(axis=1))
    assert np.all(out < 0.5 * 0.664 * b)
