"""Tests of strapdown.motion.profile_benchmark: the embedded scenario is the shipped
aircraft flight, and :func:`benchmark_synthesis` times the user's path (the whole
flight, at the scenario's rate or another, whole flights per run)."""
from __future__ import annotations

import tomllib
from pathlib import Path

from strapdown.motion.profile import Profile
from strapdown.motion.profile_benchmark import BENCHMARK_SCENARIO, benchmark_synthesis

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


def _flight(name: str) -> tuple[Profile, dict]:
    path = SCENARIOS / f"{name}.toml"
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return Profile.from_config(data["trajectory"], str(path)), data


def test_benchmark_scenario_is_the_shipped_flight():
    shipped = tomllib.loads((SCENARIOS / "aircraft_flight.toml").read_text(encoding="utf-8"))
    built_in = tomllib.loads(BENCHMARK_SCENARIO)
    assert built_in == {"run": shipped["run"], "trajectory": shipped["trajectory"]}


def test_benchmark_synthesis():
    res = benchmark_synthesis(repeats=1)
    prof, _ = _flight("aircraft_flight")
    assert res["flight_samples"] == prof.sample_times(100.0).size - 1 == res["samples"]
    assert res["rate_hz"] == 100.0 and res["flights"] == 1
    assert res["profile_duration_s"] == prof.duration and res["pieces"] == prof.n_pieces
    for key in ("samples_per_s", "best_samples_per_s", "cpu_samples_per_s",
                "trajectory_samples_per_s"):
        assert res[key] > 1e5, key
    assert res["peak_bytes_per_sample"] < 80         # times 8 + increments 48 + index view
    assert len(res["load_average"]["before"]) == 3 and len(res["load_average"]["after"]) == 3
    # n asks for at least n samples per run: whole flights; another scenario and rate
    res = benchmark_synthesis(100, rate=50.0, repeats=1,
                              scenario=SCENARIOS / "aircraft_short.toml")
    prof, _ = _flight("aircraft_short")
    assert res["samples"] == res["flight_samples"] == prof.sample_times(50.0).size - 1
    res = benchmark_synthesis(res["flight_samples"] + 1, rate=50.0, repeats=1,
                              scenario=SCENARIOS / "aircraft_short.toml")
    assert res["flights"] == 2 and res["samples"] == 2 * res["flight_samples"]
