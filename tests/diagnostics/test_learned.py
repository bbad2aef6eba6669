"""Tests of the learned (MLP) fault detector (SPEC section 8, thesis 3.4)."""
from __future__ import annotations

import sys

import numpy as np
import pytest

pytest.importorskip("sklearn")

from strapdown.diagnostics import learned
from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.evaluate import evaluate, simulate_record
from strapdown.diagnostics.learned import (LearnedDetector, generate_training_data,
                                           window_features)
from strapdown.diagnostics.parity import DetectionResult

SIGMA = 0.01
PFA = 1e-3


@pytest.fixture(scope="module")
def block() -> RedundantBlock:
    return RedundantBlock.from_preset("cone6")


@pytest.fixture(scope="module")
def detector(block: RedundantBlock) -> LearnedDetector:
    # Small training set: ~2 s on two cores, enough for bias steps of a few sigma
    # (4000 windows already pass, but with less margin on the isolation rate).
    return LearnedDetector.train(block, SIGMA, np.random.default_rng(0), n_windows=8000,
                                 n_validation=4000, window=20, pfa=PFA)


def test_training_data_shapes_and_labels(block: RedundantBlock) -> None:
    rng = np.random.default_rng(1)
    X, y = generate_training_data(block, SIGMA, rng, n_windows=600, window=20)
    assert X.shape == (600, learned._n_features(block.n))
    assert np.all(np.isfinite(X))
    assert set(np.unique(y)) <= set(range(block.n + 1))
    # About half the windows are faulty at their last sample (p_fault = 0.5; the
    # onset is never after the last sample, so every faulty draw is labelled faulty).
    assert 0.35 < np.mean(y == 0) < 0.65
    X0, y0 = generate_training_data(block, SIGMA, rng, n_windows=100, p_fault=0.0)
    assert np.all(y0 == 0)


def test_fault_free_features_are_whitened(block: RedundantBlock) -> None:
    # Without fault the window mean of z ~ N(0, 1/W) and the GLR score ~ chi2(1).
    rng = np.random.default_rng(2)
    W, q = 20, block.n - 3
    w = block.simulate(np.zeros((4000 * W, 3)), SIGMA, rng).reshape(4000, W, block.n)
    F = window_features(block, SIGMA, w)
    mean_z = F[:, :q]
    assert np.allclose(mean_z.var(axis=0) * W, 1.0, atol=0.1)
    g_mean = np.expm1(F[:, 3 * q:3 * q + block.n])
    assert np.allclose(g_mean.mean(axis=0), 1.0, atol=0.1)


def test_run_result(detector: LearnedDetector, block: RedundantBlock) -> None:
    t, m = simulate_record(block, SIGMA, 100.0, 200, np.random.default_rng(3))
    res = detector.run(t, m)
    assert isinstance(res, DetectionResult)
    assert res.alarm.shape == (200,) and res.isolated.shape == (200,)
    assert np.all(np.isnan(res.statistic[:19])) and not res.alarm[:19].any()
    assert np.all((res.statistic[19:] >= 0) & (res.statistic[19:] <= 1))
    assert np.all(res.isolated[~res.alarm] == -1)


def test_detects_and_isolates_bias_steps(detector: LearnedDetector,
                                         block: RedundantBlock) -> None:
    df = evaluate({"learned": detector}, block, SIGMA, 100.0,
                  faults={"bias": [3 * SIGMA, 5 * SIGMA]}, n_runs=60,
                  rng=np.random.default_rng(4), fault_free_runs=1, fault_free_samples=1000)
    assert np.all(df["pd"] > 0.9)
    assert np.all(df["isolation_rate_all"] > 0.8)


def test_false_alarm_rate_near_design_target(detector: LearnedDetector,
                                             block: RedundantBlock) -> None:
    rng = np.random.default_rng(5)
    alarmed = decisions = 0
    for _ in range(4):
        t, m = simulate_record(block, SIGMA, 100.0, 15000, rng)
        a = detector.run(t, m).alarm
        alarmed += int(a.sum())
        decisions += a.size - (detector.window - 1)
    p = alarmed / decisions
    # Alarms on overlapping windows come in bursts, so the estimate is noisier than
    # a binomial one; a factor of 4 either way is "near the target".
    assert PFA / 4 < p < 4 * PFA, p


def test_save_load_round_trip(detector: LearnedDetector, block: RedundantBlock,
                              tmp_path) -> None:
    path = detector.save(tmp_path / "cone6.pkl")
    assert (tmp_path / "cone6.pkl.json").exists()
    other = LearnedDetector.load(path, block)
    rng = np.random.default_rng(6)
    t, m = simulate_record(block, SIGMA, 100.0, 300, rng)
    m[150:, 2] += 4 * SIGMA
    a, b = detector.run(t, m), other.run(t, m)
    np.testing.assert_array_equal(a.alarm, b.alarm)
    np.testing.assert_array_equal(a.isolated, b.isolated)
    np.testing.assert_array_equal(a.statistic, b.statistic)
    assert a.threshold == b.threshold and other.window == detector.window


def test_load_for_other_block_raises(detector: LearnedDetector, tmp_path) -> None:
    path = detector.save(tmp_path / "m.pkl")
    # two_triads also has six sensors: the axes, not the count, must be checked.
    with pytest.raises(ValueError, match=r"trained for block 'cone6' \(6 sensors\), not"):
        LearnedDetector.load(path, RedundantBlock.from_preset("two_triads"))
    with pytest.raises(ValueError, match="trained for block 'cone6'"):
        LearnedDetector.load(path, RedundantBlock.from_preset("triad_skew"))


def test_with_pfa_orders_thresholds(detector: LearnedDetector) -> None:
    lo, hi = detector.with_pfa(1e-2), detector.with_pfa(1e-4)
    assert lo.threshold <= detector.threshold <= hi.threshold
    assert detector.pfa == PFA


def test_missing_sklearn_message(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "sklearn", None)
    with pytest.raises(ImportError, match=r"pip install 'strapdown\[diagnostics\]'"):
        LearnedDetector(RedundantBlock.from_preset("cone6"), SIGMA)._build()


def test_unfitted_detector_errors(block: RedundantBlock) -> None:
    with pytest.raises(RuntimeError, match="not fitted"):
        LearnedDetector(block, SIGMA).run(np.arange(30.0), np.zeros((30, block.n)))


def test_isolation_confidence_gate(detector: LearnedDetector, block: RedundantBlock) -> None:
    import copy
    t, m = simulate_record(block, SIGMA, 100.0, 300, np.random.default_rng(7))
    m[150:, 4] += 3 * SIGMA
    strict = copy.copy(detector)
    strict.isolation_confidence = 1.01        # never confident enough
    a, b = detector.run(t, m), strict.run(t, m)
    np.testing.assert_array_equal(a.alarm, b.alarm)     # detection is unchanged
    assert np.all(b.isolated == -1) and b.first_isolated_sensor is None
    assert a.first_isolated_sensor == 4
