"""Tests of strapdown.imu.triad: the parameters of one triad and their Allan deviation."""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.imu.noise_processes import GM_ALLAN_PEAK_TAU
from strapdown.imu.triad import TriadErrors

DEG = math.pi / 180.0


def test_bias_instability_gauss_markov_peaks_at_the_flicker_floor():
    b, tau = 0.5 * DEG / 3600, 100.0
    triad = TriadErrors.from_bias_instability(b, tau)
    T = np.linspace(50, 600, 5501)
    adev = triad.allan_deviation(T)[:, 0]
    np.testing.assert_allclose(adev.max(), 0.664 * b, rtol=1e-6)
    np.testing.assert_allclose(T[np.argmax(adev)], GM_ALLAN_PEAK_TAU * tau, atol=0.2)
    assert triad.flicker_tau.size == 0 and np.all(triad.bias_instability == 0)


def test_flicker_parameters_are_checked():
    for bad in ((1.0, 5.0), (0.0, 10.0), (1.0, math.inf), (3.0,)):
        with pytest.raises(ValueError, match="bias_instability_range"):
            TriadErrors(bias_instability=1e-6, bias_instability_range=bad)
    with pytest.raises(ValueError, match="bias_instability must be >= 0"):
        TriadErrors(bias_instability=-1e-6)
    t = TriadErrors.from_bias_instability([1e-6, 2e-6, 0.0], bias_instability_range=(1, 1e3))
    assert t.bias_instability_range == (1.0, 1e3) and t.flicker_sigma.shape[1] == 3
    assert np.all(t.flicker_sigma[:, 2] == 0) and np.all(t.gm_sigma == 0)
