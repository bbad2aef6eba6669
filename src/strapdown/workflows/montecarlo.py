"""``strapdown montecarlo SCENARIO.toml -n N --out DIR``: an INS/GNSS Monte Carlo ensemble.

The scenario is a ``strapdown simulate`` document (:mod:`strapdown.workflows.simulate`;
an ``[imu]`` and a ``[gnss]`` table are required) plus an optional table::

    [integration]
    filter = "adaptive"     # IntegrationConfig filter: kf, sequential, adaptive, ...
    states = 21             # 15 or 21 error states

The filter's initial σ, sensor-error σ and ARW/VRW are those of the demo
(:func:`strapdown.workflows.demo.integration_config`, STIM300 class), the lever
arm that of the ``[gnss]`` table; the initial-state errors are drawn as in
the demo (:func:`strapdown.workflows.demo.initial_state`). ``scenario = "demo"``
is the demo flight shortened to 157 s (:data:`MC_DEMO_SCENARIO`: runway, take-off
roll, a 90° turn, cruise; a 20 s GNSS outage in the cruise).

Randomness: the run's SeedSequence ``ss`` replaces the scenario's ``seed``:
its children ``0 .. len(STREAMS) - 1`` are the scenario's streams in
:data:`~strapdown.workflows.simulate.STREAMS` order (IMU, GNSS, ...), child
``len(STREAMS)`` draws the initial-state errors (the demo's layout). The
children are derived from ``ss.entropy`` and ``ss.spawn_key`` directly, not by
``ss.spawn`` (which is stateful), so a run is a pure function of its seed.

Per-epoch errors (the corrected solution at each GNSS epoch against the
truth): ``north, east, down, horizontal`` [m], ``VN, VE, VD, velocity`` [m/s],
``att_n, att_e, att_d, attitude`` [deg] (NED rotation and its angle), ``nees``
(9 navigation states, posterior covariance). The summary: RMS, max and final
of ``horizontal``, ``|down|`` (vertical), ``velocity``, ``attitude``, and the
mean NEES (expectation 9 for a consistent filter).
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..analysis.metrics import ARCSEC, trajectory_errors
from ..config import ConfigError
from ..estimation.integration import integrate
from ..motion.aiding import simulate_aiding
from .demo import DEMO_SCENARIO, initial_state, integration_config
from .simulate import STREAMS, Scenario, read_scenario_doc

__all__ = ["MC_DEMO_SCENARIO", "INTEGRATION_KEYS", "load_doc", "scenario_run",
           "default_run_fn", "run_scenario_montecarlo"]

#: The demo flight shortened to 157 s for ensembles (seed comes from each run).
MC_DEMO_SCENARIO: dict[str, Any] = copy.deepcopy(DEMO_SCENARIO)
MC_DEMO_SCENARIO["name"] = "demo flight, short (Monte Carlo)"
MC_DEMO_SCENARIO["description"] = ("Runway 60 s, take-off roll to 70 m/s, 90 deg turn, "
                                   "30 s cruise; STIM300, 1 Hz GNSS, 20 s outage.")
MC_DEMO_SCENARIO["trajectory"]["segments"] = (
    DEMO_SCENARIO["trajectory"]["segments"][:2]
    + [{"type": "turn", "angle": "90 deg", "rate": "3 deg/s"},
       {"type": "cruise", "duration": "30 s"}])
MC_DEMO_SCENARIO["gnss"]["outages"] = [["100 s", "120 s"]]

#: Keys of the optional ``[integration]`` table and their defaults.
INTEGRATION_KEYS = {"filter": "adaptive", "states": 21}

_NAV = 9


def load_doc(scenario: str | Path | dict[str, Any]) -> dict[str, Any]:
    """The scenario document: ``"demo"``, a TOML path or a document (copied)."""
    if isinstance(scenario, dict):
        return copy.deepcopy(scenario)
    if str(scenario) == "demo":
        return copy.deepcopy(MC_DEMO_SCENARIO)
    path = str(scenario)
    doc = read_scenario_doc(path)
    doc.setdefault("_source", path)
    return doc


@functools.lru_cache(maxsize=4)
def _prepared(key: str):
    """Scenario, sample times and ideal increments (deterministic, so computed once per
    process and scenario: most of a run's simulation time is the exact synthesis)."""
    doc = json.loads(key)
    source = doc.pop("_source", "<scenario>")
    integ = dict(INTEGRATION_KEYS)
    extra = doc.pop("integration", None) or {}
    for k in extra:
        if k not in INTEGRATION_KEYS:
            raise ConfigError(f"unknown key; expected one of {sorted(INTEGRATION_KEYS)}",
                              file=source, key=f"integration.{k}")
    integ.update(extra)
    doc.setdefault("seed", 0)
    sc = Scenario(doc, source)
    if sc.imu_model is None or "gnss" not in sc.aiding:
        raise ConfigError("a Monte Carlo scenario needs an [imu] and a [gnss] table",
                          file=source)
    t = sc.profile.sample_times(sc.run["rate"])
    ideal = sc.profile.imu_increments(t)
    g0 = np.ascontiguousarray(ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy())
    a0 = np.ascontiguousarray(ideal[["dv_x", "dv_y", "dv_z"]].to_numpy())
    truth = sc.profile.trajectory(t)
    lever = tuple(float(v) for v in sc.aiding["gnss"].get("lever_arm", (0.0, 0.0, 0.0)))
    cfg = dataclasses.replace(integration_config(str(integ["filter"]), int(integ["states"])),
                              lever_arm=lever, keep_covariance=True)
    return sc, t, g0, a0, truth, cfg


def _child(ss: np.random.SeedSequence, k: int) -> np.random.SeedSequence:
    # what ss.spawn(...)[k] gives on a fresh ss, without depending on ss's spawn counter
    return np.random.SeedSequence(ss.entropy, spawn_key=tuple(ss.spawn_key) + (k,),
                                  pool_size=ss.pool_size)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def scenario_run(scenario: str | Path | dict[str, Any], seed_seq: np.random.SeedSequence
                 ) -> tuple[dict[str, Any], pd.DataFrame]:
    """One INS/GNSS run of a scenario with the random draws of ``seed_seq``.

    Parameters
    ----------
    scenario
        ``"demo"`` (:data:`MC_DEMO_SCENARIO`), a TOML path or a scenario document.
    seed_seq
        The run's seed (module notes for the streams).

    Returns
    -------
    (summary, epochs)
        Scalars of the run and the per-epoch error table (column ``t`` [s]).
    """
    doc = load_doc(scenario)
    sc, t, g0, a0, truth, cfg = _prepared(json.dumps(doc, sort_keys=True))
    gens = {name: np.random.default_rng(_child(seed_seq, k)) for k, name in enumerate(STREAMS)}
    g, a = sc.imu_model.apply(t, g0, a0, kind="increments", rng=gens["imu"])
    gnss = simulate_aiding(truth, sc.aiding, {"gnss": gens["gnss"]})["gnss"]
    pva0, _ = initial_state(sc.profile.pva(),
                            np.random.default_rng(_child(seed_seq, len(STREAMS))))
    res = integrate((t, g, a), gnss, pva0, cfg)
    ep = res.epochs
    err = trajectory_errors(ep, sc.profile.trajectory(ep.index.to_numpy(float)))
    x = np.hstack([err[["north", "east", "down", "VN", "VE", "VD"]].to_numpy(),
                   err[["att_n", "att_e", "att_d"]].to_numpy() * ARCSEC])
    P = res.covariance[:, :_NAV, :_NAV]
    nees = np.einsum("ki,ki->k", x, np.linalg.solve(P, x[:, :, None])[:, :, 0])
    deg = ARCSEC * 180.0 / math.pi
    table = pd.DataFrame({
        "t": ep.index.to_numpy(float),
        "north": err["north"].to_numpy(), "east": err["east"].to_numpy(),
        "down": err["down"].to_numpy(),
        "horizontal": np.hypot(err["north"].to_numpy(), err["east"].to_numpy()),
        "VN": err["VN"].to_numpy(), "VE": err["VE"].to_numpy(), "VD": err["VD"].to_numpy(),
        "velocity": np.linalg.norm(x[:, 3:6], axis=1),
        "att_n": err["att_n"].to_numpy() * deg, "att_e": err["att_e"].to_numpy() * deg,
        "att_d": err["att_d"].to_numpy() * deg, "attitude": err["att_err"].to_numpy() * deg,
        "nees": nees})
    summary: dict[str, Any] = {}
    for name, col in (("horizontal", "horizontal"), ("vertical", "down"),
                      ("velocity", "velocity"), ("attitude", "attitude")):
        v = np.abs(table[col].to_numpy())
        unit = {"horizontal": "m", "vertical": "m", "velocity": "mps", "attitude": "deg"}[name]
        summary[f"{name}_rms_{unit}"] = _rms(v)
        summary[f"{name}_max_{unit}"] = float(v.max())
        summary[f"{name}_final_{unit}"] = float(v[-1])
    summary["nees_mean"] = float(np.mean(nees))
    summary["epochs"] = int(len(table))
    summary["rejected"] = int(len(res.rejected))
    return summary, table


def default_run_fn(scenario: str | Path | dict[str, Any] = "demo"):
    """A picklable run function ``f(seed_seq)`` of :func:`scenario_run` on ``scenario``."""
    return functools.partial(scenario_run, load_doc(scenario))


def run_scenario_montecarlo(scenario: str | Path | dict[str, Any], n: int, out: str | Path,
                            seed: int | None = None, executor: str = "processes",
                            workers: int | None = None, scheduler: str | None = None,
                            resume: bool = False, progress: bool = True) -> dict[str, Any]:
    """The ``strapdown montecarlo`` job: the ensemble, its summary and statistics files.

    Parameters
    ----------
    scenario
        ``"demo"``, a TOML path or a document.
    n, out, executor, workers, scheduler, resume, progress
        As in :func:`strapdown.analysis.montecarlo.run_montecarlo`.
    seed
        Ensemble seed (default: the scenario's ``seed``, else 0).

    Returns
    -------
    dict
        ``n``, ``seed``, ``executed``, ``skipped``, ``seconds``, ``out``, ``files`` and
        ``ensemble`` (mean, σ, 5/50/95 % over runs of each summary metric).
    """
    from ..analysis.montecarlo import ensemble_statistics, run_montecarlo
    doc = load_doc(scenario)
    seed = int(doc.get("seed", 0) if seed is None else seed)
    fn = functools.partial(scenario_run, doc)
    _prepared(json.dumps(doc, sort_keys=True))     # validate before starting any worker
    res = run_montecarlo(fn, n, seed, out, executor=executor, workers=workers,
                         scheduler=scheduler, resume=resume, progress=progress)
    stats = ensemble_statistics(out)
    stats_path = Path(out) / "ensemble.parquet"
    flat = stats.copy()
    flat.columns = [f"{c}.{s}" for c, s in flat.columns]
    flat.reset_index().to_parquet(stats_path.with_suffix(".parquet.tmp"), index=False)
    stats_path.with_suffix(".parquet.tmp").replace(stats_path)
    s = res.summary.drop(columns=["run", "epochs", "rejected"], errors="ignore")
    ensemble = {c: {"mean": float(s[c].mean()), "std": float(s[c].std(ddof=1)) if n > 1
                    else float("nan"),
                    **{f"p{p}": float(s[c].quantile(p / 100)) for p in (5, 50, 95)}}
                for c in s.columns}
    return {"n": res.n, "seed": res.seed, "executed": len(res.executed),
            "skipped": len(res.skipped), "seconds": res.seconds, "out": str(out),
            "files": {"runs": str(Path(out) / "runs"), "summary": str(Path(out) / "summary.parquet"),
                      "ensemble": str(stats_path)}, "ensemble": ensemble}
