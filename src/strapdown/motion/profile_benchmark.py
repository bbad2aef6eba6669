"""Benchmark of the exact IMU synthesis of a trajectory profile: the shipped
aircraft flight (:data:`BENCHMARK_SCENARIO`, embedded so that an installed package,
which has no ``examples/``, can run it; a test checks that it agrees with
``examples/scenarios/aircraft_flight.toml``) timed the way a user runs it
(:func:`benchmark_synthesis`, what ``strapdown bench`` reports).
"""
from __future__ import annotations

import math
import os
import time
import tomllib
import tracemalloc
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ConfigError
from ..config.files import read_toml
from ..config.units import parse_quantity
from .profile import Profile

__all__ = ["BENCHMARK_SCENARIO", "benchmark_synthesis"]


#: The ``[run]`` and ``[trajectory]`` tables of ``examples/scenarios/aircraft_flight.toml``
#: (the shipped 54-minute flight: take-off, climb, turns, 15 min of coning, roll doublet,
#: descent; the tests check that the two agree): what :func:`benchmark_synthesis` times.
BENCHMARK_SCENARIO = """\
[run]
rate = "100 Hz"

[trajectory]
vehicle = "aircraft"
[trajectory.start]
lat = "50.40 deg"
lon = "30.45 deg"
alt = "170 m"
heading = "80 deg"
[[trajectory.segments]]
type = "hold"
duration = "120 s"
[[trajectory.segments]]
type = "accelerate"
speed = "75 m/s"
duration = "40 s"
[[trajectory.segments]]
type = "climb"
altitude = "3000 m"
vertical_speed = "8 m/s"
[[trajectory.segments]]
type = "turn"
angle = "120 deg"
rate = "3 deg/s"
[[trajectory.segments]]
type = "accelerate"
speed = "120 m/s"
duration = "60 s"
[[trajectory.segments]]
type = "cruise"
duration = "900 s"
coning = { amplitude = "0.05 deg", frequency = "4 Hz" }
[[trajectory.segments]]
type = "roll"
angle = "30 deg"
rate = "10 deg/s"
doublet = true
[[trajectory.segments]]
type = "turn"
angle = "-180 deg"
radius = "4000 m"
[[trajectory.segments]]
type = "cruise"
duration = "900 s"
[[trajectory.segments]]
type = "descend"
altitude = "1000 m"
vertical_speed = "6 m/s"
[[trajectory.segments]]
type = "turn"
angle = "90 deg"
rate = "2 deg/s"
[[trajectory.segments]]
type = "cruise"
duration = "300 s"
"""


def _benchmark_tables(scenario: str | Path | None) -> tuple[Mapping[str, Any], float, str]:
    """``[trajectory]`` table, ``[run]`` rate [Hz] and name of the benchmark scenario."""
    if scenario is None:
        data, name = tomllib.loads(BENCHMARK_SCENARIO), "aircraft_flight.toml (built in)"
    else:
        name = str(scenario)
        data, _ = read_toml(scenario)     # every read failure names the file
        if not isinstance(data.get("trajectory"), Mapping):
            raise ConfigError("no [trajectory] table", file=name, key="trajectory")
    run = data.get("run") if isinstance(data.get("run"), Mapping) else {}
    rate = parse_quantity(run.get("rate", "100 Hz"), "Hz", key="run.rate", source=name)
    return data["trajectory"], float(rate), name


