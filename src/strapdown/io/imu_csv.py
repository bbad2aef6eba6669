"""Generic IMU CSV files: reading with validation, writing.

Format (see also :mod:`strapdown.io`): a header row, ``#`` comment lines
anywhere, extra columns ignored, then one row per sample with

* ``t`` [s], and either
* rates: ``gyro_x, gyro_y, gyro_z`` [rad/s] and ``accel_x, accel_y, accel_z``
  [m/s²] (specific force) sampled at ``t``, or
* increments: ``dtheta_x, dtheta_y, dtheta_z`` [rad] and ``dv_x, dv_y, dv_z``
  [m/s], the integrals of angular rate and specific force over the interval
  ``(t_prev, t]`` that ends at ``t`` (the first row's increment is not used).

Sensor axes are FRD unless ``imu_axes`` names others (:mod:`strapdown.io.axes`);
:func:`read_imu` returns FRD body axes.

Checks (each an :class:`~strapdown.errors.InputError` naming the file, the
1-based line number in the file and the column): header and column names
(with the closest expected name suggested), exactly one of the two column sets,
number of fields per row, numeric and finite cells, at least 2 rows, strictly
increasing ``t`` (duplicated or decreasing), time gaps (an interval longer than
1.5 times the median; allowed with ``allow_gaps``), and units and kind
(:func:`strapdown.io.plausibility.units_problem`, the rule set of every IMU format):
a rate above 50 rad/s (deg/s?), an angle increment above 50 rad/s or a specific force (rates, or a
velocity increment over its interval) above 2000 m/s², and a median specific
force ``|f|`` outside [2, 30] m/s² (increments: ``|dv| / dt`` above 30) -- g, mg,
mm/s² or ft/s² units, or rates written under increment headers (a median ``|dv|`` close to g:
100 g at 100 Hz) and increments under rate headers.

Parsing uses one pass of the pandas C parser over the file's bytes and vectorized
numpy checks (:class:`strapdown.io._csv_table.CsvTable`): a 720 000-row (110 MB) file
loads in about 0.3 s of CPU; writing goes through the compiled ``%.17g`` renderer
(:mod:`strapdown.io._csv_fast`).
"""
from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd

from strapdown.io._csv import _check_min_rows, check_increasing
from strapdown.io._csv_header import _fmt, suggest_name
from strapdown.io._csv_table import CsvTable
from strapdown.io._csv_write import write_columns_atomic
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.plausibility import units_problem
from strapdown.io.units import parse_unit

__all__ = [
    "RATE_COLUMNS",
    "INCREMENT_COLUMNS",
    "GAP_FACTOR",
    "ImuData",
    "read_imu",
    "write_imu",
]

#: Columns of rates data: angular rate [rad/s], specific force [m/s²].
RATE_COLUMNS: tuple[str, ...] = ("gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z")
#: Columns of increments data: angle [rad] and velocity [m/s] increments.
INCREMENT_COLUMNS: tuple[str, ...] = ("dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z")
#: An interval longer than GAP_FACTOR times the median interval is a gap.
GAP_FACTOR = 1.5

_COLUMNS = {"rates": RATE_COLUMNS, "increments": INCREMENT_COLUMNS}
_EXAMPLE = "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z"


