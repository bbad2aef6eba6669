"""Speed and memory of the IMU error model (:func:`benchmark_apply`, for ``strapdown bench``)."""
from __future__ import annotations

import math
import time
import tracemalloc
from typing import NamedTuple

import numpy as np

from strapdown.imu.model import ImuModel

__all__ = ["BenchmarkResult", "benchmark_apply"]

_INF = math.inf


class BenchmarkResult(NamedTuple):
    """Result of :func:`benchmark_apply`."""

    samples_per_second: float
    peak_bytes_per_sample: float
    n: int
    seconds: float
    preset: str


def benchmark_apply(n: int = 2_000_000, preset: str = "stim300", repeats: int = 3,
                    seed: int = 0) -> BenchmarkResult:
    """Speed and memory of :meth:`ImuModel.apply` on increments in and out.

    Builds ``n`` samples of a moving body (increments), applies the preset's
    full model ``repeats`` times (after a small warm-up that compiles the
    kernels) and reports the best rate; then measures the peak traced memory
    (:mod:`tracemalloc`) of creating the input and running ``apply`` once,
    divided by ``n`` (input and output included).
    """
    model = ImuModel.from_preset(preset)
    dt = model.dt

    def make_input(m: int) -> tuple[np.ndarray, np.ndarray]:
        g = np.empty((m, 3))
        a = np.empty((m, 3))
        g[:, 0] = 0.1 * dt
        g[:, 1] = -0.05 * dt
        g[:, 2] = 0.02 * dt
        a[:, 0] = 0.5 * dt
        a[:, 1] = 0.1 * dt
        a[:, 2] = -9.8 * dt
        g[0] = a[0] = 0.0
        return g, a

    wg, wa = make_input(1000)
    model.apply(None, wg, wa, "increments", np.random.default_rng(seed))
    g, a = make_input(n)
    best = _INF
    for r in range(max(1, repeats)):
        t0 = time.perf_counter()
        model.apply(None, g, a, "increments", np.random.default_rng(seed + r))
        best = min(best, time.perf_counter() - t0)
    del g, a
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        g, a = make_input(n)
        out = model.apply(None, g, a, "increments", np.random.default_rng(seed))
        peak = tracemalloc.get_traced_memory()[1]
        del out, g, a
    finally:
        tracemalloc.stop()
    return BenchmarkResult(n / best, peak / n, n, best, model.name or preset)
