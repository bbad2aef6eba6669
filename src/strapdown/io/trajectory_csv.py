"""Trajectory CSV files and the ``--init`` option.

Trajectory format (output of ``strapdown navigate``/``simulate``, and reference
trajectories given by users): a header row, ``#`` comment lines allowed
anywhere, then rows of

====================  =========  ====================================
column                unit       meaning
====================  =========  ====================================
``t``                 s          time
``lat, lon``          deg        geodetic latitude and longitude (WGS-84)
``alt``               m          ellipsoidal height
``VN, VE, VD``        m/s        velocity, north-east-down
``roll, pitch,
heading``             deg        ``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``
``q_w, q_x, q_y, q_z``           ``q_nb`` (body to NED), scalar first
====================  =========  ====================================

plus any extra columns. A first comment line ``# time_origin: unix`` (or
``gps``, or ``week, gps_week: N``; :func:`strapdown.io.timescale.time_scale_comment`)
records the time scale of ``t`` when the frame's ``attrs`` know it, and
:func:`read_trajectory` puts it back into ``attrs``. Files are written with ``%.17g`` so that every float64
survives a write/read round trip bit for bit, and atomically (a temporary file
in the same directory, then :func:`os.replace`), so that an interrupted run
never leaves a truncated file under the final name.

The generic CSV machinery is in :mod:`strapdown.io._csv`. Every error about the file content is an
:class:`~strapdown.errors.InputError` naming the file, the 1-based line number
*in the file* (header and comment lines counted) and the column.
"""
from __future__ import annotations

import math
import os
from collections.abc import Sequence

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.plausibility import ALT_RANGE, MAX_SPEED
from strapdown.io.timescale import time_scale_comment, time_scale_from_comments

from strapdown.io._csv import _check_min_rows, check_increasing
from strapdown.io._csv_header import _fmt, _shorten
from strapdown.io._csv_table import CsvTable
from strapdown.io._csv_write import write_columns_atomic

__all__ = ["TRAJECTORY_COLUMNS", "STATE_COLUMNS", "QUAT_COLUMNS", "INIT_FIELDS",
           "write_trajectory", "read_trajectory", "parse_init", "parse_init_partial"]

#: Navigation state columns of a trajectory (after ``t``).
STATE_COLUMNS: tuple[str, ...] = ("lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch",
                                  "heading")
#: Attitude quaternion ``q_nb`` columns, scalar first.
QUAT_COLUMNS: tuple[str, ...] = ("q_w", "q_x", "q_y", "q_z")
#: All standard columns of a trajectory file, in file order.
TRAJECTORY_COLUMNS: tuple[str, ...] = ("t",) + STATE_COLUMNS + QUAT_COLUMNS
#: Fields of the ``--init`` option, in order.
INIT_FIELDS: tuple[str, ...] = STATE_COLUMNS

def _time_column(df: pd.DataFrame) -> np.ndarray:
    if "t" in df.columns:
        return np.asarray(df["t"].to_numpy(), dtype=np.float64)
    return np.asarray(df.index.to_numpy(), dtype=np.float64)


def write_trajectory(df: pd.DataFrame, path: str | os.PathLike, *,
                     comments: Sequence[str] = ()) -> None:
    """Write a trajectory CSV (``%.17g``, atomic).

    Parameters
    ----------
    df
        Indexed by ``t`` [s] (or with a ``t`` column), with columns
        ``lat, lon, alt, VN, VE, VD, roll, pitch, heading, q_w, q_x, q_y, q_z``
        (angles in degrees, ``q_nb`` scalar first); any further columns are
        written after them in their order.
    path
        Output file; replaced atomically.
    comments
        Optional ``#`` lines at the top of the file.

    Raises
    ------
    InputError
        If a standard column is missing (naming it).
    """
    name = os.fspath(path)
    missing = [c for c in STATE_COLUMNS + QUAT_COLUMNS if c not in df.columns]
    if missing:
        raise InputError(f"cannot write trajectory: missing column '{missing[0]}'; a trajectory "
                         f"needs {', '.join(TRAJECTORY_COLUMNS)}", file=name, column=missing[0])
    extra = [c for c in df.columns if c not in TRAJECTORY_COLUMNS]
    names = ["t", *STATE_COLUMNS, *QUAT_COLUMNS, *(str(c) for c in extra)]
    columns = [_time_column(df)]
    columns += [np.asarray(df[c].to_numpy(), dtype=np.float64)
                for c in STATE_COLUMNS + QUAT_COLUMNS]
    columns += [df[c].to_numpy() for c in extra]
    comments = [*time_scale_comment(df.attrs), *comments]
    write_columns_atomic(names, columns, name, "%.17g", comments=comments)


