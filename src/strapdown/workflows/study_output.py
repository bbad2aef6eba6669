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

import math
import os
import secrets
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
    """``value`` must be finite (and > 0 / >= 0 / <= upper when asked)."""
    v = float(value)
    if not math.isfinite(v):
        raise OptionError(f"expected a finite number; got {v!r}", option)
    if positive and not v > 0:
        raise OptionError(f"expected a number > 0; got {v!r}", option)
    if nonneg and v < 0:
        raise OptionError(f"expected a number >= 0; got {v!r}", option)
    if upper is not None and v > upper:
        raise OptionError(f"expected a number <= {upper!r}; got {v!r}", option)
    return v


def check_output(path: str | os.PathLike | None, option: str) -> Path | None:
    """The output path of ``option``; its parent folder must exist (not created)."""
    if path is None:
        return None
    target = Path(path)
    parent = target.parent if str(target.parent) else Path(".")
    if target.is_dir():
        raise OptionError(f"'{target}' is a folder; expected a file name", option)
    if not parent.is_dir():
        raise OptionError(f"folder '{parent}' of '{target}' does not exist; create it first",
                          option)
    return target


def _tmp(target: Path) -> Path:
    return target.parent / f".{target.stem}.{os.getpid()}.{secrets.token_hex(4)}.tmp" \
        f"{target.suffix}"


class StudyOutputs:
    """Atomic writers of a study's outputs; on a failure :meth:`abort` removes them all.

    Use as a context manager: an exception inside removes what was written and
    re-raises (an ``OSError`` as :class:`OptionError` naming the option).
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

    def _replace(self, tmp: Path, target: Path, option: str, write) -> None:
        try:
            write(tmp)
            os.replace(tmp, target)
        except OSError as exc:
            raise OptionError(f"cannot write '{target}': {exc.strerror or exc}",
                              option) from None
        finally:
            if tmp.exists():
                tmp.unlink()
        self.written.append(target)

    def table(self, df: pd.DataFrame, path: Path | None, option: str = "--out") -> None:
        """Write ``df`` (without its index) as CSV."""
        if path is None:
            return
        self._replace(_tmp(path), path, option, lambda p: df.to_csv(p, index=False))

    def figure(self, fig: Any, path: Path | None, option: str = "--plot",
               dpi: int = 110) -> None:
        """Save a matplotlib figure (format from the extension)."""
        if path is None:
            return
        fmt = path.suffix.lstrip(".").lower() or "png"
        self._replace(_tmp(path), path, option, lambda p: fig.savefig(p, dpi=dpi, format=fmt))