@dataclass(frozen=True, eq=False)
class ImuData:
    """IMU samples in body FRD axes.

    Attributes
    ----------
    t : numpy.ndarray, shape (n,)
        Sample times [s], strictly increasing.
    kind : {"rates", "increments"}
        ``"rates"``: ``gyro`` [rad/s] and ``accel`` [m/s²] sampled at ``t``.
        ``"increments"``: ``gyro`` holds angle increments [rad] and ``accel``
        velocity increments [m/s] over ``(t[k-1], t[k]]`` (row 0 unused).
    gyro, accel : numpy.ndarray, shape (n, 3)
        Contiguous float64, FRD body axes.
    source : str or None
        File the data came from.
    gaps : numpy.ndarray, shape (k, 2)
        ``[t_before, t_after]`` of each interval longer than
        :data:`GAP_FACTOR` times the median (only non-empty when read with
        ``allow_gaps=True``).
    imu_axes : str
        Axis code of the sensor in the file (the data here are FRD).
    time_origin : {"unix", "gps", "week"} or None
        Time scale of ``t`` when the file tells it (:mod:`strapdown.io.timescale`:
        seconds since 1970 or 1980 on the GPS scale, or seconds of GPS week
        ``gps_week``); None for a time axis of unknown origin.
    gps_week : int or None
        The GPS week of ``time_origin="week"``.
    """

    t: np.ndarray
    kind: Literal["rates", "increments"]
    gyro: np.ndarray
    accel: np.ndarray
    source: str | None = None
    gaps: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    imu_axes: str = "FRD"
    time_origin: str | None = None
    gps_week: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in _COLUMNS:
            raise ValueError(f"kind must be 'rates' or 'increments', got {self.kind!r}")
        t = np.ascontiguousarray(self.t, dtype=np.float64)
        gyro = np.ascontiguousarray(self.gyro, dtype=np.float64)
        accel = np.ascontiguousarray(self.accel, dtype=np.float64)
        gaps = np.ascontiguousarray(self.gaps, dtype=np.float64).reshape(-1, 2)
        if t.ndim != 1 or gyro.shape != (t.size, 3) or accel.shape != (t.size, 3):
            raise ValueError(f"ImuData: t must be (n,), gyro and accel (n, 3); got {t.shape}, "
                             f"{gyro.shape}, {accel.shape}")
        object.__setattr__(self, "t", t)
        object.__setattr__(self, "gyro", gyro)
        object.__setattr__(self, "accel", accel)
        object.__setattr__(self, "gaps", gaps)

    def __len__(self) -> int:
        return int(self.t.size)

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names of :meth:`to_frame` (rates or increments set)."""
        return _COLUMNS[self.kind]

    def increments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(t, dtheta, dv)``: the increments as they are, or rates converted by the
        trapezoid rule over each sample interval, ``dtheta_k = (w_{k-1} + w_k) (t_k -
        t_{k-1}) / 2`` (row 0, the initial time, gets zero increments). The error per
        interval is ``-dt^3 w'' / 12``: second order, below the sensor noise of any real IMU
        at >= 100 Hz, but not the exact inverse of the navigator's rate polynomials (prefer
        increments files for aided runs)."""
        if self.kind == "increments":
            return self.t, self.gyro, self.accel
        dt = np.diff(self.t)[:, None]
        out = []
        for x in (self.gyro, self.accel):
            inc = np.zeros_like(x)
            inc[1:] = 0.5 * (x[1:] + x[:-1]) * dt
            out.append(inc)
        return self.t, out[0], out[1]

    def to_frame(self) -> pd.DataFrame:
        """DataFrame indexed by ``t`` with the pyins-compatible columns.

        ``gyro_x … accel_z`` for rates, ``dtheta_x … dv_z`` for increments.
        """
        return pd.DataFrame(np.hstack((self.gyro, self.accel)), columns=list(self.columns),
                            index=pd.Index(self.t.copy(), name="t"))

    @classmethod
    def from_frame(cls, df: pd.DataFrame, source: str | None = None) -> ImuData:
        """Build from a DataFrame indexed by ``t`` with rate or increment columns (FRD);
        pyins Increments frames (``theta_x.., dv_x..``) go through
        :func:`strapdown.io.pyins_increments.increments_from_pyins` (the compensation
        inverted, as :func:`strapdown.io.pyins_frames.imu_from_pyins` does)."""
        if {"theta_x", "theta_y", "theta_z"} <= set(df.columns):
            from strapdown.io.pyins_increments import increments_from_pyins
            t, dtheta, dv = increments_from_pyins(df)
            return cls(t=t, kind="increments", gyro=dtheta, accel=dv, source="pyins")
        for kind, cols in _COLUMNS.items():
            if all(c in df.columns for c in cols):
                t = df["t"].to_numpy() if "t" in df.columns else df.index.to_numpy()
                values = df[list(cols)].to_numpy(dtype=np.float64)
                return cls(t=t, kind=kind, gyro=values[:, :3], accel=values[:, 3:],
                           source=source)
        raise ValueError("DataFrame has neither rate columns "
                         f"({', '.join(RATE_COLUMNS)}) nor increment columns "
                         f"({', '.join(INCREMENT_COLUMNS)})")


