"""Tests of strapdown.imu.transfer_function against the continuous responses (scipy.signal)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from strapdown.imu.transfer_function import TransferFunction


def test_thesis_gyro_transfer_function_levels():
    tf = TransferFunction.thesis_gyro()
    f = np.linspace(0.01, 200.0, 400_001)
    mag = np.abs(signal.freqs(tf.num, tf.den, worN=2 * np.pi * f)[1])
    np.testing.assert_allclose(mag.max(), 1.3, atol=1e-5)
    h40 = abs(signal.freqs(tf.num, tf.den, worN=[2 * np.pi * 40.0])[1][0])
    np.testing.assert_allclose(h40, 0.707, atol=5e-4)
    np.testing.assert_allclose(h40, math.sqrt(0.5), rtol=1e-9)
    # it is the product of a second-order oscillatory link and a correcting link
    poles = np.roots(tf.den)
    assert np.sum(np.abs(poles.imag) > 1e-6) == 2 and np.all(poles.real < 0)
    assert len(np.roots(tf.num)) == 1
    np.testing.assert_allclose(tf.num[-1] / tf.den[-1], 1.0, rtol=1e-12)  # unit static gain


@pytest.mark.parametrize("rate", [1000.0, 2000.0])
def test_discrete_filter_matches_continuous(rate):
    tf = TransferFunction.thesis_gyro()
    b, a = tf.discretize(rate)
    f = np.array([1.0, 10.0, 40.0, 100.0])
    hc = signal.freqs(tf.num, tf.den, worN=2 * np.pi * f)[1]
    hd = signal.freqz(b, a, worN=f, fs=rate)[1]
    # bilinear with prewarping at 40 Hz: exact at 40 Hz, frequency-warped elsewhere
    np.testing.assert_allclose(hd[2], hc[2], rtol=1e-9)
    c = 2 * np.pi * 40 / (2 * rate * np.tan(np.pi * 40 / rate))
    f_warp = c * rate / np.pi * np.tan(np.pi * f / rate)
    np.testing.assert_allclose(hd, signal.freqs(tf.num, tf.den, worN=2 * np.pi * f_warp)[1],
                               rtol=1e-9)
    tol = 3.0 * np.abs(f_warp - f) / f + 1e-9  # gain/phase error from the warping
    assert np.all(np.abs(hd - hc) / np.abs(hc) <= tol)
    assert np.max(np.abs(hd - hc) / np.abs(hc)) < (0.03 if rate >= 2000 else 0.05)
    np.testing.assert_allclose(np.angle(hd), np.angle(hc), atol=0.03)


def test_butterworth_and_configured_transfer_function():
    tf = TransferFunction.butterworth(262.0, 2)
    h = abs(tf.response(262.0)[0])
    np.testing.assert_allclose(h, math.sqrt(0.5), rtol=1e-9)
    b, a = tf.discretize(2000.0)
    np.testing.assert_allclose(abs(signal.freqz(b, a, worN=[262.0], fs=2000.0)[1][0]),
                               math.sqrt(0.5), rtol=1e-9)
    with pytest.raises(ValueError, match="stable"):
        TransferFunction((1.0,), (1.0, -1.0))
