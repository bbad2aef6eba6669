"""Monte Carlo runner: N independent, reproducible runs streamed to Parquet files.

Every run ``i`` gets child ``i`` of ``numpy.random.SeedSequence(seed).spawn(n)``
whatever the executor and the completion order, so an ensemble depends only on
``(run_fn, n, seed)``. A run function takes that child SeedSequence and returns
``(summary, epochs)``: a flat dict of scalars and a per-epoch error table
(a DataFrame with a ``t`` column or index and numeric error columns).

Files in ``out_dir``::

    runs/run_000123.parquet   per-epoch table of run 123, summary in the schema metadata
    summary.parquet           one row per run (column ``run``), written at the end
    montecarlo.json           n, seed, run-function description (checked on resume)

Runs are written by the driving process as they finish (temporary file, then
``os.replace``), so a killed job leaves only complete run files (and at most
stray ``*.tmp`` files, ignored and overwritten) and ``resume=True`` runs only
the missing ones; the results are written by the client so that a remote Dask
cluster needs no shared file system.

A call that fails with an exception (a bad option or scenario, a run that raises,
a corrupt folder) leaves ``out_dir`` as it was (:class:`_OutputGuard`): the files it
wrote are removed, the files it overwrote restored, a folder it created deleted.
A killed or interrupted (``KeyboardInterrupt``) job keeps its complete run files,
for ``resume=True``.

Executors: ``"serial"``; ``"processes"`` (:class:`concurrent.futures.ProcessPoolExecutor`,
all cores by default); ``"dask"`` (``distributed.Client(scheduler)`` for an
address, else a ``LocalCluster`` of ``workers`` single-threaded worker
processes started and closed here).

Measured throughput (:func:`benchmark`, ``python benchmarks/montecarlo_throughput.py``: the
run of :func:`strapdown.workflows.montecarlo.scenario_run` on the shortened demo
flight, 157 s at 200 Hz, 21 states; busy 2-core machine)::

    n = 6 runs each          runs/s   s/run
    serial (in process)       4.54    0.220
    1 worker process          4.40    0.227
    2 worker processes        7.45    0.134   efficiency 0.85
    Dask LocalCluster, 2      6.03    0.166   efficiency 0.68 (warm workers)
    overhead per run (1 process vs serial): 7 ms

The process pool forks the driver, so its workers inherit the JIT-compiled
kernels and the cached ideal trajectory; Dask workers are fresh processes
(warmed once before timing) and add scheduling and serialisation per task.
A cold run (first in a process: synthesis, compilation) takes about 1.2 s.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np
import pandas as pd

from ..errors import InputError

__all__ = ["MonteCarloRunError", "MonteCarloResult", "run_montecarlo", "run_path", "read_run", "read_summary",
           "ensemble_statistics", "run_seeds", "throughput", "EXECUTORS", "PERCENTILES"]

EXECUTORS = ("serial", "processes", "dask")
#: Percentiles of the ensemble statistics
PERCENTILES = (5, 50, 95)
_META_KEY = b"strapdown.montecarlo.summary"
_MANIFEST = "montecarlo.json"

RunFn = Callable[[np.random.SeedSequence], "tuple[dict[str, Any], pd.DataFrame]"]
_RUN_NAME = re.compile(r"run_(\d+)\.parquet")
_NOT_MC = "not a strapdown Monte Carlo folder"
_CORRUPT = "corrupt run file; delete it or run without --resume"


class MonteCarloRunError(RuntimeError):
    """Run ``run`` of an ensemble raised (in process: the original exception is
    ``__cause__``); picklable, so it crosses process and Dask boundaries."""

    def __init__(self, message: str, run: int) -> None:
        super().__init__(message)
        self.run = int(run)

    def __reduce__(self):
        return type(self), (str(self), self.run)

    @classmethod
    def of(cls, run: int, exc: BaseException) -> "MonteCarloRunError":
        text = " ".join(str(exc).splitlines()) or type(exc).__name__
        return cls(f"Monte Carlo run {run} failed: {type(exc).__name__}: {text}", run)


@dataclass
class MonteCarloResult:
    """Outcome of :func:`run_montecarlo`.

    Attributes
    ----------
    out_dir
        The output directory.
    summary
        One row per run (``run`` column first), sorted by run.
    n, seed
        Ensemble size and seed.
    executed
        Runs computed by this call (the others were found on disk).
    skipped
        Runs found on disk and not redone (``resume=True``).
    seconds
        Wall time of this call.
    """

    out_dir: Path
    summary: pd.DataFrame
    n: int
    seed: int
    executed: list[int] = field(default_factory=list)
    skipped: list[int] = field(default_factory=list)
    seconds: float = 0.0

    def statistics(self) -> pd.DataFrame:
        """:func:`ensemble_statistics` of the stored runs."""
        return ensemble_statistics(self.out_dir)


def run_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """Child ``i`` of ``SeedSequence(seed).spawn(n)`` for every run ``i``."""
    return np.random.SeedSequence(int(seed)).spawn(int(n))


def run_path(out_dir: str | Path, i: int) -> Path:
    """Path of run ``i``'s file."""
    return Path(out_dir) / "runs" / f"run_{i:06d}.parquet"


