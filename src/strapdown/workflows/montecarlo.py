"""``strapdown montecarlo SCENARIO.toml -n N --out DIR``: an INS/GNSS Monte Carlo ensemble.

The scenario is a ``strapdown simulate`` document (:mod:`strapdown.workflows.simulate`;
an ``[imu]`` and a ``[gnss]`` table are required) plus an optional table::

    [integration]
    filter = "adaptive"     # IntegrationConfig filter: kf, sequential, adaptive, ...
    states = 21             # 15 or 21 error states

The filter's initial navigation σ are those of the demo
(:data:`strapdown.workflows.demo.INITIAL_ERROR_SIGMA`), its sensor-error σ,
ARW/VRW and bias random walk the mapping of the scenario's own ``[imu]`` model
(:func:`strapdown.estimation.sensor_noise.noise_from_model`, dynamics of the
trajectory's vehicle; for the demo's STIM300 this is exactly the demo's filter),
the GNSS lever arm that of the ``[gnss]`` table and the odometer wheel point the
``[odometer]`` lever arm. Aids: GNSS position (and velocity when simulated),
``[baro]`` height and ``[odometer]`` forward speed, each with the σ its table
gives (``[radar]`` has no filter aid and is an error). The initial-state
errors are drawn as in the demo (:func:`strapdown.workflows.demo.initial_state`). ``scenario = "demo"``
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
``att_n, att_e, att_d, attitude`` [deg] (the rotation vector of
``q_est ⊗ q_true*`` of :func:`strapdown.analysis.metrics.trajectory_errors`,
i.e. ``-phi`` of the filter, and its angle), ``nees`` (9 navigation states with
the filter's ``phi``, posterior covariance). The summary: RMS, max and final
of ``horizontal``, ``|down|`` (vertical), ``velocity``, ``attitude``, and the
mean NEES (expectation 9 for a consistent filter).
"""
from __future__ import annotations

import copy
import dataclasses
import functools
import json
import math
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..analysis.metrics import ARCSEC, trajectory_errors
from ..config import ConfigError, Spec, locate, validate
from ..errors import InputError
from ..estimation.integration import (FILTERS, IntegrationConfig, IntegrationHealthWarning,
                                      integrate)
from ..estimation.sensor_noise import DYNAMICS, noise_from_model
from ..motion.aiding import simulate_aiding
from .demo import DEMO_SCENARIO, INITIAL_ERROR_SIGMA, initial_state
from .simulate import STREAMS, Scenario, check_aiding_sigma, read_scenario_doc

__all__ = ["MC_DEMO_SCENARIO", "INTEGRATION_KEYS", "load_doc", "prepare_scenario",
           "filter_config", "scenario_run", "INTEGRATION_SCHEMA", "check_resume_folder", "default_run_fn", "run_scenario_montecarlo",
           "scenario_budget"]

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
#: Schema of the ``[integration]`` table (validated with the file and the dotted key).
INTEGRATION_SCHEMA = {
    "filter": Spec(str, default=INTEGRATION_KEYS["filter"], choices=FILTERS,
                   doc="IntegrationConfig filter"),
    "states": Spec(int, default=INTEGRATION_KEYS["states"], choices=(15, 21),
                   doc="error states: 15 (navigation, biases) or 21 (and scale factors)"),
}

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


#: Aids of the Monte Carlo filter (the scenario tables it uses)
FILTER_AIDS = ("gnss", "baro", "odometer")


def prepare_scenario(doc: dict[str, Any]) -> tuple[Scenario, dict[str, Any]]:
    """The validated scenario and its ``[integration]`` options (defaults filled).

    Raises
    ------
    ConfigError
        An unknown ``[integration]`` key, no ``[imu]`` or ``[gnss]`` table, a
        ``[radar]`` table (no radar aid in the filter), or a bad scenario key.
    """
    doc = copy.deepcopy(doc)
    source = doc.pop("_source", "<scenario>")
    integ = _integration_table(doc, source)
    doc.setdefault("seed", 0)
    sc = Scenario(doc, source)
    if sc.imu_model is None or "gnss" not in sc.aiding:
        raise ConfigError("a Monte Carlo scenario needs an [imu] and a [gnss] table",
                          file=source)
    check_aiding_sigma(sc.aiding, source, filtering=True)
    unused = [k for k in sc.aiding if k not in FILTER_AIDS]
    if unused:
        raise ConfigError(f"the Monte Carlo filter has no {unused[0]} aid; expected aiding "
                          f"tables among {', '.join(FILTER_AIDS)}", file=source, key=unused[0])
    return sc, integ


