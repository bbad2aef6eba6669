r"""One runner for the parameter sweeps and Monte Carlo runs of the design studies.

:func:`run_sweep` evaluates a function on a list of cases (dicts of keyword
arguments) over all local cores with :class:`concurrent.futures.ProcessPoolExecutor`,
shows a :mod:`rich` progress bar, and returns one tidy table whose row order is the
order of the cases (never the order of completion), so a sweep is reproducible
whatever the number of workers.

Seeds
-----
With ``seed`` given, case ``i`` receives ``case["seed"]``: a 64-bit integer drawn from
the ``i``-th child of ``numpy.random.SeedSequence(seed)`` (``SeedSequence.spawn``). The
children are statistically independent streams (O'Neill, *PCG*, 2014; NumPy's
"Parallel random number generation"), and the seed of a case depends only on ``seed``
and its index — not on the worker that runs it — so results do not change with
``workers``. A case that already has a ``"seed"`` key keeps it.

Errors
------
An exception in a case is re-raised in the caller as :class:`SweepCaseError` naming the
case index and its parameters (``on_error="raise"``, default), or recorded in an
``error`` column of the table (``on_error="record"``) so that the other cases survive.
"""
from __future__ import annotations

import os
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, Callable, Mapping, Sequence

import numpy as np
import pandas as pd

__all__ = ["SweepCaseError", "case_seeds", "run_sweep"]


class SweepCaseError(RuntimeError):
    """A case of :func:`run_sweep` failed; ``index`` and ``case`` identify it."""

    def __init__(self, index: int, case: Mapping[str, Any], message: str) -> None:
        super().__init__(f"sweep case {index} {dict(case)!r} failed: {message}")
        self.index = index
        self.case = dict(case)


def case_seeds(seed: int | None, n: int) -> list[int]:
    """Independent 64-bit seeds of ``n`` cases from ``SeedSequence(seed).spawn(n)``."""
    children = np.random.SeedSequence(seed).spawn(n)
    return [int(c.generate_state(1, dtype=np.uint64)[0]) for c in children]


def _call(func: Callable[..., Any], index: int, case: dict[str, Any], unpack: bool = True
          ) -> tuple[int, list[dict[str, Any]] | None, str | None]:
    """Run one case; return ``(index, rows, error)`` (picklable, never raises)."""
    try:
        out = func(**case) if unpack else func(dict(case))
    except Exception as exc:  # noqa: BLE001 - reported with the case by the caller
        tb = traceback.format_exception_only(type(exc), exc)[-1].strip()
        return index, None, tb
    if out is None:
        rows: list[dict[str, Any]] = [{}]
    elif isinstance(out, pd.DataFrame):
        rows = out.to_dict(orient="records")
    elif isinstance(out, Mapping):
        rows = [dict(out)]
    else:
        rows = [dict(r) for r in out]
    return index, rows, None


def run_sweep(func: Callable[..., Any], cases: Sequence[Mapping[str, Any]],
              workers: int | None = None, progress: bool = True, seed: int | None = None,
              on_error: str = "raise", description: str = "sweep", unpack: bool = True
              ) -> pd.DataFrame:
    """Evaluate ``func(**case)`` for every case, in parallel, into one tidy table.

    Parameters
    ----------
    func
        A module-level (picklable) function taking the case's keys as keyword arguments
        (or the case dict, ``unpack=False``) and returning a dict (one row), a list
        of dicts or a DataFrame (several rows),
        or ``None``.
    cases
        The cases: dicts of keyword arguments. Their keys become the first columns.
    workers
        Number of processes; ``None`` uses ``os.cpu_count()``. ``1`` (or a single
        case) runs serially in this process (no pickling, easy debugging).
    progress
        Show a rich progress bar (on stderr).
    seed
        Root of the per-case seeds (see the module docstring); ``None``: cases get no
        seed unless they carry one.
    on_error
        ``'raise'``: raise :class:`SweepCaseError` for the first failed case (in case
        order); ``'record'``: keep going and put the message in an ``error`` column.
    description
        Label of the progress bar.
    unpack
        ``True``: call ``func(**case)``; ``False``: call ``func(case)`` with the dict.

    Returns
    -------
    pandas.DataFrame
        The case parameters joined with the rows ``func`` returned, in case order.
    """
    if on_error not in ("raise", "record"):
        raise ValueError(f"on_error must be 'raise' or 'record', got {on_error!r}")
    cases = [dict(c) for c in cases]
    if seed is not None:
        for c, s in zip(cases, case_seeds(seed, len(cases))):
            c.setdefault("seed", s)
    n = len(cases)
    if workers is None:
        workers = os.cpu_count() or 1
    workers = max(1, min(int(workers), n)) if n else 1
    results: list[tuple[list[dict[str, Any]] | None, str | None]] = [(None, None)] * n

    bar = None
    if progress and n:
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                                   TimeElapsedColumn, TimeRemainingColumn)
        bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                       TimeElapsedColumn(), TimeRemainingColumn(),
                       console=Console(stderr=True), transient=True)
    task = None
    try:
        if bar is not None:
            bar.start()
            task = bar.add_task(f"{description} ({workers} worker{'s' * (workers > 1)})",
                                total=n)
        if workers == 1:
            for i, c in enumerate(cases):
                _, rows, err = _call(func, i, c, unpack)
                results[i] = (rows, err)
                if bar is not None:
                    bar.advance(task)
                if err is not None and on_error == "raise":
                    raise SweepCaseError(i, c, err)
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                futures = [pool.submit(_call, func, i, c, unpack) for i, c in enumerate(cases)]
                for fut in as_completed(futures):
                    i, rows, err = fut.result()
                    results[i] = (rows, err)
                    if bar is not None:
                        bar.advance(task)
            if on_error == "raise":
                for i, (_, err) in enumerate(results):
                    if err is not None:
                        raise SweepCaseError(i, cases[i], err)
    finally:
        if bar is not None:
            bar.stop()

    records: list[dict[str, Any]] = []
    for c, (rows, err) in zip(cases, results):
        if err is not None:
            records.append({**c, "error": err})
            continue
        for r in rows or [{}]:
            records.append({**c, **r})
    df = pd.DataFrame.from_records(records)
    if on_error == "record" and "error" not in df.columns:
        df["error"] = None
    return df