def _pa():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - optional extra
        raise ImportError("the Monte Carlo files need pyarrow: pip install "
                          "'strapdown[parquet]'") from None
    return pa, pq


def _write_run(out_dir: Path, i: int, summary: dict[str, Any], epochs: pd.DataFrame) -> Path:
    """Write run ``i`` atomically: a process killed mid-write leaves only a ``.tmp`` file."""
    pa, pq = _pa()
    df = epochs.reset_index() if "t" not in epochs.columns else epochs.reset_index(drop=True)
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[_META_KEY] = json.dumps({"run": int(i), **summary}, default=_json_default).encode()
    table = table.replace_schema_metadata(meta)
    path = run_path(out_dir, i)
    tmp = path.with_name(path.name + f".{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)       # atomic on POSIX: readers see the old state or the whole file
    return path


def read_run(out_dir: str | Path, i: int) -> tuple[dict[str, Any], pd.DataFrame]:
    """The summary and the per-epoch table of stored run ``i``."""
    _, pq = _pa()
    path = run_path(out_dir, i)
    try:
        table = pq.read_table(path)
        summary = json.loads(table.schema.metadata[_META_KEY])
    except (OSError, ValueError, KeyError, TypeError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise InputError("no such run file", file=str(path)) from None
        raise InputError(_CORRUPT, file=str(path)) from None
    return summary, table.to_pandas()


def _run_summary(path: Path) -> dict[str, Any]:
    """The summary stored in a run file; InputError naming the file if it is not one."""
    _, pq = _pa()
    try:
        summary = json.loads(pq.read_schema(path).metadata[_META_KEY])
    except (OSError, ValueError, KeyError, TypeError):
        # pyarrow raises ArrowInvalid (a ValueError) or OSError on a truncated file,
        # a missing schema metadata is a Parquet file of someone else
        raise InputError(_CORRUPT, file=str(path)) from None
    if not isinstance(summary, dict) or "run" not in summary:
        raise InputError(_CORRUPT, file=str(path))
    return summary


def _run_files(out_dir: Path) -> dict[int, Path]:
    """Run index to file of the stored runs; a ``run_*.parquet`` with another name is an
    InputError naming it."""
    out = {}
    for p in sorted((Path(out_dir) / "runs").glob("run_*.parquet")):
        m = _RUN_NAME.fullmatch(p.name)
        if m is None:
            raise InputError(f"{_NOT_MC}: expected run files named run_NNNNNN.parquet",
                             file=str(p))
        out[int(m.group(1))] = p
    return out


def read_summary(out_dir: str | Path) -> pd.DataFrame:
    """Per-run summaries of every stored run (``run`` column, sorted), from the run files."""
    rows = [_run_summary(p) for p in _run_files(Path(out_dir)).values()]
    df = pd.DataFrame(rows)
    return df.sort_values("run").reset_index(drop=True) if len(df) else df


def _stored_runs(out_dir: Path, n: int) -> set[int]:
    """The stored runs below ``n``, each checked to be a readable run file."""
    done = set()
    for i, p in _run_files(out_dir).items():
        if i < n:
            _run_summary(p)
            done.add(i)
    return done


def _read_manifest(path: Path) -> dict[str, Any]:
    try:
        old = json.loads(path.read_text())
    except (OSError, ValueError, UnicodeDecodeError):
        raise InputError(f"{_NOT_MC} (expected a JSON object with n, seed, run_fn)",
                         file=str(path)) from None
    if not isinstance(old, dict) or not {"n", "seed", "run_fn"} <= set(old):
        raise InputError(f"{_NOT_MC} (expected a JSON object with n, seed, run_fn)",
                         file=str(path))
    return old


def _check_manifest(out_dir: Path, manifest: dict[str, Any], resume: bool) -> None:
    """Check the stored manifest against this ensemble (read only: nothing is written)."""
    path = out_dir / _MANIFEST
    if path.exists():
        old = _read_manifest(path) if resume else None
        if resume:
            same = {k: old.get(k) for k in ("seed", "run_fn")} == \
                {k: manifest.get(k) for k in ("seed", "run_fn")}
            if not same:
                raise InputError(f"cannot resume, the stored ensemble has seed "
                                 f"{old.get('seed')} / run {old.get('run_fn')!r}, not "
                                 f"{manifest['seed']} / {manifest['run_fn']!r}", file=str(path))
    elif resume and (out_dir / "runs").is_dir() and any((out_dir / "runs").glob("run_*.parquet")):
        raise InputError(f"missing; run files without {_MANIFEST} are {_NOT_MC}, cannot resume",
                         file=str(path))


def _write_manifest(out_dir: Path, manifest: dict[str, Any]) -> None:
    path = out_dir / _MANIFEST
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(manifest, indent=1, default=_json_default))
    os.replace(tmp, path)


class _OutputGuard:
    """Undo the file changes of a failed call in an output folder.

    Records whether the folder existed and which entries it held; files about to
    be overwritten are kept (small top-level files in memory, run files renamed to
    ``*.bak``). :meth:`rollback` (on an exception) removes every new entry and puts
    the kept files back; :meth:`commit` drops the kept copies.
    """

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.existed = out_dir.exists()
        self.runs_existed = (out_dir / "runs").exists()
        self.before = self._entries() if self.existed else set()
        self.saved: dict[Path, bytes] = {}
        self.moved: list[tuple[Path, Path]] = []

    def _entries(self) -> set[Path]:
        out = set(self.out_dir.iterdir())
        if (self.out_dir / "runs").is_dir():
            out |= set((self.out_dir / "runs").iterdir())
        return out

    def keep(self, path: Path) -> None:
        """Remember the content of a (small) file this call will overwrite."""
        if path.is_file() and path not in self.saved:
            self.saved[path] = path.read_bytes()

    def set_aside(self, path: Path) -> None:
        """Move an existing run file out of the way (restored on rollback)."""
        if path.is_file():
            bak = path.with_name(path.name + f".{os.getpid()}.bak")
            os.replace(path, bak)
            self.moved.append((path, bak))

    def commit(self) -> None:
        for _, bak in self.moved:
            bak.unlink(missing_ok=True)

    def rollback(self) -> None:
        if not self.existed:
            shutil.rmtree(self.out_dir, ignore_errors=True)
            return
        for path, bak in self.moved:      # first: the set-aside copies are new entries too
            os.replace(bak, path)
        for p in self._entries() - self.before:
            if p.is_dir():
                shutil.rmtree(p, ignore_errors=True)
            else:
                p.unlink(missing_ok=True)
        for path, data in self.saved.items():
            path.write_bytes(data)
        if not self.runs_existed:
            shutil.rmtree(self.out_dir / "runs", ignore_errors=True)


def _call(run_fn: RunFn, i: int, ss: np.random.SeedSequence
          ) -> tuple[int, dict[str, Any], pd.DataFrame]:
    """Worker task (module level, so picklable): one run with its own seed."""
    try:
        summary, epochs = run_fn(ss)
    except Exception as exc:      # the run's index travels with its error
        raise MonteCarloRunError.of(i, exc) from exc
    return i, summary, epochs


def _describe(run_fn: Any) -> str:
    import functools
    if isinstance(run_fn, functools.partial):
        return f"{_describe(run_fn.func)}{tuple(map(_short, run_fn.args))}"
    return f"{getattr(run_fn, '__module__', '?')}.{getattr(run_fn, '__qualname__', repr(run_fn))}"


def _short(a: Any) -> str:
    s = a if isinstance(a, str) else json.dumps(a, sort_keys=True, default=str)
    import hashlib
    # a stable digest (the built-in hash is salted per process)
    return s if len(s) < 200 else f"<{len(s)} chars, sha256 {hashlib.sha256(s.encode()).hexdigest()[:16]}>"


def _results_serial(run_fn, todo, seeds) -> Iterable:
    for i in todo:
        yield _call(run_fn, i, seeds[i])


def _results_processes(run_fn, todo, seeds, workers) -> Iterable:
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count()) as pool:
        futures = [pool.submit(_call, run_fn, i, seeds[i]) for i in todo]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            for fut in futures:      # on an error or an interrupted consumer: no new runs
                fut.cancel()


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ImportError("executor 'dask' needs dask: pip install "
                          "'strapdown[distributed]'") from None
    return distributed