def _integration_table(doc: dict[str, Any], source: str) -> dict[str, Any]:
    """The ``[integration]`` table popped from ``doc``, validated (:data:`INTEGRATION_SCHEMA`;
    errors name the file, the line and the key ``integration.states``)."""
    extra = doc.pop("integration", None)
    try:
        return validate({} if extra is None else extra, INTEGRATION_SCHEMA, source,
                        prefix="integration")
    except ConfigError as exc:
        raise locate(exc) from None


def filter_config(sc: Scenario, integ: dict[str, Any]) -> IntegrationConfig:
    """The Monte Carlo filter of a scenario (module notes): demo initial σ, the scenario
    IMU's noise (:func:`noise_from_model`), lever arms of the aiding tables."""
    states = int(integ["states"])
    vehicle = sc._trajectory_table.get("vehicle")
    noise = noise_from_model(sc.imu_model, states,
                             dynamics=vehicle if vehicle in DYNAMICS else None)
    s = INITIAL_ERROR_SIGMA
    lever = tuple(float(v) for v in sc.aiding["gnss"].get("lever_arm", (0.0, 0.0, 0.0)))
    wheel = tuple(float(v) for v in (sc.aiding.get("odometer") or {}).get(
        "lever_arm", (0.0, 0.0, 0.0)))
    return IntegrationConfig(
        states=states, filter=str(integ["filter"]), dt_cov=0.1,
        sigma_pos=s["position"], sigma_vel=s["velocity"],
        sigma_att=tuple(math.radians(v) for v in s["attitude_deg"]),
        **noise.config_kwargs(states), lever_arm=lever, wheel_lever_arm=wheel,
        output_every=10, keep_covariance=True)


@functools.lru_cache(maxsize=4)
def _prepared(key: str):
    """Scenario, sample times and ideal increments (deterministic, so computed once per
    process and scenario: most of a run's simulation time is the exact synthesis)."""
    sc, integ = prepare_scenario(json.loads(key))
    t = sc.profile.sample_times(sc.run["rate"])
    ideal = sc.profile.imu_increments(t)
    g0 = np.ascontiguousarray(ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy())
    a0 = np.ascontiguousarray(ideal[["dv_x", "dv_y", "dv_z"]].to_numpy())
    truth = sc.profile.trajectory(t)
    return sc, t, g0, a0, truth, filter_config(sc, integ)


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
    # every enabled sensor draws from its own stream (STREAMS order, as `simulate`)
    aids = simulate_aiding(truth, sc.aiding, {k: gens[k] for k in sc.aiding})
    pva0, _ = initial_state(sc.profile.pva(),
                            np.random.default_rng(_child(seed_seq, len(STREAMS))))
    with warnings.catch_warnings():
        # a run's health verdict is a single-run test at 99 %: in an ensemble some runs
        # fail it by chance (40 runs x windows), and the ensemble's own consistency test
        # is the NEES below -- a warning from every worker process would be noise
        warnings.simplefilter("ignore", IntegrationHealthWarning)
        res = integrate((t, g, a), aids["gnss"], pva0, cfg, baro=aids.get("baro"),
                        odometer=aids.get("odometer"))
    ep = res.epochs
    err = trajectory_errors(ep, sc.profile.trajectory(ep.index.to_numpy(float)))
    # NEES needs the error in the filter's own states. Its attitude error phi is defined
    # by C_est = (I - [phi x]) C_true (estimation.error_model), so
    # C_est C_true^T = I - [phi x] = R(-phi) to first order. For body-to-NED quaternions
    # C(q_a ⊗ q_b) = C(q_a) C(q_b), hence q_est ⊗ q_true* is the quaternion of
    # C_est C_true^T and its rotation vector -- trajectory_errors' att_n, att_e, att_d --
    # is -phi. The sign matters for the NEES through the position/velocity-attitude
    # cross-covariances of P (with +rotvec: mean NEES 23.2 over 40 demo runs, not 9).
    x = np.hstack([err[["north", "east", "down", "VN", "VE", "VD"]].to_numpy(),
                   -err[["att_n", "att_e", "att_d"]].to_numpy() * ARCSEC])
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