def _choose_kind(table: CsvTable) -> str:
    names = set(table.names)
    full = {k: all(c in names for c in cols) for k, cols in _COLUMNS.items()}
    if full["rates"] and full["increments"]:
        raise table.error("both rate columns (gyro_x..accel_z) and increment columns "
                          "(dtheta_x..dv_z) found; a file must hold exactly one of the two "
                          "sets", line=table.header_line, column="dtheta_x")
    for k, ok in full.items():
        if ok:
            return k
    score = {}
    for k, cols in _COLUMNS.items():
        unused = [n for n in table.names if n not in cols]
        score[k] = sum(c in names or suggest_name(c, unused) is not None for c in cols)
    if score["rates"] == 0 and score["increments"] == 0:
        raise table.error("no IMU columns: expected rates gyro_x, gyro_y, gyro_z, accel_x, "
                          "accel_y, accel_z or increments dtheta_x, dtheta_y, dtheta_z, dv_x, "
                          f"dv_y, dv_z; found columns: {', '.join(table.names)}",
                          line=table.header_line)
    return "rates" if score["rates"] >= score["increments"] else "increments"


def _find_gaps(t: np.ndarray) -> np.ndarray:
    """Indices k of intervals t[k] -> t[k+1] longer than GAP_FACTOR x the median."""
    dt = np.diff(t)
    return np.flatnonzero(dt > GAP_FACTOR * np.median(dt))


