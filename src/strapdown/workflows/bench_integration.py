"""INS/GNSS integration benchmarks: the two covariance cases and every filter (``strapdown bench``).

All runs go through the public :func:`strapdown.estimation.integration.integrate`
on the same synthetic data: the level, slowly manoeuvring increments of
:func:`strapdown.motion.synthetic.generate_increments` and GNSS position and
velocity fixes that are the navigator's own solution sampled at the GNSS rate
(so nothing is gated and every filter does the same work). Kernels are
compiled (or loaded from the cache) by one short warm-up run that is not
timed; rates are the median over ``repeats`` of CPU time
(:func:`time.process_time`, so other processes on the machine do not count),
and the 1-minute load average is reported beside them.

pyins (``pip install python-ins``) is run on the same data where it is
installed: its closed-loop ``run_feedback_filter`` (position and velocity
fixes, its own 9 + 6 error states, covariance step ``dt_cov``) on a shorter
slice, since it runs a Python loop per covariance step.
"""
from __future__ import annotations

import math
import os
import time
import tracemalloc
from typing import Any

import numpy as np
import pandas as pd

from ..estimation.integration import FILTERS, IntegrationConfig, integrate
from ..mechanization.navigator import Navigator, NavigatorConfig
from ..motion.synthetic import PVA0, generate_increments

__all__ = ["BENCH_CASES", "bench_data", "benchmark_integration", "benchmark_filters",
           "machine_load"]

#: The covariance cases of :func:`benchmark_integration`.
BENCH_CASES = {
    "15": dict(states=15, f_imu=1000.0, dt_cov=0.1, duration=300.0),
    "21": dict(states=21, f_imu=200.0, dt_cov=0.005, duration=300.0),
}


def machine_load() -> float:
    """The 1-minute load average (NaN where the platform has none)."""
    try:
        return float(os.getloadavg()[0])
    except (AttributeError, OSError):
        return math.nan


def bench_data(f_imu: float, duration: float, f_gnss: float = 1.0
               ) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], pd.DataFrame]:
    """Increments ``(t, dtheta, dv)`` at ``f_imu`` over ``duration`` [s] and GNSS fixes
    (position and velocity with σ 1.5/1.5/3 m and 0.05 m/s) at ``f_gnss`` [Hz] taken
    from the navigator's own solution."""
    dt = 1.0 / f_imu
    n = int(round(duration / dt))
    t, g, a = generate_increments(n, dt)
    ref = Navigator(PVA0, NavigatorConfig(coning_samples=2)).process_arrays(t, g, a)
    tg = np.arange(1.0, t[-1] * f_gnss) / f_gnss
    k = np.minimum(np.searchsorted(ref[:, 0], tg - 1e-9), len(ref) - 1)
    gnss = pd.DataFrame({"lat": np.degrees(ref[k, 1]), "lon": np.degrees(ref[k, 2]),
                         "alt": ref[k, 3], "VN": ref[k, 4], "VE": ref[k, 5], "VD": ref[k, 6],
                         "sigma_n": 1.5, "sigma_e": 1.5, "sigma_d": 3.0, "sigma_vn": 0.05,
                         "sigma_ve": 0.05, "sigma_vd": 0.05}, index=pd.Index(tg, name="t"))
    return (t, g, a), gnss


def _timed_runs(imu, gnss, cfg: IntegrationConfig, repeats: int, warm_s: float) -> list[float]:
    """CPU seconds of ``repeats`` runs of :func:`integrate` after an untimed warm-up over
    the first ``warm_s`` seconds."""
    t = imu[0]
    m = int(np.searchsorted(t, t[0] + warm_s)) + 1
    integrate(tuple(x[:m] for x in imu), gnss.loc[: t[m - 1]], PVA0, cfg)
    times = []
    for _ in range(max(1, int(repeats))):
        tic = time.process_time()
        integrate(imu, gnss, PVA0, cfg)
        times.append(time.process_time() - tic)
    return times


def benchmark_integration(case: str = "15", duration: float | None = None,
                          repeats: int = 3) -> dict[str, Any]:
    """Throughput and memory of :func:`integrate` in one covariance case.

    Cases: ``"15"``: 15 states, IMU 1000 Hz, covariance every 0.1 s; ``"21"``: 21
    states, IMU 200 Hz, covariance at every IMU sample. GNSS position and velocity
    at 1 Hz, closed loop, Kalman filter.

    Returns
    -------
    dict
        ``case, states, imu_rate, dt_cov, samples, samples_per_s`` (median of
        ``repeats``, CPU time), ``best_samples_per_s``, ``seconds`` (all runs),
        ``load`` (1-minute load average), ``peak_bytes_per_sample``
        (``tracemalloc`` peak over one run, excluding the input arrays, divided
        by the IMU samples).
    """
    if case not in BENCH_CASES:
        raise ValueError(f"case must be one of {', '.join(BENCH_CASES)}; got {case!r}")
    c = BENCH_CASES[case]
    imu, gnss = bench_data(c["f_imu"], float(duration or c["duration"]))
    cfg = IntegrationConfig(states=c["states"], dt_cov=c["dt_cov"])
    times = _timed_runs(imu, gnss, cfg, repeats, 5.0)
    tracemalloc.start()
    integrate(imu, gnss, PVA0, cfg)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n = len(imu[0])
    return dict(case=case, states=c["states"], imu_rate=c["f_imu"], dt_cov=c["dt_cov"],
                samples=n, samples_per_s=n / float(np.median(times)),
                best_samples_per_s=n / min(times), seconds=sum(times), load=machine_load(),
                peak_bytes_per_sample=peak / n)