def check_resume_folder(out: str | Path) -> None:
    """Refuse ``--resume`` on a folder that holds files but no ``montecarlo.json``: it is
    not the output of an earlier ensemble (resuming would write runs among someone
    else's files). A missing or empty folder starts a new ensemble.

    Raises
    ------
    InputError
        Naming the folder and the files found.
    """
    folder = Path(out)
    if not folder.is_dir() or (folder / "montecarlo.json").exists():
        return              # new ensemble, or the manifest is checked by run_montecarlo
    found = sorted(p.name for p in folder.iterdir())
    if found:
        shown = ", ".join(found[:3]) + (f", ... ({len(found)} in all)" if len(found) > 3
                                        else "")
        raise InputError(f"cannot resume: not a strapdown Monte Carlo folder (no "
                         f"montecarlo.json; found {shown}); expected the --out folder of an "
                         "earlier montecarlo run, or a new or empty folder", file=str(folder))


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
    if resume:
        check_resume_folder(out)
    doc = load_doc(scenario)
    fn = functools.partial(scenario_run, doc)
    # validate before starting any worker (and before reading the seed: a bad one names
    # the file and the key)
    sc = _prepared(json.dumps(doc, sort_keys=True))[0]
    seed = int(sc.seed if seed is None else seed)
    stats_path = Path(out) / "ensemble.parquet"

    def write_statistics(res) -> None:
        # inside run_montecarlo's guard: a failure here leaves the folder as it was
        flat = ensemble_statistics(out)
        flat.columns = [f"{c}.{s}" for c, s in flat.columns]
        tmp = stats_path.with_suffix(".parquet.tmp")
        flat.reset_index().to_parquet(tmp, index=False)
        tmp.replace(stats_path)

    res = run_montecarlo(fn, n, seed, out, executor=executor, workers=workers,
                         scheduler=scheduler, resume=resume, progress=progress,
                         finish=write_statistics, keep=("ensemble.parquet",))
    s = res.summary.drop(columns=["run", "epochs", "rejected"], errors="ignore")
    ensemble = {c: {"mean": float(s[c].mean()), "std": float(s[c].std(ddof=1)) if n > 1
                    else float("nan"),
                    **{f"p{p}": float(s[c].quantile(p / 100)) for p in (5, 50, 95)}}
                for c in s.columns}
    return {"n": res.n, "seed": res.seed, "executed": len(res.executed),
            "skipped": len(res.skipped), "seconds": res.seconds, "out": str(out),
            "files": {"runs": str(Path(out) / "runs"), "summary": str(Path(out) / "summary.parquet"),
                      "ensemble": str(stats_path)}, "ensemble": ensemble,
            "consistency": nees_consistency(s["nees_mean"].to_numpy(float))
            if "nees_mean" in s else None}