def _results_dask(run_fn, todo, seeds, workers, scheduler) -> Iterable:
    distributed = _import_distributed()
    cluster = None
    if scheduler is None:
        # single-threaded worker processes: the runs are CPU bound and hold the GIL
        cluster = distributed.LocalCluster(n_workers=workers or os.cpu_count(),
                                           threads_per_worker=1, processes=True,
                                           dashboard_address=None)
        client = distributed.Client(cluster)
    else:
        client = distributed.Client(scheduler)
    try:
        # pure=False: every run is a distinct task even with equal arguments
        futures = client.map(_call, [run_fn] * len(todo), list(todo),
                             [seeds[i] for i in todo], pure=False)
        try:
            for fut, res in distributed.as_completed(futures, with_results=True):
                yield res
        finally:
            client.cancel(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_montecarlo(run_fn: RunFn, n: int, seed: int, out_dir: str | Path,
                   executor: str = "serial", workers: int | None = None,
                   scheduler: str | None = None, resume: bool = False,
                   progress: bool = True,
                   finish: Callable[[MonteCarloResult], None] | None = None,
                   keep: tuple[str, ...] = ()) -> MonteCarloResult:
    """Run ``n`` independent runs of ``run_fn`` and stream the results to ``out_dir``.

    Parameters
    ----------
    run_fn
        ``run_fn(seed_seq) -> (summary, epochs)``; picklable (module-level function or
        ``functools.partial`` of one) for ``"processes"`` and ``"dask"``.
    n
        Number of runs.
    seed
        Seed of the ensemble: run ``i`` gets ``SeedSequence(seed).spawn(n)[i]``.
    out_dir
        Output directory (created).
    executor
        ``"serial"``, ``"processes"`` or ``"dask"`` (``"dask"`` implied by ``scheduler``).
    workers
        Worker processes (default: all cores); ignored with ``scheduler``.
    scheduler
        Address of a running Dask scheduler (``tcp://host:port``).
    resume
        Skip runs whose files exist (same seed and run function required).
        Without it, existing run files are recomputed and overwritten.
    progress
        Show a rich progress bar (stderr).
    finish
        Called with the result after the summary is written, inside the guard: a
        failure there rolls the folder back too (the caller's derived files).
    keep
        Names of the top-level files ``finish`` overwrites (restored on a failure).

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    InputError
        ``resume`` on a folder that is not a Monte Carlo folder of this ensemble
        (naming ``montecarlo.json``) or with a corrupt run file (naming it).
    MonteCarloRunError
        A run raised; the folder is left as it was before the call.
    """
    tic = time.perf_counter()
    if scheduler is not None:
        executor = "dask"
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {EXECUTORS}, not {executor!r}")
    if isinstance(n, bool) or int(n) != n or int(n) < 1:
        raise ValueError(f"n must be a whole number >= 1, got {n!r}")
    if workers is not None and (isinstance(workers, bool) or int(workers) != workers
                                or int(workers) < 1):
        raise ValueError(f"workers must be a whole number >= 1, got {workers!r}")
    if executor == "dask":
        _import_distributed()       # fail before any file is written
    _pa()
    n = int(n)
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError("exists and is not a folder; expected an output folder",
                         file=str(out_dir))
    manifest = {"n": n, "seed": int(seed), "run_fn": _describe(run_fn)}
    # every check before the first write: a refused call leaves the folder as it was
    _check_manifest(out_dir, manifest, resume)
    done = _stored_runs(out_dir, n) if resume and out_dir.is_dir() else set()
    seeds = run_seeds(seed, n)
    todo = [i for i in range(n) if i not in done]
    guard = _OutputGuard(out_dir)
    try:
        (out_dir / "runs").mkdir(parents=True, exist_ok=True)
        for name in (_MANIFEST, "summary.parquet", *keep):
            guard.keep(out_dir / name)
        for i in todo:
            guard.set_aside(run_path(out_dir, i))
        _write_manifest(out_dir, manifest)
        executed = _execute(run_fn, todo, seeds, executor, workers, scheduler, out_dir,
                            progress, n, len(done))
        summary = read_summary(out_dir)
        summary = summary.loc[summary["run"] < n].reset_index(drop=True)
        pa, pq = _pa()
        pq.write_table(pa.Table.from_pandas(summary, preserve_index=False),
                       out_dir / "summary.parquet.tmp")
        os.replace(out_dir / "summary.parquet.tmp", out_dir / "summary.parquet")
        result = MonteCarloResult(out_dir, summary, n, int(seed), sorted(executed),
                                  sorted(done), 0.0)
        if finish is not None:
            finish(result)
    except Exception:
        guard.rollback()
        raise
    guard.commit()
    result.seconds = time.perf_counter() - tic
    return result


def _execute(run_fn, todo, seeds, executor, workers, scheduler, out_dir, progress, n,
             n_done) -> list[int]:
    """Compute the runs ``todo`` and write each as it finishes; the runs written."""
    if executor == "serial":
        results = _results_serial(run_fn, todo, seeds)
    elif executor == "processes":
        results = _results_processes(run_fn, todo, seeds, workers)
    else:
        results = _results_dask(run_fn, todo, seeds, workers, scheduler)
    executed = []
    bar = None
    if progress:
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn, TimeRemainingColumn)
        bar = Progress(TextColumn("Monte Carlo"), BarColumn(), MofNCompleteColumn(),
                       TimeElapsedColumn(), TimeRemainingColumn(),
                       console=Console(stderr=True))
        bar.start()
        task = bar.add_task("runs", total=n, completed=n_done)
    try:
        for i, summary, epochs in results:
            _write_run(out_dir, i, summary, epochs)
            executed.append(i)
            if bar is not None:
                bar.advance(task)
    finally:
        if bar is not None:
            bar.stop()
    return executed