def benchmark_synthesis(n: int | None = None, rate: float | None = None,
                        gravity: str = "somigliana", repeats: int = 3, *,
                        scenario: str | Path | None = None) -> dict[str, Any]:
    """Speed and memory of the exact IMU synthesis the way a user runs it.

    The path timed is the user's: :meth:`Profile.from_config` on the scenario's
    ``[trajectory]`` table (the shipped aircraft flight :data:`BENCHMARK_SCENARIO`
    unless ``scenario`` names a TOML file), :meth:`Profile.sample_times` at the
    scenario's ``[run]`` rate, then :meth:`Profile.imu_increments` of the whole flight
    (what ``strapdown simulate`` calls, with :meth:`Profile.trajectory`, timed too).

    Parameters
    ----------
    n
        Minimum number of samples per timed run: each run synthesizes the whole flight
        ``ceil(n / samples of the flight)`` times (default once).
    rate
        Sample rate [Hz] (default: the scenario's ``[run]`` rate).
    gravity
        ``"somigliana"`` or ``"j2"``.
    repeats
        Timed runs, after a warm-up that compiles the kernels (or loads them from the
        cache).
    scenario
        Scenario TOML file with a ``[trajectory]`` table (and ``[run]`` rate).

    Returns
    -------
    dict with ``samples`` (per run), ``flight_samples``, ``flights`` (per run),
    ``rate_hz``, ``samples_per_s`` (median over the runs, wall clock),
    ``best_samples_per_s``, ``cpu_samples_per_s`` (samples per second of process
    CPU time, all threads: what one core does, whatever the load),
    ``trajectory_samples_per_s`` (median, :meth:`Profile.trajectory` of the flight),
    ``peak_bytes_per_sample`` (peak traced by :mod:`tracemalloc` over creating the time
    array and synthesizing the flight, output frame included, per sample),
    ``profile_build_s`` (warm :meth:`Profile.from_config`), ``profile_duration_s``,
    ``pieces``, ``cells``, ``model_bytes``, ``threads`` (numba threads of the
    parallel increments kernel), ``load_average`` (1, 5, 15 min, before and after, from
    :func:`os.getloadavg`: on a shared machine the wall-clock rates fall with the
    load) and ``scenario``.
    """
    from numba import get_num_threads

    if repeats < 1 or (n is not None and n < 1):
        raise ValueError("n must be >= 1 and repeats >= 1")
    load_before = os.getloadavg()
    table, scenario_rate, name = _benchmark_tables(scenario)
    rate = scenario_rate if rate is None else float(rate)
    source = name if scenario is not None else None
    prof = Profile.from_config(table, source)           # compiles / loads the kernels
    start = time.perf_counter()
    prof = Profile.from_config(table, source)
    build_s = time.perf_counter() - start
    t = prof.sample_times(rate)
    flight = t.size - 1
    if flight < 1:
        raise ValueError(f"the flight has no sample interval at {rate:g} Hz")
    flights = 1 if n is None else max(1, math.ceil(n / flight))
    prof.imu_increments(t[:2000], gravity)                 # warm-up
    prof.trajectory(t[:2000])
    del t
    tracemalloc.start()
    t = prof.sample_times(rate)
    imu = prof.imu_increments(t, gravity)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    del imu
    wall, cpu, traj = [], [], []
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        for _ in range(flights):
            imu = prof.imu_increments(t, gravity)
            del imu
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
        w0 = time.perf_counter()
        truth = prof.trajectory(t)
        traj.append(time.perf_counter() - w0)
        del truth
    samples = flights * flight
    model = prof._model
    model_bytes = sum(a.nbytes for a in (*model.arrays, *model.cells))
    return {"scenario": name, "samples": samples, "flight_samples": flight,
            "flights": flights, "rate_hz": rate, "repeats": repeats,
            "samples_per_s": samples / float(np.median(wall)),
            "best_samples_per_s": samples / min(wall),
            "cpu_samples_per_s": samples / float(np.median(cpu)),
            "trajectory_samples_per_s": flight / float(np.median(traj)),
            "peak_bytes_per_sample": peak / flight, "profile_build_s": build_s,
            "profile_duration_s": prof.duration, "pieces": prof.n_pieces,
            "cells": prof.n_cells, "model_bytes": model_bytes, "threads": get_num_threads(),
            "load_average": {"before": load_before, "after": os.getloadavg()}}
