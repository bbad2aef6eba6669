"""Tests of strapdown.diagnostics.parity: false-alarm rate, detection, isolation, exclusion."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.faults import Fault, inject
from strapdown.diagnostics.parity import ParityDetector

SIGMA = 0.01
FS = 100.0


def _motion(k, rng):
    t = np.arange(k) / FS
    x = np.column_stack([np.sin(0.7 * t), 0.5 * np.cos(1.3 * t), 0.2 + 0.1 * t])
    return t, x


@pytest.mark.parametrize("sigma", [SIGMA, np.array([1.0, 2.0, 0.5, 1.0, 3.0, 1.5]) * SIGMA])
def test_false_alarm_frequency_matches_pfa(sigma):
    # 10^6 fault-free samples, pfa = 1e-3, window 10. The tests at consecutive samples share
    # 9 of 10 samples (correlated), so the count uses only non-overlapping windows (every
    # 10th test): 10^5 independent Bernoulli(pfa) trials, checked against the two-sided
    # 99.9 % binomial interval. The mean over all (correlated) tests is unbiased too and is
    # checked with a looser bound.
    rng = np.random.default_rng(2024)
    b = RedundantBlock.from_preset("cone6")
    k, window, pfa = 1_000_000, 10, 1e-3
    t, x = _motion(k, rng)
    m = b.simulate(x, sigma, rng)
    det = ParityDetector(b, sigma, pfa=pfa, window=window)
    assert det.threshold == pytest.approx(stats.chi2.ppf(1 - pfa, 3 * window), rel=1e-9)
    res = det.run(t, m)
    assert np.isnan(res.statistic[: window - 1]).all() and not res.alarm[: window - 1].any()
    independent = res.alarm[window - 1::window]
    trials, hits = independent.size, int(independent.sum())
    lo, hi = stats.binom.ppf([0.0005, 0.9995], trials, pfa)
    assert lo <= hits <= hi, (hits, trials * pfa, lo, hi)
    overall = res.alarm[window - 1:].mean()
    assert 0.6 * pfa < overall < 1.5 * pfa
    # Under no fault the whitened parity is N(0, I) and the statistic χ²(30): mean 30.
    assert np.nanmean(res.statistic) == pytest.approx(3 * window, rel=0.005)


@pytest.mark.parametrize("sensor", range(6))
def test_bias_step_detected_and_isolated_on_each_sensor_of_cone6(sensor):
    # Bias 6σ. For cone6 |v_j|² = (n-3)/n = 1/2, so once the window is full the
    # non-centrality is N b² |v_j|²/σ² = 10·36/2 = 180 against a threshold of
    # chi2.isf(1e-6, 30) - 30 = 52 above the mean: detection within a few samples.
    rng = np.random.default_rng(100 + sensor)
    b = RedundantBlock.from_preset("cone6")
    det = ParityDetector(b, SIGMA, pfa=1e-6, window=10)
    k, trials = 1500, 10
    delays, iso_ok, iso_all, first_ok = [], 0, 0, 0
    for trial in range(trials):
        t, x = _motion(k, rng)
        m = b.simulate(x, SIGMA, rng)
        i0 = 700 + 13 * trial
        mf = inject(t, m, [Fault("bias", sensor, t0=t[i0], magnitude=6 * SIGMA)], rng)
        res = det.run(t, mf)
        assert res.first_alarm_time is not None
        assert res.first_alarm_time >= t[i0], "false alarm before the fault"
        delay = int(round((res.first_alarm_time - t[i0]) * FS))
        delays.append(delay)
        # At the first alarm only a few faulty samples are in the window and neighbouring
        # cone sensors have |cos(v_i, v_j)| = 2/3: ~93 % correct (measured over 600 runs);
        # the persistent (majority) isolation used for exclusion is correct in all runs.
        first_ok += int(res.first_isolated_sensor == sensor)
        k_ex, excluded = det.exclusion(res)
        assert excluded == sensor and i0 < k_ex <= i0 + 15
        iso = res.isolated[res.alarm]
        iso_ok += int(np.sum(iso == sensor))
        iso_all += iso.size
    assert max(delays) <= 10 and np.mean(delays) <= 6, delays
    assert iso_ok / iso_all >= 0.99
    assert first_ok >= 7


def test_exclusion_restores_fault_free_accuracy():
    rng = np.random.default_rng(5)
    b = RedundantBlock.from_preset("cone6")
    det = ParityDetector(b, SIGMA, pfa=1e-6, window=10)
    k, i0, bad = 20_000, 5000, 4
    t, x = _motion(k, rng)
    m = b.simulate(x, SIGMA, rng)
    mf = inject(t, m, [Fault("bias", bad, t0=t[i0], magnitude=6 * SIGMA)], rng)
    res = det.run(t, mf)
    x_est, healthy = det.exclude_and_reconfigure(t, mf, res)
    k_ex = int(np.argmax(~healthy[:, bad]))
    assert i0 < k_ex <= i0 + 20  # detection delay + majority confirmation (6 of 10)
    assert healthy[:k_ex].all() and not healthy[k_ex:, bad].any()
    assert healthy[:, [0, 1, 2, 3, 5]].all()
    # Error after exclusion: RMS per axis matches the fault-free 5-sensor LS covariance
    # σ² diag((H_s^T H_s)^-1) and the all-sensor estimate is visibly biased without exclusion.
    hs = b.H[np.arange(6) != bad]
    expected = SIGMA * np.sqrt(np.diag(np.linalg.inv(hs.T @ hs)))
    err = x_est[k_ex:] - x[k_ex:]
    np.testing.assert_allclose(np.sqrt((err ** 2).mean(axis=0)), expected, rtol=0.05)
    assert np.abs(err.mean(axis=0)).max() < 3 * expected.max() / np.sqrt(err.shape[0]) * 3
    naive = b.estimate(mf)[k_ex:] - x[k_ex:]
    assert np.abs(naive.mean(axis=0)).max() > 10 * np.abs(err.mean(axis=0)).max()
    # before the fault: the all-sensor estimate
    np.testing.assert_allclose(x_est[:i0], b.estimate(mf[:i0]), atol=1e-15)


def test_two_successive_faults_are_both_excluded():
    # 6 -> 5 sensors: the reduced block (n - 3 = 2) still isolates; 5 -> 4 stops monitoring.
    rng = np.random.default_rng(8)
    b = RedundantBlock.from_preset("cone6")
    det = ParityDetector(b, SIGMA, pfa=1e-6, window=10)
    k = 12_000
    t, x = _motion(k, rng)
    m = b.simulate(x, SIGMA, rng)
    faults = [Fault("bias", 1, t0=t[3000], magnitude=8 * SIGMA),
              Fault("ramp", 4, t0=t[7000], magnitude=0.5 * SIGMA * FS / 100)]
    mf = inject(t, m, faults, rng)
    x_est, healthy = det.exclude_and_reconfigure(t, mf)
    assert healthy[:3000].all()
    assert not healthy[3050:, 1].any() and not healthy[-1, 4]
    assert healthy[:7000, 4].all()
    assert healthy[:, [0, 2, 3, 5]].all()
    err = x_est[-2000:] - x[-2000:]
    assert np.sqrt((err ** 2).mean()) < 2 * SIGMA


def test_four_sensors_detect_but_do_not_isolate():
    rng = np.random.default_rng(9)
    b = RedundantBlock.from_preset("triad_skew")
    det = ParityDetector(b, SIGMA, pfa=1e-6, window=10)
    assert not det.isolable.any()
    t, x = _motion(3000, rng)
    mf = inject(t, b.simulate(x, SIGMA, rng), [Fault("bias", 0, t0=t[1000], magnitude=0.1)])
    res = det.run(t, mf)
    assert res.first_alarm_time is not None and res.first_alarm_time >= t[1000]
    assert (res.isolated == -1).all() and res.first_isolated_sensor is None
    x_est, healthy = det.exclude_and_reconfigure(t, mf, res)
    assert healthy.all()


@pytest.mark.parametrize("kind,mag", [("loss", 0.0), ("stuck", 0.0), ("noise", 0.1),
                                      ("scale", 0.1)])
def test_other_fault_kinds_are_isolated(kind, mag):
    rng = np.random.default_rng(12)
    b = RedundantBlock.from_preset("two_triads")
    det = ParityDetector(b, SIGMA, pfa=1e-6, window=10)
    t, x = _motion(4000, rng)
    mf = inject(t, b.simulate(x, SIGMA, rng), [Fault(kind, 2, t0=t[1000], magnitude=mag)], rng)
    res = det.run(t, mf)
    assert res.first_alarm_time is not None and res.first_alarm_time >= t[1000]
    _, healthy = det.exclude_and_reconfigure(t, mf, res)
    assert not healthy[-1, 2] and healthy[:, [0, 1, 3, 4, 5]].all()


def test_detector_validation():
    b = RedundantBlock.from_preset("cone6")
    with pytest.raises(ValueError, match="pfa"):
        ParityDetector(b, SIGMA, pfa=0.0)
    with pytest.raises(ValueError, match="window"):
        ParityDetector(b, SIGMA, window=0)
    with pytest.raises(ValueError, match="sigma"):
        ParityDetector(b, [SIGMA] * 5)
    det = ParityDetector(b, SIGMA)
    with pytest.raises(ValueError, match="6 columns"):
        det.run(np.arange(3.0), np.zeros((3, 5)))


def test_mean_test_detects_a_small_bias_sooner_and_keeps_its_false_alarm_rate():
    """A bias of 1.3 σ per sample on one cone6 sensor, window 100: the mean (bias GLR) test,
    |Σ p|²/N ~ χ²(3), alarms within about a window; the energy test, Σ|p|² ~ χ²(300), hardly
    moves (the bias adds N b² |v_j|² ≈ 85 to a statistic with spread √600 ≈ 24 and a
    threshold ~ 128 above its mean). Fault-free, the mean test's alarm frequency on
    non-overlapping windows matches its design pfa (binomial 99.9 % interval)."""
    rng = np.random.default_rng(11)
    block = RedundantBlock.from_preset("cone6")
    k = 60_000
    t = np.arange(k) * 0.01
    m = block.simulate(np.zeros((k, 3)), 1.0, rng)
    mf = inject(t, m, [Fault("bias", 2, 300.0, 1.3)], rng)
    first = {}
    for test in ("energy", "mean", "both"):
        det = ParityDetector(block, 1.0, pfa=1e-6, window=100, test=test)
        res = det.run(t, mf)
        first[test] = res.first_alarm_time
        if test != "energy":
            assert res.first_alarm_time is not None and res.first_alarm_time - 300.0 < 1.5
            assert res.first_isolated_sensor == 2
    assert first["energy"] is None or first["energy"] - 300.0 > 5 * (first["mean"] - 300.0)
    pfa = 1e-3
    det = ParityDetector(block, 1.0, pfa=pfa, window=10, test="mean")
    n_tests = 0
    n_alarm = 0
    for seed in range(3):
        mm = block.simulate(np.zeros((300_000, 3)), 1.0, np.random.default_rng(100 + seed))
        a = det.run(np.arange(len(mm)) * 0.01, mm).alarm[9::10]     # non-overlapping windows
        n_tests += a.size
        n_alarm += int(a.sum())
    lo, hi = stats.binom.ppf([0.0005, 0.9995], n_tests, pfa)
    assert lo <= n_alarm <= hi, (n_alarm, n_tests * pfa)