def read_trajectory(path: str | os.PathLike, *, extra: bool = True) -> pd.DataFrame:
    """Read a trajectory CSV into a DataFrame indexed by ``t``.

    Parameters
    ----------
    path
        CSV file with ``t, lat, lon, alt, VN, VE, VD, roll, pitch, heading``
        and optionally ``q_w, q_x, q_y, q_z`` (all four or none); ``#``
        comment lines allowed.
    extra
        Also return the other columns (as parsed, not validated).

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; columns as in the file order of
        :data:`TRAJECTORY_COLUMNS` (quaternion only if present), then extras.

    Raises
    ------
    InputError
        Missing columns (with the closest found name), malformed rows, empty
        or non-numeric cells, NaN/inf, non-increasing ``t``, latitude outside
        [-90, 90] deg, pitch outside [-90, 90] deg, a quaternion whose norm is
        not 1 (to 1e-3), fewer than 1 data row. Each names file, line, column.
    """
    table = CsvTable.open(path, ",".join(TRAJECTORY_COLUMNS))
    required = ("t",) + STATE_COLUMNS
    table.require(required, what=", ".join(required) + " [+ q_w, q_x, q_y, q_z]")
    quat = [c for c in QUAT_COLUMNS if c in table.names]
    if quat:
        table.require(QUAT_COLUMNS, what="all of q_w, q_x, q_y, q_z or none")
    numeric = list(required) + list(QUAT_COLUMNS if quat else ())
    others = [c for c in dict.fromkeys(table.names)
              if extra and c and c not in numeric and table.names.count(c) == 1]
    _check_min_rows(table, 1)
    data = table.read(numeric, others)
    t = data["t"]
    check_increasing(t, table)
    for col in ("lat", "pitch"):
        bad = np.flatnonzero(np.abs(data[col]) > 90.0)
        if bad.size:
            r = int(bad[0])
            raise table.error(f"{col} = {_fmt(data[col][r])} deg is outside [-90, 90] deg",
                              row=r, column=col)
    if quat:
        norm = np.sqrt(sum(data[c] ** 2 for c in QUAT_COLUMNS))
        bad = np.flatnonzero(np.abs(norm - 1.0) > 1e-3)
        if bad.size:
            r = int(bad[0])
            raise table.error(f"quaternion norm is {norm[r]:.6g}; expected a unit quaternion "
                              "q_nb (norm 1)", row=r, column="q_w")
    cols = [c for c in numeric if c != "t"] + others
    frame = pd.DataFrame({c: data[c] for c in cols}, index=pd.Index(t, name="t"))
    frame.attrs.update(time_scale_from_comments(table.leading_comments()), source=str(path))
    return frame


# ---------------------------------------------------------------------- --init
def parse_init(text: str, source: str = "--init") -> dict[str, float]:
    """Parse the ``--init lat,lon,alt,VN,VE,VD,roll,pitch,heading`` option.

    Parameters
    ----------
    text
        Nine comma-separated numbers: latitude, longitude [deg], ellipsoidal
        height [m], velocity north, east, down [m/s], roll, pitch, heading
        [deg]. Spaces are allowed around the numbers.
    source
        Name of the option for messages.

    Returns
    -------
    dict
        ``{"lat": ..., "lon": ..., "alt": ..., "VN": ..., "VE": ..., "VD": ...,
        "roll": ..., "pitch": ..., "heading": ...}`` as floats, angles in
        degrees (the DataFrame convention).

    Raises
    ------
    InputError
        ``--init: expected 9 comma-separated numbers lat,lon,...,heading; got 8``,
        ``--init field 3 (alt): 'abc' is not a number ...``,
        ``--init field 1 (lat): 95 deg is outside [-90, 90] deg``. Accepted: lat
        and pitch in [-90, 90] deg, lon in [-180, 360) deg (180..360 is returned
        as -180..0), alt in [-1000, 1e5] m, each velocity component and the speed
        ``|(VN, VE, VD)|`` up to 2000 m/s (:data:`strapdown.io.plausibility.MAX_SPEED`:
        Mach 6, above any aircraft; a rocket is out of scope), roll in
        [-180, 180] deg, heading in [-180, 360] deg.
    """
    fmt = ",".join(INIT_FIELDS)
    parts = str(text).split(",")
    if len(parts) != len(INIT_FIELDS):
        raise InputError(f"{source}: expected {len(INIT_FIELDS)} comma-separated numbers "
                         f"{fmt} [deg, deg, m, m/s, m/s, m/s, deg, deg, deg]; got "
                         f"{len(parts)} in '{_shorten(str(text))}'")
    out: dict[str, float] = {}
    units = ("deg", "deg", "m", "m/s", "m/s", "m/s", "deg", "deg", "deg")
    for k, (key, part, unit) in enumerate(zip(INIT_FIELDS, parts, units), start=1):
        raw = part.strip()
        where = f"{source} field {k} ({key})"
        try:
            value = float(raw)
        except ValueError:
            what = "empty" if not raw else f"'{_shorten(raw)}' is not a number"
            raise InputError(f"{where}: {what}; expected a number in {unit} "
                             f"(format {fmt})") from None
        if not math.isfinite(value):
            raise InputError(f"{where}: '{raw}' is not finite; expected a number in {unit}")
        lo, hi, closed = _INIT_RANGES[key]
        if not (lo <= value <= hi if closed else lo <= value < hi):
            raise InputError(f"{where}: {raw} {unit} is outside {'[' if lo > -math.inf else '('}"
                             f"{lo:g}, {hi:g}{']' if closed else ')'} {unit}"
                             f"{_INIT_WHY.get(key, '')}")
        out[key] = value
    if out["lon"] >= 180.0:
        out["lon"] -= 360.0              # [180, 360) -> [-180, 0): east-positive 0..360
    speed = math.sqrt(out["VN"] ** 2 + out["VE"] ** 2 + out["VD"] ** 2)
    if speed > MAX_SPEED:
        raise InputError(f"{source} fields 4-6 (VN, VE, VD): speed {speed:.6g} m/s is outside "
                         f"[0, {MAX_SPEED:g}] m/s{_INIT_WHY['speed']}")
    return out