def _pyins_feedback(imu, gnss, dt_cov: float, repeats: int) -> float | None:
    """Median CPU samples/s of pyins's ``run_feedback_filter`` on the same data (None if
    pyins is not installed)."""
    try:
        from pyins import filters, inertial_sensor, measurements
    except ImportError:
        return None
    t, g, a = imu
    inc = pd.DataFrame(np.column_stack([np.diff(t), g[1:], a[1:]]),
                       index=pd.Index(t[1:], name="time"),
                       columns=["dt", "theta_x", "theta_y", "theta_z", "dv_x", "dv_y", "dv_z"])
    pva = pd.Series(PVA0, dtype=float, name=float(t[0]))
    gm = inertial_sensor.EstimationModel(bias_sd=math.radians(10.0) / 3600,
                                         noise=math.radians(0.15) / 60)
    am = inertial_sensor.EstimationModel(bias_sd=1e-2, noise=0.07 / 60)
    pos = gnss[["lat", "lon", "alt"]].rename_axis("time")
    vel = gnss[["VN", "VE", "VD"]].rename_axis("time")
    meas = [measurements.Position(pos, 1.5), measurements.NedVelocity(vel, 0.05)]
    n_warm = max(3, len(inc) // 10)
    filters.run_feedback_filter(pva, 5.0, 0.5, 0.5, 1.0, inc.iloc[:n_warm], gm, am, meas,
                                time_step=dt_cov)          # compiles pyins's kernels
    times = []
    for _ in range(max(1, int(repeats))):
        tic = time.process_time()
        filters.run_feedback_filter(pva, 5.0, 0.5, 0.5, 1.0, inc, gm, am, meas,
                                    time_step=dt_cov)
        times.append(time.process_time() - tic)
    return (len(t) - 1) / float(np.median(times))


def benchmark_filters(filters: tuple[str, ...] = FILTERS, states: tuple[int, ...] = (15, 21),
                      gnss_rates: tuple[float, ...] = (1.0, 10.0), duration: float = 120.0,
                      f_imu: float = 200.0, dt_cov: float = 0.1, repeats: int = 3,
                      with_pyins: bool = True, pyins_duration: float = 20.0
                      ) -> dict[str, Any]:
    """Every filter of :func:`integrate` × states × GNSS rate, on the same data.

    IMU ``f_imu`` Hz over ``duration`` s, GNSS position + velocity at each rate,
    covariance every ``dt_cov`` s, closed loop, defaults otherwise. Each row:
    ``filter, states, gnss_hz, samples_per_s`` (median CPU rate of ``repeats``),
    ``best_samples_per_s``, ``epochs``; with pyins installed also
    ``pyins_samples_per_s`` (its feedback filter on the first ``pyins_duration``
    s at the same GNSS rate, once per GNSS rate) and ``ratio_vs_pyins``.
    """
    rows = []
    pyins_rate: dict[float, float | None] = {}
    for fg in gnss_rates:
        imu, gnss = bench_data(f_imu, duration, fg)
        if with_pyins:
            m = int(round(pyins_duration * f_imu)) + 1
            sl = tuple(x[:m] for x in imu)
            pyins_rate[fg] = _pyins_feedback(sl, gnss.loc[: sl[0][-1]], dt_cov, 1)
        for ns in states:
            for name in filters:
                cfg = IntegrationConfig(states=ns, filter=name, dt_cov=dt_cov)
                times = _timed_runs(imu, gnss, cfg, repeats, 5.0)
                n = len(imu[0])
                row = dict(filter=name, states=ns, gnss_hz=fg, samples=n,
                           epochs=len(gnss), samples_per_s=n / float(np.median(times)),
                           best_samples_per_s=n / min(times))
                p = pyins_rate.get(fg)
                if p:
                    row["pyins_samples_per_s"] = p
                    row["ratio_vs_pyins"] = row["samples_per_s"] / p
                rows.append(row)
    return dict(rows=rows, imu_rate=f_imu, dt_cov=dt_cov, duration=duration,
                repeats=repeats, load=machine_load(),
                pyins=bool(pyins_rate and any(pyins_rate.values())))
