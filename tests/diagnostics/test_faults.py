"""Tests of strapdown.diagnostics.faults: each fault touches exactly its sensor and times."""
from __future__ import annotations

import numpy as np
import pytest

from strapdown.diagnostics.faults import FAULT_KINDS, Fault, fault_mask, inject

K, N, DT = 1000, 6, 0.01


def _clean(rng):
    t = np.arange(K) * DT
    # a non-zero, non-constant signal so that scale and stuck visibly change it
    m = 1.0 + 0.5 * np.sin(t[:, None] * np.arange(1, N + 1)) + 0.01 * rng.standard_normal((K, N))
    return t, m


@pytest.mark.parametrize("kind", FAULT_KINDS)
@pytest.mark.parametrize("t1", [None, 7.5])
def test_each_kind_changes_exactly_its_sensor_and_times(kind, t1):
    rng = np.random.default_rng(11)
    t, m = _clean(rng)
    f = Fault(kind, sensor=3, t0=2.0, magnitude=0.7, t1=t1, period=0.5)
    out = inject(t, m, [f], rng)
    assert out is not m and out.shape == m.shape
    changed = out != m
    truth = fault_mask(t, [f], N, corrupted_only=True)
    if kind in ("ramp", "stuck"):
        # the onset sample itself is unchanged: ramp adds 0 at t0, stuck holds that sample
        truth[np.argmax(t >= 2.0), 3] = False
    np.testing.assert_array_equal(changed, truth)
    interval = fault_mask(t, [f], N)
    on = (t >= 2.0) & (t < (np.inf if t1 is None else t1))
    np.testing.assert_array_equal(interval[:, 3], on)
    assert not interval[:, [0, 1, 2, 4, 5]].any()
    d = out[:, 3] - m[:, 3]
    if kind == "bias":
        np.testing.assert_allclose(d[on], 0.7)
    elif kind == "ramp":
        np.testing.assert_allclose(d[on], 0.7 * (t[on] - 2.0), atol=1e-12)
    elif kind == "scale":
        np.testing.assert_allclose(out[on, 3], 1.7 * m[on, 3])
    elif kind == "stuck":
        np.testing.assert_array_equal(out[on, 3], m[np.argmax(on), 3])
    elif kind == "noise":
        assert abs(d[on].std() - 0.7) < 0.1
    elif kind == "spikes":
        spikes = np.nonzero(d)[0]
        np.testing.assert_allclose(d[spikes], 0.7)
        np.testing.assert_allclose(np.diff(t[spikes]), 0.5, atol=1e-9)
        assert t[spikes[0]] == pytest.approx(2.0)
    elif kind == "loss":
        np.testing.assert_array_equal(out[on, 3], 0.0)


def test_ramp_first_sample_and_stuck_first_sample_unchanged():
    rng = np.random.default_rng(0)
    t, m = _clean(rng)
    for kind in ("ramp", "stuck"):
        out = inject(t, m, [Fault(kind, 1, t0=2.0, magnitude=1.0)], rng)
        i0 = int(np.argmax(t >= 2.0))
        assert out[i0, 1] == m[i0, 1]
        assert (out[i0 + 1:, 1] != m[i0 + 1:, 1]).all()


def test_several_faults_compose_in_order():
    rng = np.random.default_rng(1)
    t, m = _clean(rng)
    faults = [Fault("bias", 0, 1.0, 2.0), Fault("stuck", 0, 5.0), Fault("loss", 4, 3.0, t1=4.0)]
    out = inject(t, m, faults, rng)
    i5 = int(np.argmax(t >= 5.0))
    assert out[i5 + 10, 0] == pytest.approx(m[i5, 0] + 2.0)  # holds the biased value
    mask = fault_mask(t, faults, N)
    assert mask[:, 0].sum() == np.sum(t >= 1.0)
    assert mask[:, 4].sum() == np.sum((t >= 3.0) & (t < 4.0))
    np.testing.assert_array_equal(out[:, [1, 2, 3, 5]], m[:, [1, 2, 3, 5]])


def test_fault_validation():
    with pytest.raises(ValueError, match="unknown fault kind 'drift'"):
        Fault("drift", 0, 1.0)
    with pytest.raises(ValueError, match="non-negative integer"):
        Fault("bias", -1, 1.0)
    with pytest.raises(ValueError, match="after t0"):
        Fault("bias", 0, 2.0, t1=1.0)
    with pytest.raises(ValueError, match="period"):
        Fault("spikes", 0, 2.0, period=0.0)
    t = np.arange(10.0)
    with pytest.raises(ValueError, match="only 6 sensors"):
        inject(t, np.zeros((10, 6)), [Fault("bias", 6, 1.0)])
    with pytest.raises(ValueError, match="10 samples but m has 9 rows"):
        inject(t, np.zeros((9, 6)), [])
