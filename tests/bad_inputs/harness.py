"""Harness of the generated bad-input suite: one :class:`Case` = one command line on bad input.

:func:`run_case` writes the case's input files into its own temporary folder, invokes the
typer app in-process (``typer.testing.CliRunner``, stderr separate) and asserts the
command-line contract of ``/work/shared/ARCHITECTURE.md`` for bad input:

- no traceback: no ``Traceback`` in the output and no exception escaping the command
  (``result.exception`` is ``None`` or a ``SystemExit``);
- the exit status is the expected one (2: bad input);
- stderr is exactly one line starting ``error: `` (no click ``Usage:`` block, no warning
  printed before it, no second line), containing every expected substring (the file name,
  ``line N``, the column, option or key) and no ``np.float64(`` / ``np.int64(``;
- no Python warning was issued during the run (a warning is printed on stderr by a real
  process: ``RuntimeWarning`` from numpy, ``UserWarning``, ``FutureWarning``, ...);
- the folder holds exactly the input files afterwards: no partial output, no leftover
  temporary file, no new folder (snapshot before and after, sizes and modification times
  of the inputs unchanged).
"""
from __future__ import annotations

import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence, Union

from typer.testing import CliRunner

from strapdown._jit import NOTICE

#: A file's content: text, bytes, a callable ``f(bases) -> str | bytes`` (``bases`` is the
#: session's :class:`Bases`), or :data:`FOLDER` for a directory.
Content = Union[str, bytes, Callable[[Any], Union[str, bytes]], object]
FOLDER = object()

#: warnings that a Python process does not print by default
_SILENT = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)


@dataclass(frozen=True)
class Case:
    """One bad-input command line.

    Attributes
    ----------
    id
        Unique id, ``area/command/what``.
    argv
        Arguments after ``strapdown``; ``{d}`` is replaced by the case's folder.
    files
        Input files to create in the folder: name -> content (see :data:`Content`).
    expect
        Substrings the one-line message must contain (``{d}`` replaced as in ``argv``).
    code
        Expected exit status (2: bad input).
    setup
        Optional ``f(folder)`` run after the files are written (e.g. ``chmod``); returns a
        skip reason or ``None``.
    """

    id: str
    argv: Sequence[str]
    files: Mapping[str, Content] = field(default_factory=dict)
    expect: Sequence[str] = ()
    code: int = 2
    setup: Callable[[Path], str | None] | None = None


def _snapshot(folder: Path) -> dict[str, tuple[str, int, int]]:
    snap = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            p = Path(root) / name
            st = p.lstat()
            kind = "dir" if p.is_dir() else "file"
            snap[str(p.relative_to(folder))] = (kind, st.st_size if kind == "file" else 0,
                                                st.st_mtime_ns if kind == "file" else 0)
    return snap


def write_files(case: Case, folder: Path, bases: Any) -> None:
    for name, content in case.files.items():
        path = folder / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if content is FOLDER:
            path.mkdir(exist_ok=True)
            continue
        if callable(content):
            content = content(bases)
        if isinstance(content, str):
            path.write_bytes(content.encode("utf-8"))
        else:
            path.write_bytes(content)


def _fill(text: str, folder: Path) -> str:
    return text.replace("{d}", str(folder))


_runner = CliRunner()


def invoke(argv: Sequence[str], folder: Path):
    """Invoke ``strapdown ARGV`` in-process; returns the click result and the warnings."""
    from strapdown.cli import app
    args = [_fill(a, folder) for a in argv]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = _runner.invoke(app, args, catch_exceptions=True)
    noisy = [w for w in caught if not issubclass(w.category, _SILENT)]
    return result, noisy


def check_case(case: Case, tmp_path: Path, bases: Any = None):
    """Run one case; returns ``(problems, result)``, problems as ``[(category, text)]``.

    Categories: ``traceback``, ``exit``, ``lines``, ``prefix``, ``unnamed``, ``numpy``,
    ``warning``, ``partial``, ``input``; ``skip`` when the setup cannot make the case.
    """
    folder = tmp_path / "case"
    folder.mkdir()
    write_files(case, folder, bases)
    if case.setup is not None:
        why = case.setup(folder)
        if why:
            return [("skip", why)], None
    before = _snapshot(folder)
    try:
        result, noisy = invoke(case.argv, folder)
    finally:
        for root, dirs, _ in os.walk(folder):     # undo a chmod of the setup
            for d in dirs:
                os.chmod(Path(root) / d, 0o755)
        os.chmod(folder, 0o755)
    after = _snapshot(folder)
    out, err = result.stdout, result.stderr
    exc = result.exception
    problems = []
    if exc is not None and not isinstance(exc, SystemExit):
        import traceback
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        problems.append(("traceback", f"exception escaped the command: "
                                      f"{type(exc).__name__}: {exc}\n{tb[-3000:]}"))
    elif "Traceback" in out + err:
        problems.append(("traceback", "traceback in the output"))
    if result.exit_code != case.code:
        problems.append(("exit", f"exit status {result.exit_code}, expected {case.code}"))
    # the one-time note of a first (cold-cache) kernel compile is not part of the message
    lines = [ln for ln in err.splitlines() if ln != NOTICE]
    if len(lines) != 1:
        problems.append(("lines", f"stderr has {len(lines)} lines, expected one"))
    line = lines[-1] if lines else ""
    if not line.startswith("error: "):
        problems.append(("prefix", "the (last) stderr line does not start with 'error: '"))
    missing = [s for s in (_fill(x, folder) for x in case.expect) if s not in line]
    if missing and line.startswith("error: "):
        problems.append(("unnamed", f"the message does not name {missing}"))
    if re.search(r"np\.(float|int)\d*\(", err):
        problems.append(("numpy", "numpy repr (np.float64(...)) in the message"))
    if noisy:
        problems.append(("warning", "warnings issued: " + "; ".join(
            f"{w.category.__name__}: {w.message} ({Path(w.filename).name}:{w.lineno})"
            for w in noisy[:3])))
    added = sorted(set(after) - set(before))
    changed = sorted(k for k in before if k in after and before[k] != after[k])
    removed = sorted(set(before) - set(after))
    if added:
        problems.append(("partial", f"output left behind: {added}"))
    if changed or removed:
        problems.append(("input", f"input files changed {changed} or removed {removed}"))
    return problems, result


def run_case(case: Case, tmp_path: Path, bases: Any = None) -> str:
    """Run one case and assert the bad-input contract; returns the error line."""
    problems, result = check_case(case, tmp_path, bases)
    if problems and problems[0][0] == "skip":
        import pytest
        pytest.skip(problems[0][1])
    if problems:
        raise AssertionError(f"{case.id}: " + "; ".join(t for _, t in problems)
                             + f"\n  argv: strapdown {' '.join(case.argv)}"
                             + f"\n  exit: {result.exit_code}\n  stderr: {result.stderr[-2000:]!r}"
                             + f"\n  stdout: {result.stdout[-500:]!r}")
    return result.stderr.strip()
