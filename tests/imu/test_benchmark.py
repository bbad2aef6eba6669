"""Tests of strapdown.imu.benchmark (a small run of benchmark_apply)."""
from __future__ import annotations

from strapdown.imu.benchmark import benchmark_apply
from strapdown.imu.model import ImuModel


def test_benchmark_apply_small():
    res = benchmark_apply(50_000, repeats=1)
    assert res.samples_per_second > 0 and 0 < res.peak_bytes_per_sample < 300
    # the full stim300 model has the flicker bias on both triads
    m = ImuModel.from_preset("stim300")
    assert m.gyro.flicker_tau.size > 10 and m.accel.flicker_tau.size > 10