#: Accepted ``--init`` values: (low, high, high included) in the field's unit.
_INIT_RANGES: dict[str, tuple[float, float, bool]] = {
    "lat": (-90.0, 90.0, True), "lon": (-180.0, 360.0, False),
    "alt": (ALT_RANGE[0], ALT_RANGE[1], True),
    "VN": (-MAX_SPEED, MAX_SPEED, True), "VE": (-MAX_SPEED, MAX_SPEED, True),
    "VD": (-MAX_SPEED, MAX_SPEED, True),
    "roll": (-180.0, 180.0, True), "pitch": (-90.0, 90.0, True),
    "heading": (-180.0, 360.0, True)}
_INIT_WHY = {
    "lon": " (east-positive; 180..360 is taken as -180..0)",
    "alt": " (ground and air data, ellipsoidal height; the Dead Sea is at -430 m, 100 km "
           "is the Karman line)",
    "VN": " (no vehicle but a rocket exceeds it: Mach 6; an SR-71 flies 1000 m/s)",
    "VE": " (no vehicle but a rocket exceeds it: Mach 6; an SR-71 flies 1000 m/s)",
    "VD": " (no vehicle but a rocket exceeds it: Mach 6; an SR-71 flies 1000 m/s)",
    "speed": " (no vehicle but a rocket exceeds it: Mach 6; an SR-71 flies 1000 m/s)",
    "heading": " (degrees clockwise from north)"}




def parse_init_partial(text: str, source: str = "--init") -> dict[str, float | None]:
    """Parse a partial ``--init``: ``auto`` or nine fields where empty ones are unknown.

    Parameters
    ----------
    text
        ``auto`` (case-insensitive, everything unknown), or the nine
        comma-separated fields of :func:`parse_init` where an empty field
        means unknown, e.g. ``44.23,-76.49,90,,,,,,`` (position only) or
        ``,,,,,,0,0,`` (roll and pitch only). Nine numbers give the same
        result as :func:`parse_init`.
    source
        Name of the option for messages.

    Returns
    -------
    dict
        The nine keys of :data:`INIT_FIELDS`; unknown fields are None.

    Raises
    ------
    InputError
        A wrong field count, a non-number, a non-finite value or a known
        field outside its range (the :func:`parse_init` messages and ranges; an
        unknown field is not checked).
    """
    raw = str(text).strip()
    if raw.lower() == "auto":
        return {k: None for k in INIT_FIELDS}
    parts = raw.split(",")
    if len(parts) != len(INIT_FIELDS):
        raise InputError(f"{source}: expected 'auto' or {len(INIT_FIELDS)} comma-separated "
                         f"fields {','.join(INIT_FIELDS)} (empty = unknown); got "
                         f"{len(parts)} in '{_shorten(raw)}'")
    known = [p.strip() != "" for p in parts]
    filled = ",".join(p if k else "0" for p, k in zip(parts, known))
    values = parse_init(filled, source)
    return {key: (values[key] if k else None) for key, k in zip(INIT_FIELDS, known)}