def ensemble_statistics(out_dir: str | Path, columns: list[str] | None = None
                        ) -> pd.DataFrame:
    """Statistics across runs at each epoch, from the stored run files.

    Parameters
    ----------
    out_dir
        Directory of :func:`run_montecarlo`.
    columns
        Error columns (default: every numeric column but ``t``).

    Returns
    -------
    DataFrame
        Indexed by ``t``; columns ``(component, stat)`` with ``stat`` in ``count``,
        ``mean``, ``std`` (ddof 1), ``p5``, ``p50``, ``p95``. Runs lacking an
        epoch (e.g. a rejected fix) simply do not count there.
    """
    _, pq = _pa()
    paths = sorted((Path(out_dir) / "runs").glob("run_*.parquet"))
    if not paths:
        raise ValueError(f"{out_dir}: no run files")
    frames = [pq.read_table(p).to_pandas() for p in paths]
    cols = columns or [c for c in frames[0].columns
                       if c != "t" and pd.api.types.is_numeric_dtype(frames[0][c])]
    # stack as (run, epoch) so every statistic is one vectorised reduction per epoch
    data = pd.concat(frames, keys=range(len(frames)), names=["run", "row"])
    g = data.groupby("t", sort=True)[cols]
    parts = {"count": g.count(), "mean": g.mean(), "std": g.std(ddof=1)}
    for p in PERCENTILES:
        parts[f"p{p}"] = g.quantile(p / 100.0)
    out = pd.concat(parts, axis=1).swaplevel(0, 1, axis=1)
    order = [(c, s) for c in cols for s in parts]
    return out[order]


