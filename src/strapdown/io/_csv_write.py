"""Writing generic CSV files atomically.

:func:`write_csv_atomic` (a DataFrame) and :func:`write_columns_atomic` (column
arrays) write through a temporary file in the target folder, flushed, synced and
renamed over the target (:func:`strapdown.io.atomic.atomic_path`): no partial file
ever appears under the target name, and an error names the target, never the
temporary file. :func:`atomic_text` and :func:`atomic_binary` do the same for any
text or bytes. Numeric columns in ``%.17g`` are written by the compiled renderer of
:mod:`strapdown.io._csv_fast` (the bytes of Python's ``"%.17g" % x``); the rest row
by row in Python. Neither needs pyarrow.
"""
from __future__ import annotations

import itertools
import math
import os
from collections.abc import Sequence
from contextlib import contextmanager

import numpy as np
import pandas as pd

__all__ = ["write_csv_atomic", "write_columns_atomic", "atomic_text", "atomic_binary"]


def _csv_quote(text: str) -> str:
    if any(ch in text for ch in ',"\n\r') or text != text.strip() or text.startswith("#"):
        return '"' + text.replace('"', '""') + '"'
    return text


def _column_format(values: np.ndarray, float_format: str | None) -> tuple[str, list]:
    """printf code and Python values of one column."""
    kind = values.dtype.kind
    if kind == "f":
        return (float_format or "%r"), values.astype(np.float64, copy=False).tolist()
    if kind in "iu":
        return "%d", values.tolist()
    if kind == "b":
        return "%s", values.tolist()
    return "%s", [_csv_quote("" if v is None or (isinstance(v, float) and math.isnan(v))
                             else str(v)) for v in values.tolist()]


@contextmanager
def _atomic_open(path: str | os.PathLike, mode: str, **kwargs):
    """Open the temporary file of :func:`strapdown.io.atomic.atomic_path` (same rules:
    renamed over ``path`` when the block completes, removed on any error, an
    ``OSError`` on it or on ``path`` reported as an :class:`InputError` naming
    ``path``, never the temporary name)."""
    from strapdown.io.atomic import atomic_path

    with atomic_path(path) as tmp:
        with open(tmp, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())


def atomic_text(path: str | os.PathLike, encoding: str = "utf-8"):
    """Open a text file for writing that appears under ``path`` only when complete.

    The data go to a temporary file in the same folder, flushed and synced, then
    :func:`os.replace` moves it over ``path`` and the folder is synced (the rename
    is durable); on any error the temporary file is removed and nothing is left. A
    missing folder is an :class:`InputError` naming the file. (A context manager.)
    """
    return _atomic_open(path, "x", encoding=encoding, newline="\n")


def atomic_binary(path: str | os.PathLike):
    """:func:`atomic_text` for bytes: a binary file object that appears under ``path``
    only when the block completes (temporary file, fsync, :func:`os.replace`)."""
    return _atomic_open(path, "xb")


def write_csv_atomic(df: pd.DataFrame, path: str | os.PathLike,
                     float_format: str | None = "%.17g", *,
                     comments: Sequence[str] = ()) -> None:
    """Write the columns of ``df`` as CSV, atomically.

    The text goes to a temporary file in the target directory, which is
    flushed, synced and renamed over ``path`` with :func:`os.replace`; on any
    exception the temporary file is removed and ``path`` is untouched (an old
    file stays as it was; no partial file appears).

    Parameters
    ----------
    df
        The columns to write, in order; the index is not written (move it to a
        column first, as :func:`write_trajectory` does for ``t``).
    path
        Final file name.
    float_format
        printf format of float columns; ``"%.17g"`` (default) round-trips every
        float64; ``None`` writes the shortest round-tripping text.
    comments
        Lines written first, each prefixed by ``# `` (readers skip them).

    Raises
    ------
    InputError
        The folder is missing, read-only or full: the message names ``path``,
        never the temporary file (:func:`strapdown.io.atomic.write_error`).

    Notes
    -----
    NaN is written as ``nan``. See :func:`write_columns_atomic` for how the text
    is made (a compiled kernel for numeric columns in ``%.17g``).
    """
    from strapdown.io.atomic import write_error

    names = [str(c) for c in df.columns]
    columns = [np.asarray(df.iloc[:, j].to_numpy()) for j in range(df.shape[1])]
    try:
        write_columns_atomic(names, columns, path, float_format, comments=comments)
    except OSError as exc:   # e.g. a read-only folder: name the target, not the .tmp file
        raise write_error(path, exc) from None


#: Fewer rows than this are formatted in Python (the same text; no kernel to load).
FAST_MIN_ROWS = 2_000


def _kernel_columns(columns: Sequence[np.ndarray], float_format: str | None) -> bool:
    """Whether the compiled ``%.17g`` renderer (:mod:`strapdown.io._csv_fast`) can
    write these columns: every column float, int64-range integer or bool."""
    if float_format != "%.17g":
        return False
    for c in columns:
        if c.ndim != 1 or c.dtype.kind not in "fiub" or c.dtype.kind == "f" and \
                c.dtype.itemsize > 8:
            return False
        if c.dtype.kind == "u" and c.dtype.itemsize == 8 and c.size and \
                int(c.max()) > np.iinfo(np.int64).max:
            return False
    return True


def write_columns_atomic(names: Sequence[str], columns: Sequence[np.ndarray],
                         path: str | os.PathLike, float_format: str | None = "%.17g", *,
                         comments: Sequence[str] = (), fast: bool | None = None) -> None:
    """:func:`write_csv_atomic` from column arrays (no DataFrame needed).

    ``names`` and ``columns`` (1-D arrays of equal length) in file order. Numeric
    columns written with ``%.17g`` (float, integer, bool: our trajectory, IMU and GNSS
    files) go through the compiled renderer :func:`strapdown.io._csv_fast.render_columns`
    -- the same bytes as the per-row Python formatting (``"%.17g" % x``, ``"%d"``,
    ``True``/``False``), about ten times faster; any other column (text, objects,
    another ``float_format``) is formatted in Python row by row. ``fast``: force
    (True, if the columns allow it) or refuse (False) the renderer; default: for
    :data:`FAST_MIN_ROWS` rows or more.
    """
    columns = [np.asarray(c) for c in columns]
    if len(names) != len(columns):
        raise ValueError(f"{len(names)} names for {len(columns)} columns")
    n = len(columns[0]) if columns else 0
    if any(len(c) != n for c in columns):
        raise ValueError("columns of different lengths")
    use_kernel = _kernel_columns(columns, float_format) and n > 0 and (
        n >= FAST_MIN_ROWS if fast is None else fast)
    with atomic_binary(path) as fh:
        head = []
        for line in comments:
            for part in str(line).splitlines() or [""]:
                head.append(f"# {part}\n" if part else "#\n")
        head.append(",".join(_csv_quote(str(n_)) for n_ in names) + "\n")
        fh.write("".join(head).encode("utf-8"))
        if use_kernel:
            from strapdown.io._csv_fast import render_columns
            for chunk in render_columns(columns):
                fh.write(chunk)
            return
        codes, values = [], []
        for c in columns:
            code, vals = _column_format(c, float_format)
            codes.append(code)
            values.append(vals)
        template = ",".join(codes) + "\n"
        step = 65_536
        rows = zip(*values) if values else iter(())
        for _ in range(0, n, step):
            chunk = [template % r for r in itertools.islice(rows, step)]
            fh.write("".join(chunk).encode("utf-8"))
            del chunk
