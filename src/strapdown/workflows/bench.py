"""Throughput and memory benchmarks: navigator (beside pyins), IMU synthesis, IMU errors.

Samples per second are measured with ``time.perf_counter`` around the
processing call after a warm-up that compiles the kernels; peak memory with
``tracemalloc`` (numpy buffers are traced) over input generation, processing
and output, divided by the number of samples.
"""
from __future__ import annotations

import time
import tracemalloc
from typing import Any

import numpy as np

from ..mechanization.navigator import Navigator, NavigatorConfig
from ..motion.synthetic import PVA0, generate_increments
from .bench_integration import machine_load

__all__ = ["run_bench"]


def _bench_ours(n: int, config: NavigatorConfig, repeats: int) -> dict[str, Any]:
    Navigator(PVA0, config).process_arrays(*generate_increments(64))  # compile / load cache
    tracemalloc.start()
    t, g, a = generate_increments(n)
    times = []
    for k in range(repeats):
        nav = Navigator(PVA0, config)
        start = time.perf_counter()
        out = nav.process_arrays(t, g, a)
        times.append(time.perf_counter() - start)
        if k == 0:
            _, peak = tracemalloc.get_traced_memory()
            tracemalloc.stop()
        del out
    return _rates(n, times) | {"peak_bytes_per_sample": peak / n}


def _rates(n: int, times: list[float]) -> dict[str, Any]:
    return {"samples": n, "repeats": len(times),
            "samples_per_s": n / float(np.median(times)),
            "best_samples_per_s": n / min(times)}


def _bench_pyins(n: int, repeats: int) -> dict[str, Any] | None:
    try:
        import pandas as pd
        from pyins import strapdown as ps
        from pyins._numba_integrate import integrate as pyins_kernel
    except ImportError:
        return None
    t, g, a = generate_increments(n)
    imu = pd.DataFrame(np.hstack([g, a]), index=t,
                       columns=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    pva = pd.Series(PVA0)
    small = imu.iloc[:65]
    ps.Integrator(pva).integrate(ps.compute_increments_from_imu(small, "increment"))
    api, kernel = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        inc = ps.compute_increments_from_imu(imu, "increment")
        ps.Integrator(pva).integrate(inc)
        api.append(time.perf_counter() - start)
        # the kernel alone, on prepared contiguous arrays
        m = len(inc)
        lla = np.empty((m + 1, 3))
        vel = np.zeros((m + 1, 3))
        mat = np.empty((m + 1, 3, 3))
        lla[0] = (PVA0["lat"], PVA0["lon"], PVA0["alt"])
        mat[0] = np.eye(3)
        theta = np.ascontiguousarray(inc[["theta_x", "theta_y", "theta_z"]])
        dv = np.ascontiguousarray(inc[["dv_x", "dv_y", "dv_z"]])
        dts = np.asarray(inc.dt)
        start = time.perf_counter()
        pyins_kernel(dts, lla, vel, mat, theta, dv, 0, True)
        kernel.append(time.perf_counter() - start)
    return {"version": _pyins_version(), "api": _rates(n, api), "kernel": _rates(n, kernel)}


def _pyins_version() -> str:
    from importlib.metadata import version
    return version("python-ins")


def _bench_errors(n: int, repeats: int) -> dict[str, Any]:
    from ..imu import benchmark_apply
    r = benchmark_apply(n, preset="stim300", repeats=repeats)
    return {"preset": r.preset, "samples": r.n, "samples_per_s": r.samples_per_second,
            "peak_bytes_per_sample": r.peak_bytes_per_sample}


def _bench_synthesis(n: int, repeats: int) -> dict[str, Any]:
    from ..motion.profile_benchmark import benchmark_synthesis
    return benchmark_synthesis(n, repeats=repeats)


BENCHMARKS = ("navigator", "synthesis", "errors", "integration15", "integration21", "filters")


def run_bench(samples: int = 2_000_000, coning_samples: int = 2, with_pyins: bool = True,
              repeats: int = 3, what: tuple[str, ...] = BENCHMARKS) -> dict[str, Any]:
    """Benchmark the navigator, the exact IMU synthesis, the IMU error model and the filters.

    ``navigator``: NED, rotation vector, ``coning_samples``-sample
    coning/sculling, beside pyins (when ``python-ins`` is installed) on the same
    data: its API (increments + integrator) and its kernel alone.
    ``synthesis``: exact ideal increments of the shipped aircraft flight through
    ``Profile.imu_increments``, the path users call (repeated to at least
    ``samples``; :func:`strapdown.motion.profile_benchmark.benchmark_synthesis`).
    ``errors``: the full STIM300 error model applied to increments
    (:func:`strapdown.imu.benchmark_apply`).
    ``integration15`` / ``integration21``: INS/GNSS integration, 15 states with
    covariance at 10 Hz and IMU at 1000 Hz / 21 states with covariance at every
    IMU sample at 200 Hz (:func:`.bench_integration.benchmark_integration`).
    ``filters``: every filter × 15/21 states × 1/10 Hz GNSS at 200 Hz
    (:func:`.bench_integration.benchmark_filters`), beside pyins's feedback filter.
    Each is run ``repeats`` times; rates are the median (and best) over the
    repeats, since a shared machine's speed varies between runs; peak memory
    (tracemalloc) is per sample, input and output included.
    """
    if samples < 100 or repeats < 1:
        raise ValueError("samples must be >= 100 and repeats >= 1")
    unknown = [w for w in what if w not in BENCHMARKS]
    if unknown:
        raise ValueError(f"unknown benchmark {unknown[0]!r}; choose from {', '.join(BENCHMARKS)}")
    result: dict[str, Any] = {}
    if "navigator" in what:
        cfg = NavigatorConfig(coning_samples=coning_samples)
        ours = _bench_ours(samples, cfg, repeats)
        result["navigator"] = {"config": f"NED, rotvec, {coning_samples}-sample", **ours}
        other = _bench_pyins(samples, repeats) if with_pyins else None
        result["pyins"] = other
        if other is not None:
            result["ratio_vs_pyins_api"] = ours["samples_per_s"] / other["api"]["samples_per_s"]
            result["ratio_vs_pyins_kernel"] = (ours["samples_per_s"]
                                               / other["kernel"]["samples_per_s"])
    if "synthesis" in what:
        result["synthesis"] = _bench_synthesis(samples, repeats)
    if "errors" in what:
        result["errors"] = _bench_errors(samples, repeats)
    for case in ("15", "21"):
        if f"integration{case}" in what:
            from .bench_integration import benchmark_integration
            result[f"integration{case}"] = benchmark_integration(case, repeats=repeats)
    if "filters" in what:
        from .bench_integration import benchmark_filters
        result["filters"] = benchmark_filters(repeats=repeats, with_pyins=with_pyins)
    result["load"] = machine_load()
    return result
