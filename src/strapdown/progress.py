"""Progress display of long command-line jobs (rich, on stderr).

:class:`JobProgress` is a context manager: a spinner with the job's name and the
elapsed time, and a bar once a total is known (``progress.total = n``; calling
the object advances it, ``progress.step("writing")`` renames the stage). It
shows only when stderr is a terminal, and only after :data:`DELAY` seconds, so
quick runs, pipes and tests print nothing; it never writes to stdout (``--json``
stays clean).
"""
from __future__ import annotations

import sys
import threading
import time

__all__ = ["DELAY", "JobProgress"]

#: A job shows its progress only once it has run this long [s].
DELAY = 1.0


class JobProgress:
    """Spinner + optional bar for one job (see the module notes).

    Parameters
    ----------
    description
        Name of the job (``"INS/GNSS integration"``).
    total
        Number of units of work, if known (IMU samples, runs).
    enabled
        None: when stderr is a terminal.
    """

    def __init__(self, description: str, total: int | None = None,
                 enabled: bool | None = None) -> None:
        self.description = description
        self._total = total
        self._done = 0
        self._in_stage = False
        self._enabled = sys.stderr.isatty() if enabled is None else enabled
        self._bar = None
        self._task = None
        self._t0 = time.perf_counter()

    def __enter__(self) -> JobProgress:
        if self._enabled:
            from rich.console import Console
            from rich.progress import (BarColumn, Progress, SpinnerColumn, TextColumn,
                                       TimeElapsedColumn)
            self._bar = Progress(SpinnerColumn(), TextColumn("{task.description}"),
                                 BarColumn(), TimeElapsedColumn(),
                                 console=Console(stderr=True), transient=True,
                                 auto_refresh=True)
            self._bar.start()
            self._task = self._bar.add_task(self.description, total=self._total,
                                            visible=False)
            self._timer = threading.Timer(DELAY, self._reveal)
            self._timer.daemon = True
            self._timer.start()
        return self

    def _reveal(self) -> None:
        if self._bar is not None:
            self._bar.update(self._task, visible=True)

    def _show(self) -> None:
        if self._bar is not None and time.perf_counter() - self._t0 >= DELAY:
            self._bar.update(self._task, visible=True)

    @property
    def total(self) -> int | None:
        return self._total

    @total.setter
    def total(self, n: int | None) -> None:
        self._total = n
        if self._bar is not None:
            self._bar.update(self._task, total=n)

    def __call__(self, n: int = 1) -> None:
        """Advance by ``n`` units."""
        self._done += n
        if self._bar is not None:
            self._bar.update(self._task, completed=self._done)
            self._show()

    def update(self, done: int, total: int) -> None:
        """Set the progress to ``done`` of ``total`` units (the ``progress(done, total)``
        callback of :func:`strapdown.estimation.integration.integrate`)."""
        if total != self._total:
            self.total = total
        self._done = done
        if self._bar is not None:
            self._bar.update(self._task, completed=done)

    def stage(self, name: str | None) -> None:
        """Complete the current stage (one unit) and start ``name`` (None: the last one is
        done). For jobs whose total is their number of stages."""
        if self._in_stage:
            self(1)
        self._in_stage = name is not None
        if name is not None:
            self.step(name)

    def step(self, stage: str) -> None:
        """Show the current stage after the job's name."""
        if self._bar is not None:
            self._bar.update(self._task, description=f"{self.description}: {stage}")
            self._show()

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._timer.cancel()
            self._bar.stop()
            self._bar = None
