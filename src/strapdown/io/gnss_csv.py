"""GNSS fix CSV files: validated reading with stale-epoch detection, atomic writing.

Format (see also :mod:`strapdown.io`): a header row, ``#`` comment lines
anywhere, extra columns kept as parsed, then one row per fix with

=================================  =====  ==========================================
column                             unit   meaning
=================================  =====  ==========================================
``t``                              s      time tag of the fix (strictly increasing)
``lat, lon``                       deg    geodetic latitude [-90, 90], longitude
                                          [-180, 360]
``alt``                            m      ellipsoidal height
``sigma_n, sigma_e, sigma_d``      m      optional, all or none; > 0
``VN, VE, VD``                     m/s    optional velocity, all or none
``sigma_vn, sigma_ve, sigma_vd``   m/s    optional (only with velocity), all or none; > 0
``t_received``                     s      optional reception time (>= ``t``)
=================================  =====  ==========================================

:func:`write_gnss` writes these columns (those present, in this order) and
then any other columns of the DataFrame, with ``%.17g`` (float64 round trip
is bit-exact) and atomically (:func:`strapdown.io._csv_write.write_csv_atomic`).

Stale epochs
------------
Real receivers sometimes repeat the previous solution while time advances (the
Kingston 2008 data have 42 such epochs: position, σ and velocity identical to
the previous epoch for a few seconds while the car moves). :func:`read_gnss`
detects them -- an epoch is *stale* when every value among position, the σ
columns and velocity (those present) equals the previous epoch's exactly --
and reports them: the returned DataFrame has a boolean ``stale`` column
(``True`` on the repeats, not on the original epoch), ``df.attrs["n_stale"]``
holds their number and ``df.attrs["stale_lines"]`` their line numbers, and a
:class:`StaleEpochWarning` names the file, the count and the first lines.
Nothing is dropped: the consumer (filter, fault detection) decides.
"""
from __future__ import annotations

import os
import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.timescale import time_scale_comment, time_scale_from_comments
from strapdown.io._csv import _check_min_rows, check_increasing
from strapdown.io._csv_header import _fmt
from strapdown.io._csv_table import CsvTable
from strapdown.io._csv_write import write_columns_atomic

__all__ = ["POSITION_COLUMNS", "SIGMA_COLUMNS", "VELOCITY_COLUMNS", "SIGMA_VELOCITY_COLUMNS",
           "GNSS_COLUMNS", "StaleEpochWarning", "read_gnss", "write_gnss", "find_stale"]

#: Required columns after ``t``.
POSITION_COLUMNS: tuple[str, ...] = ("lat", "lon", "alt")
#: Optional position σ [m].
SIGMA_COLUMNS: tuple[str, ...] = ("sigma_n", "sigma_e", "sigma_d")
#: Optional NED velocity [m/s].
VELOCITY_COLUMNS: tuple[str, ...] = ("VN", "VE", "VD")
#: Optional velocity σ [m/s].
SIGMA_VELOCITY_COLUMNS: tuple[str, ...] = ("sigma_vn", "sigma_ve", "sigma_vd")
#: All standard columns in file order.
GNSS_COLUMNS: tuple[str, ...] = (("t",) + POSITION_COLUMNS + SIGMA_COLUMNS + VELOCITY_COLUMNS
                                 + SIGMA_VELOCITY_COLUMNS + ("t_received",))

_GROUPS: tuple[tuple[str, ...], ...] = (SIGMA_COLUMNS, VELOCITY_COLUMNS, SIGMA_VELOCITY_COLUMNS)
_EXAMPLE = "t,lat,lon,alt,sigma_n,sigma_e,sigma_d,VN,VE,VD"
_LON_RANGE = (-180.0, 360.0)


class StaleEpochWarning(UserWarning):
    """GNSS epochs that repeat the previous epoch exactly were found (and flagged)."""


def find_stale(values: np.ndarray) -> np.ndarray:
    """Rows equal to the previous row in every column.

    Parameters
    ----------
    values
        ``(n, k)`` array (position, σ, velocity columns of consecutive epochs).

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
        ``True`` where row ``i > 0`` repeats row ``i - 1`` exactly.
    """
    values = np.asarray(values)
    stale = np.zeros(values.shape[0], dtype=bool)
    if values.shape[0] > 1:
        stale[1:] = np.all(values[1:] == values[:-1], axis=1)
    return stale


def _present_groups(names: Sequence[str]) -> list[tuple[str, ...]]:
    return [g for g in _GROUPS if any(c in names for c in g)]