def _json_default(o: Any):
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


# ----------------------------------------------------------------------------- scaling
def throughput(n: int, workers: int, executor: str = "processes", *,
               run_fn: RunFn, seed: int = 1) -> dict[str, float]:
    """Runs per second of an ensemble of ``n`` runs (a measurement, for a benchmark).

    Parameters
    ----------
    n
        Runs.
    workers
        Worker processes (``executor="serial"``: ignored, one process).
    executor
        As in :func:`run_montecarlo` (``"dask"``: a LocalCluster started for it,
        whose start-up is excluded from the time: the client is created first).
    run_fn
        The run function (:func:`run_montecarlo`), e.g.
        :func:`strapdown.workflows.montecarlo.default_run_fn` (the shortened demo).
    seed
        Ensemble seed.

    Returns
    -------
    dict
        ``n``, ``workers``, ``seconds``, ``runs_per_s``, ``seconds_per_run``.
    """
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        if executor == "dask":
            distributed = _import_distributed()
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                          processes=True, dashboard_address=None) as cluster:
                # warm the workers (imports, JIT) as a long-lived cluster would be
                with distributed.Client(cluster) as c:
                    c.run(_warm, run_fn)
                tic = time.perf_counter()
                run_montecarlo(run_fn, n, seed, tmp, scheduler=cluster.scheduler_address,
                               progress=False)
                sec = time.perf_counter() - tic
        else:
            tic = time.perf_counter()
            run_montecarlo(run_fn, n, seed, tmp, executor=executor, workers=workers,
                           progress=False)
            sec = time.perf_counter() - tic
    w = 1 if executor == "serial" else workers
    return {"n": n, "workers": w, "executor": executor, "seconds": sec,
            "runs_per_s": n / sec, "seconds_per_run": sec / n}