def nees_consistency(run_means: np.ndarray, states: int = _NAV,
                     probability: float = 0.99) -> dict[str, Any]:
    """Whether the filter is consistent on the ensemble: the mean over the runs of each
    run's mean NEES against the two-sided ``probability`` bounds of the mean of ``N``
    independent χ²(``states``) values, ``χ²_p(states·N) / N`` (Bar-Shalom, Li and
    Kirubarajan 2001, sec. 5.4.2). The bounds are those of one epoch; a run's time
    mean has less spread, so a mean outside them is surely inconsistent. An
    inconsistent filter (e.g. a scenario with sensor errors the filter does not model)
    is reported with a warning: the ensemble is still what it is."""
    from ..estimation.filters import chi2_ppf
    n = int(len(run_means))
    mean = float(np.mean(run_means)) if n else float("nan")
    lo, hi = (float(v) / n for v in chi2_ppf(np.array([(1 - probability) / 2,
                                                        (1 + probability) / 2]), states * n))
    ok = bool(lo <= mean <= hi)
    if not ok:
        warnings.warn(f"the filter is not consistent on this scenario: mean NEES {mean:.2f} "
                      f"over {n} runs, outside its {probability:.0%} bounds [{lo:.2f}, "
                      f"{hi:.2f}] for {states} states ({'over' if mean > hi else 'under'}"
                      "confident: sensor errors the filter does not model, or noise set "
                      "too " + ("low" if mean > hi else "high") + ")", UserWarning, stacklevel=2)
    return {"nees_mean": mean, "bounds": [lo, hi], "probability": probability,
            "states": states, "consistent": ok}


#: MC table columns and the filter states they are errors of (σ is sign-free)
MC_STATE_COLUMNS = {"north": "pos_n", "east": "pos_e", "down": "pos_d", "VN": "vel_n",
                    "VE": "vel_e", "VD": "vel_d", "att_n": "att_n", "att_e": "att_e",
                    "att_d": "att_d"}


def budget_scenario(path: str | Path) -> tuple[Scenario, dict[str, Any]]:
    """A scenario for ``strapdown budget``: a ``simulate`` or Monte Carlo TOML (its
    ``[integration]`` table checked and returned) or a gnss-ins-sim motion definition."""
    from ..io.detect import sniff
    if Path(path).is_file() and sniff(path) == "motion-def":
        from .simulate import load_scenario
        return load_scenario(path), dict(INTEGRATION_KEYS)
    doc = load_doc(path)
    doc = copy.deepcopy(doc)
    source = doc.pop("_source", str(path))
    integ = _integration_table(doc, source)
    return Scenario(doc, source), integ


def scenario_budget(scenario: str | Path | dict[str, Any], dt_cov: float | None = None
                    ) -> dict[str, Any]:
    """Aided error budget of a Monte Carlo scenario (:mod:`strapdown.analysis.aided_budget`).

    The covariance of the scenario's Monte Carlo filter (:func:`filter_config`: the
    same error model, process noise, initial σ, aids and measurement σ as
    :func:`scenario_run`) propagated and updated along the truth. It predicts the
    spread of a ``montecarlo`` ensemble of the scenario: for a consistent filter
    the σ of each state across runs.

    Parameters
    ----------
    scenario
        ``"demo"``, a TOML path or a document (needs ``[imu]`` and ``[gnss]``).
    dt_cov
        Covariance interval [s] (default: the filter's, 0.1 s).

    Returns
    -------
    dict
        ``mode`` (``"aided"``), ``aids``, ``filter``, ``states``, ``t_final``,
        ``final_sigma`` (state name to σ, SI), ``sigma_pos_h`` [m], ``sigma_att``
        [rad], and ``history`` (the DataFrame of σ at every epoch).
    """
    from ..analysis.aided_budget import aided_covariance, noise_free_aiding
    doc = load_doc(scenario)
    sc, t, g0, a0, truth, cfg = _prepared(json.dumps(doc, sort_keys=True))
    if dt_cov is not None:
        cfg = dataclasses.replace(cfg, dt_cov=float(dt_cov))
    frames = noise_free_aiding(truth, sc.aiding, sc.seed)
    hist = aided_covariance((t, g0, a0), frames, sc.profile.pva(), cfg)
    last = hist.iloc[-1]
    names = [c for c in hist.columns if c not in ("sigma_pos_h", "sigma_att")]
    return {"mode": "aided", "aids": sorted(frames, key=FILTER_AIDS.index),
            "gnss_velocity": bool("VN" in frames["gnss"].columns),
            "filter": "kf", "filter_config": cfg.filter, "states": cfg.states,
            "dt_cov": cfg.dt_cov, "t_final": float(hist.index[-1]),
            "final_sigma": {c: float(last[c]) for c in names},
            "sigma_pos_h": float(last["sigma_pos_h"]), "sigma_att": float(last["sigma_att"]),
            "history": hist}