def read_gnss(path: str | os.PathLike, *, extra: bool = True) -> pd.DataFrame:
    """Read a GNSS fix CSV with validation and stale-epoch detection.

    Parameters
    ----------
    path
        CSV file in the format of the module notes.
    extra
        Also return the other columns (as parsed by pandas, not validated).

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; the standard columns present (in the order of
        :data:`GNSS_COLUMNS`), then ``stale`` (bool), then the extra columns.
        ``attrs``: ``source``, ``n_stale``, ``stale_lines``, and ``time_origin`` /
        ``gps_week`` when the file's ``# time_origin:`` line (written by
        :func:`write_gnss` for a frame that has them) says its time scale.

    Raises
    ------
    InputError
        Missing ``t, lat, lon, alt`` (with the closest found name); an
        incomplete group (e.g. ``sigma_n`` without ``sigma_d``; velocity σ
        without velocity); malformed rows; empty, non-numeric, NaN or infinite
        cells; non-increasing ``t``; latitude outside [-90, 90] deg; longitude
        outside [-180, 360] deg; a σ <= 0; ``t_received < t``; no data rows.
        Each names the file, the line in the file and the column.

    Warns
    -----
    StaleEpochWarning
        If stale epochs were found (see the module notes).
    """
    table = CsvTable.open(path, _EXAMPLE)
    required = ("t",) + POSITION_COLUMNS
    table.require(required, what="t, lat, lon, alt [s, deg, deg, m] (+ sigma_n, sigma_e, "
                  "sigma_d, VN, VE, VD, sigma_vn, sigma_ve, sigma_vd)")
    names = table.names
    groups = _present_groups(names)
    for group in groups:
        table.require(group, what=f"all of {', '.join(group)} or none")
    if SIGMA_VELOCITY_COLUMNS in groups and VELOCITY_COLUMNS not in groups:
        table.require(VELOCITY_COLUMNS, what="velocity VN, VE, VD with the velocity σ columns "
                      "sigma_vn, sigma_ve, sigma_vd")
    numeric = list(required) + [c for g in _GROUPS if g in groups for c in g]
    if "t_received" in names:
        numeric.append("t_received")
    others = [c for c in dict.fromkeys(names)
              if extra and c and c not in numeric and c != "stale" and names.count(c) == 1]
    _check_min_rows(table, 1)
    data = table.read(numeric, others)
    t = data["t"]
    check_increasing(t, table)

    def first_bad(col: str, bad: np.ndarray, message: str) -> None:
        idx = np.flatnonzero(bad)
        if idx.size:
            r = int(idx[0])
            raise table.error(message.format(value=_fmt(data[col][r])), row=r, column=col)

    first_bad("lat", np.abs(data["lat"]) > 90.0, "lat = {value} deg is outside [-90, 90] deg")
    lo, hi = _LON_RANGE
    first_bad("lon", (data["lon"] < lo) | (data["lon"] > hi),
              f"lon = {{value}} deg is outside [{lo:g}, {hi:g}] deg")
    for col in SIGMA_COLUMNS + SIGMA_VELOCITY_COLUMNS:
        if col in data:
            unit = "m" if col in SIGMA_COLUMNS else "m/s"
            first_bad(col, ~(data[col] > 0.0),
                      f"{col} = {{value}} {unit}: a standard deviation must be > 0")
    if "t_received" in data:
        first_bad("t_received", data["t_received"] < t,
                  "t_received = {value} s is before the fix time t; expected t_received >= t")

    compare = [c for c in numeric if c not in ("t", "t_received")]
    stale = find_stale(np.column_stack([data[c] for c in compare]))
    frame = pd.DataFrame({c: data[c] for c in numeric if c != "t"}, index=pd.Index(t, name="t"))
    frame["stale"] = stale
    for c in others:
        frame[c] = data[c]
    stale_lines = [table.line(int(r)) for r in np.flatnonzero(stale)]
    frame.attrs.update(time_scale_from_comments(table.leading_comments()),
                       source=os.fspath(path), n_stale=len(stale_lines),
                       stale_lines=stale_lines)
    if stale_lines:
        shown = ", ".join(map(str, stale_lines[:10])) + (", ..." if len(stale_lines) > 10
                                                         else "")
        warnings.warn(StaleEpochWarning(
            f"{os.fspath(path)}: {len(stale_lines)} stale GNSS epoch"
            f"{'s' if len(stale_lines) > 1 else ''} ({', '.join(compare)} repeat the previous "
            f"epoch exactly while t advances) at line{'s' if len(stale_lines) > 1 else ''} "
            f"{shown}; flagged in column 'stale', not dropped"), stacklevel=2)
    return frame


def write_gnss(df: pd.DataFrame, path: str | os.PathLike, *,
               comments: Sequence[str] = ()) -> None:
    """Write GNSS fixes as CSV (``%.17g``, atomic).

    Parameters
    ----------
    df
        Indexed by ``t`` [s] (or with a ``t`` column), with ``lat, lon, alt``
        and optionally the σ, velocity, velocity σ and ``t_received`` columns
        (each group complete); any other columns are written after them.
    path
        Output file, replaced atomically.
    comments
        Optional ``#`` lines at the top.

    Raises
    ------
    InputError
        A missing required column or an incomplete group, naming the column.
    """
    name = os.fspath(path)
    cols = [str(c) for c in df.columns]
    for c in POSITION_COLUMNS:
        if c not in cols:
            raise InputError(f"cannot write GNSS fixes: missing column '{c}'; expected "
                             "lat, lon, alt", file=name, column=c)
    for group in _present_groups(cols):
        for c in group:
            if c not in cols:
                raise InputError(f"cannot write GNSS fixes: column '{c}' missing from the "
                                 f"group {', '.join(group)} (all or none)", file=name, column=c)
    t = df["t"].to_numpy() if "t" in df.columns else df.index.to_numpy()
    standard = [c for c in GNSS_COLUMNS[1:] if c in cols]
    names = ["t", *standard]
    columns = [np.asarray(t, dtype=np.float64)]
    columns += [np.asarray(df[c].to_numpy(), dtype=np.float64) for c in standard]
    for c in df.columns:
        if str(c) not in standard and str(c) != "t":
            names.append(str(c))
            columns.append(df[c].to_numpy())
    comments = [*time_scale_comment(df.attrs), *comments]
    write_columns_atomic(names, columns, name, "%.17g", comments=comments)
