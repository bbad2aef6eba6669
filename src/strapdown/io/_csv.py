"""Generic CSV files: one-call readers of numeric columns, and the checks every reader runs.

:func:`read_csv_columns` reads and validates numeric columns of a header-row CSV with
``#`` comment lines; :func:`read_scalar_series` reads a time series of one aiding
quantity with its σ (odometer speed, barometric height); :func:`check_increasing`
checks time stamps. Every error about the file content is an
:class:`~strapdown.errors.InputError` naming the file, the 1-based line number *in the
file* (header and comment lines counted) and the column.

The machinery below, one module per idea:

* :mod:`strapdown.io._csv_header` -- the header row, name suggestions, message text;
* :mod:`strapdown.io._csv_table` -- :class:`~strapdown.io._csv_table.CsvTable`, the
  strict reader (one-pass parse, cell checks, line numbers);
* :mod:`strapdown.io._csv_write` -- the atomic writers (``%.17g`` through the compiled
  renderer of :mod:`strapdown.io._csv_fast`).
"""
from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np
import pandas as pd

from strapdown.io._csv_header import _fmt
from strapdown.io._csv_table import CsvTable, _cell_problem


__all__ = ["read_csv_columns", "read_scalar_series", "check_increasing"]


def read_csv_columns(path: str | os.PathLike, required: Sequence[str],
                     optional: Sequence[str] = (), *, min_rows: int = 1,
                     example_header: str = "", not_applicable: Sequence[str] = ()
                     ) -> tuple[dict[str, np.ndarray], CsvTable]:
    """Read numeric columns of a generic CSV file with validation.

    Parameters
    ----------
    path
        CSV file: header row, ``#`` comment lines anywhere, extra columns ignored.
    required
        Columns that must be present, numeric and finite.
    optional
        Columns read the same way if present (all-or-nothing groups are the
        caller's business).
    min_rows
        Minimum number of data rows.
    example_header
        Shown in the message when the header is missing.
    not_applicable
        Columns (of ``required`` or ``optional``) where NaN means "not
        applicable" (e.g. ``nu_2`` of a 1-D measurement in an innovations
        file): a ``nan`` or empty cell is read as NaN; other text and
        infinity are still errors. Default none: every NaN is an error, as
        IMU and GNSS inputs need.

    Returns
    -------
    data : dict
        Column name to contiguous float64 array.
    table : CsvTable
        For line numbers (``table.line(row)``) and further errors.
    """
    table = CsvTable.open(path, example_header or ",".join(required))
    table.require(required, what=", ".join(required))
    _check_min_rows(table, min_rows)
    cols = list(required) + [c for c in optional if c in table.names]
    loose = [c for c in cols if c in set(not_applicable)]
    if not loose:
        return table.read(cols), table
    out = table.read([c for c in cols if c not in loose])
    got = table.read(loose, finite=False)
    worst: tuple[int, int, str] | None = None
    for c in loose:
        bad = np.isinf(got[c])
        if bad.any():
            r = int(np.argmax(bad))
            if worst is None or (r, table.names.index(c)) < worst[:2]:
                worst = (r, table.names.index(c), c)
    if worst is not None:
        r, _, c = worst
        raise table.error(f"{_cell_problem(table.cell(r, c))} (NaN or empty means "
                          "not applicable here)", row=r, column=c)
    out.update(got)
    return {c: out[c] for c in cols}, table


def read_scalar_series(path: str | os.PathLike, column: str, sigma_column: str, unit: str,
                       bounds: tuple[float, float, str] | None = None) -> pd.DataFrame:
    """A time series of one aiding quantity with an optional σ column (odometer speed,
    barometric height): ``t`` strictly increasing, ``column`` inside ``bounds = (lo, hi,
    hint)`` if given, ``sigma_column`` > 0; every error names the file, line and column.

    Returns a DataFrame indexed by ``t`` with ``column`` (and ``sigma_column``),
    ``attrs["source"]``.
    """
    data, table = read_csv_columns(path, ["t", column], [sigma_column],
                                   example_header=f"t,{column},{sigma_column}")
    check_increasing(data["t"], table)
    if bounds is not None:
        lo, hi, hint = bounds
        bad = np.flatnonzero((data[column] < lo) | (data[column] > hi))
        if bad.size:
            raise table.error(f"{column} = {data[column][bad[0]]!r} {unit} is not plausible; "
                              f"expected {unit} in [{lo:g}, {hi:g}] ({hint})",
                              row=int(bad[0]), column=column)
    if sigma_column in data:
        bad = np.flatnonzero(~(data[sigma_column] > 0))
        if bad.size:
            raise table.error(f"{sigma_column} = {data[sigma_column][bad[0]]!r} {unit}; "
                              "expected > 0", row=int(bad[0]), column=sigma_column)
    cols = {k: v for k, v in data.items() if k != "t"}
    df = pd.DataFrame(cols, index=pd.Index(data["t"], name="t"))
    df.attrs["source"] = str(path)
    return df


def _check_min_rows(table: CsvTable, min_rows: int, why: str = "") -> None:
    why = f"; {why}" if why else ""
    if table.n_rows < min_rows:
        if table.n_rows == 0:
            raise table.error(f"no data rows after the header (line {table.header_line}); "
                              f"expected at least {min_rows}{why}", line=table.header_line)
        raise table.error(f"fewer than {min_rows} data rows: found {table.n_rows}{why}",
                          row=table.n_rows - 1)


def check_increasing(t: np.ndarray, table: CsvTable, column: str = "t") -> None:
    """Raise unless ``t`` strictly increases, naming the line.

    Messages: ``duplicated t = 1.5 (same as line 7)`` or
    ``decreasing t: 1.25 after 1.5 at line 7; t must increase``.
    """
    dt = np.diff(t)
    bad = np.flatnonzero(~(dt > 0.0))
    if bad.size:
        k = int(bad[0])
        a, b = t[k], t[k + 1]
        if a == b:
            raise table.error(f"duplicated {column} = {_fmt(b)} (same as line "
                              f"{table.line(k)}); {column} must strictly increase",
                              row=k + 1, column=column)
        raise table.error(f"decreasing {column}: {_fmt(b)} after {_fmt(a)} at line "
                          f"{table.line(k)}; {column} must strictly increase",
                          row=k + 1, column=column)