def _warm(run_fn: RunFn) -> None:
    run_fn(np.random.SeedSequence(0))


def benchmark(run_fn: RunFn, n: int = 8) -> dict[str, Any]:
    """Throughput of ``run_fn`` serial, 1 and 2 local worker processes and a 2-worker
    LocalCluster (``python benchmarks/montecarlo_throughput.py``: the shortened demo).

    ``efficiency`` = rate(2 workers) / (2 rate(1 worker)); ``overhead_per_run_s`` =
    per-run time of 1 worker process minus that of the serial (in-process) run
    (pickling, process start-up and JIT compilation spread over the runs).
    """
    _warm(run_fn)                  # in-process JIT warm-up so that serial is the steady state
    out = {"serial": throughput(n, 1, "serial", run_fn=run_fn),
           "processes_1": throughput(n, 1, "processes", run_fn=run_fn),
           "processes_2": throughput(n, 2, "processes", run_fn=run_fn),
           "dask_2": throughput(n, 2, "dask", run_fn=run_fn)}
    out["efficiency_processes"] = out["processes_2"]["runs_per_s"] / (
        2 * out["processes_1"]["runs_per_s"])
    out["efficiency_dask"] = out["dask_2"]["runs_per_s"] / (2 * out["processes_1"]["runs_per_s"])
    out["overhead_per_run_s"] = (out["processes_1"]["seconds_per_run"]
                                 - out["serial"]["seconds_per_run"])
    return out