def read_imu(path: str | os.PathLike, imu_axes: str = "FRD", allow_gaps: bool = False, *,
             check_units: bool = True, names: Sequence[str] | None = None,
             rename: dict[str, str] | None = None, units: dict[str, str] | None = None,
             time_origin: str | None = None) -> ImuData:
    """Read a generic IMU CSV file with validation.

    Parameters
    ----------
    path
        CSV file: header row required, ``#`` comment lines allowed anywhere,
        extra columns ignored; ``t`` [s] plus either rates
        (``gyro_x, gyro_y, gyro_z`` [rad/s], ``accel_x, accel_y, accel_z``
        [m/s²]) or increments (``dtheta_x, dtheta_y, dtheta_z`` [rad],
        ``dv_x, dv_y, dv_z`` [m/s] over the interval ending at ``t``).
    imu_axes
        Sensor axis code (``"FRD"``, ``"RFU"``, ``"FLU"``, ``"FUR"``, ...); the
        data are rotated to FRD with :func:`strapdown.io.axes.mat_from_axes`.
    allow_gaps
        Accept intervals longer than 1.5x the median interval and report them
        in :attr:`ImuData.gaps` instead of raising.
    check_units
        Run the unit plausibility checks (deg/s, g, increment size). Turn off
        only for data that are really that extreme (e.g. free fall).
    names, rename
        Column names of a file without header, or ``{file name: our name}``
        for a file with other names (:meth:`CsvTable.open`; ``--columns``).
    units
        Declared units ``{"gyro": "deg/s", "accel": "g", "time": "ms"}``
        (:func:`strapdown.io.units.parse_unit`; counts as ``"1/131 deg/s"``):
        the columns are converted to SI before the plausibility checks.
    time_origin
        Time scale of ``t`` if known (:attr:`ImuData.time_origin`).

    Returns
    -------
    ImuData
        Times, kind and FRD gyro/accel arrays (contiguous float64).

    Raises
    ------
    InputError
        On any problem with the file; ``str()`` is one line
        ``FILE, line N, column 'C': what is wrong; what was expected``.
        Line numbers count every line of the file (header, comments, blanks).
    """
    code = normalize_axes(imu_axes)
    table = CsvTable.open(path, _EXAMPLE, names=names, rename=rename)
    table.require(["t"], what="'t' [s] and rate or increment columns")
    kind = _choose_kind(table)
    cols = _COLUMNS[kind]
    what = ("rates t, " if kind == "rates" else "increments t, ") + ", ".join(cols)
    table.require(cols, what=what)
    _check_min_rows(table, 2, "an IMU file needs at least 2 samples")
    data = table.read(["t", *cols])
    for quantity, scale_cols in (("time", ("t",)), ("gyro", cols[:3]), ("accel", cols[3:])):
        if units and units.get(quantity):
            factor = parse_unit(units[quantity], quantity, None if quantity == "time" else kind)
            for c in scale_cols:
                data[c] = data[c] * factor
    t = data["t"]
    check_increasing(t, table)

    gaps_idx = _find_gaps(t)
    if gaps_idx.size and not allow_gaps:
        k = int(gaps_idx[0])
        dt = t[k + 1] - t[k]
        med = float(np.median(np.diff(t)))
        raise table.error(
            f"time gap: t jumps from {_fmt(t[k])} (line {table.line(k)}) to {_fmt(t[k + 1])}, "
            f"an interval of {dt:.6g} s = {dt / med:.3g} x the median interval {med:.6g} s "
            f"({gaps_idx.size} gap{'s' if gaps_idx.size > 1 else ''} in the file); allow gaps "
            "with allow_gaps=True (--allow-gaps)", row=k + 1, column="t")
    gaps = np.column_stack((t[gaps_idx], t[gaps_idx + 1])) if gaps_idx.size \
        else np.empty((0, 2))

    if check_units:
        _check_units(table, kind, t, data, cols)

    gyro = np.column_stack([data[c] for c in cols[:3]])
    accel = np.column_stack([data[c] for c in cols[3:]])
    if code != "FRD":
        mat = mat_from_axes(code)
        gyro = gyro @ mat.T
        accel = accel @ mat.T
    return ImuData(t=t, kind=kind, gyro=gyro, accel=accel, source=os.fspath(path), gaps=gaps,
                   imu_axes=code, time_origin=time_origin)


def _check_units(table: CsvTable, kind: str, t: np.ndarray, data: dict[str, np.ndarray],
                 cols: Sequence[str]) -> None:
    """Raise the :func:`units_problem` of these rows as ``table.error`` (file, line,
    column)."""
    got = units_problem(kind, t, [data[c] for c in cols], cols, table.lines_span())
    if got is not None:
        k, row, message = got
        raise table.error(message, row=row, column=cols[k])


def write_imu(imu: ImuData | pd.DataFrame, path: str | os.PathLike, *,
              comments: Sequence[str] = ()) -> None:
    """Write IMU data as a generic IMU CSV (``%.17g``, atomic, FRD axes).

    Parameters
    ----------
    imu
        :class:`ImuData` or a DataFrame indexed by ``t`` with the rate or
        increment columns.
    path
        Output file, replaced atomically.
    comments
        Optional ``#`` lines at the top.
    """
    if isinstance(imu, pd.DataFrame):
        imu = ImuData.from_frame(imu)
    if not isinstance(imu, ImuData):
        raise TypeError(f"write_imu expects ImuData or a DataFrame, got {type(imu).__name__}")
    columns = [imu.t, *imu.gyro.T, *imu.accel.T]
    write_columns_atomic(["t", *imu.columns], columns, path, "%.17g", comments=comments)
