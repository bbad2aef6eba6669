"""Option parsing and atomic outputs shared by the ``strapdown study`` commands.

Every study command validates its options before it runs (one-line
:class:`~strapdown.errors.OptionError` naming the option and the expected form,
exit 2), checks that the folder of each output file exists before the work
starts (a missing parent folder is an error naming the path; no folder is
created), and writes its CSV table and figure atomically (temporary file in
the target folder, then :func:`os.replace`; on a failure the temporary file is
removed and nothing is left, an earlier file written by the same command is
removed too: :class:`StudyOutputs`).
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pandas as pd

from ..errors import OptionError

__all__ = ["parse_floats", "parse_ints", "check_number", "check_output", "StudyOutputs"]


def parse_floats(text: str, option: str, *, positive: bool = False, nonneg: bool = False,
                 example: str = "0.001,0.01") -> list[float]:
    """Comma-separated finite numbers of option ``option`` (e.g. ``--steps``)."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise OptionError(f"expected comma-separated numbers, e.g. {example}; got "
                          f"{text!r}", option) from None
    if not vals:
        raise OptionError(f"expected at least one number, e.g. {example}", option)
    for v in vals:
        check_number(v, option, positive=positive, nonneg=nonneg)
    return vals


def parse_ints(text: str, option: str, *, positive: bool = True,
               example: str = "8,16,24") -> list[int]:
    """Comma-separated integers of option ``option``."""
    parts = [p.strip() for p in str(text).split(",") if p.strip()]
    try:
        vals = [int(p) for p in parts]
    except ValueError:
        raise OptionError(f"expected comma-separated integers, e.g. {example}; got "
                          f"{text!r}", option) from None
    if not vals:
        raise OptionError(f"expected at least one integer, e.g. {example}", option)
    if positive and min(vals) < 1:
        raise OptionError(f"expected integers >= 1, e.g. {example}; got {text!r}", option)
    return vals


def check_number(value: float, option: str, *, positive: bool = False,
                 nonneg: bool = False, upper: float | None = None) -> float:
    """``value`` must be finite (and > 0 / >= 0 / <= upper when asked): the shared option
    check :func:`strapdown.cli_checks.check_number` in the studies' short form."""
    from ..cli_checks import check_number as _check
    low = 0.0 if (positive or nonneg) else None
    return float(_check(value, option, "a number", low=low, low_open=positive, high=upper))


def check_output(path: str | os.PathLike | None, option: str) -> Path | None:
    """The output path of ``option`` (:func:`strapdown.io.atomic.check_output_path`: not a
    folder, its folder exists and is writable, not created); None when not given."""
    if path is None:
        return None
    from ..io.atomic import check_output_path
    check_output_path(path, option)
    return Path(path)


class StudyOutputs:
    """Atomic writers of a study's outputs; on a failure :meth:`abort` removes them all.

    Use as a context manager: an exception inside removes what was written and
    re-raises (an ``OSError`` as an :class:`InputError` naming the target).
    """

    def __init__(self) -> None:
        self.written: list[Path] = []

    def __enter__(self) -> StudyOutputs:
        return self

    def __exit__(self, exc_type, exc, tb) -> bool:
        if exc is None:
            return False
        self.abort()
        return False

    def abort(self) -> None:
        for p in self.written:
            try:
                p.unlink()
            except OSError:
                pass
        self.written = []

    def _replace(self, target: Path, write) -> None:
        """``write(tmp)`` to a temporary file renamed over ``target``
        (:func:`strapdown.io.atomic.atomic_path`: an ``OSError`` names ``target``)."""
        from ..io.atomic import atomic_path
        with atomic_path(target) as tmp:
            write(tmp)
        self.written.append(target)

    def table(self, df: pd.DataFrame, path: Path | None) -> None:
        """Write ``df`` (without its index) as CSV."""
        if path is None:
            return
        self._replace(path, lambda p: df.to_csv(p, index=False))

    def figure(self, fig: Any, path: Path | None, dpi: int = 110) -> None:
        """Save a matplotlib figure (format from the extension)."""
        if path is None:
            return
        fmt = path.suffix.lstrip(".").lower() or "png"
        self._replace(path, lambda p: fig.savefig(p, dpi=dpi, format=fmt))
