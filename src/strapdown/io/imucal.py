"""The imucal session CSV, a file format: its detection by the header
(:func:`is_imucal_file`), its reading (:func:`read_imucal`, both forms), the declared
units of raw data (:func:`parse_declared_unit`) and the IMU input of a calibration in
any format (:func:`read_calibration_data`, :func:`read_calibration_imu`).

The imucal session CSV, two forms, both read through :mod:`strapdown.io._csv`
(line-numbered errors), rates converted to rad/s:

continuous recording (``example_ferraris_session.csv``)
    ``n_samples`` (or ``samples``), ``gyr_x, gyr_y, gyr_z`` [deg/s], ``acc_x,
    acc_y, acc_z`` [m/s^2]; ``t = n_samples / rate``; the segments come from a
    separate JSON file.
annotated session (imucal's ``ferraris_regions_from_df`` input, its
``example_data/annotated_session.csv``)
    an extra ``part`` column naming the segment of each row (``x_p, x_a, y_p,
    y_a, z_p, z_a, x_rot, y_rot, z_rot``; also ``x_up``, ``-z`` ... for statics,
    ``x_rot`` / ``rot_x`` for turns), rows grouped by part (imucal writes the
    groups in alphabetical order, so the sample counter drops from one group to
    the next) and usually raw counts. Each label must form one block of
    consecutive rows (:class:`ImucalPart`). With a sample counter whose blocks do
    not overlap, the blocks are put back in recording order and ``t = counter /
    rate``; a counter that restarts in every part (overlapping blocks) keeps the
    file order and ``t = row / rate``. Within a block the counter must step by one
    (no dropped samples). What a label means is the calibration's business
    (:func:`strapdown.calibration.session_input.read_session` passes its
    interpretation in as ``part_label``); read without one, the labels are kept as
    text and not checked.

The sampling rate is not in the file: ``rate`` (``--rate``) is required where the
time stamps are written out (``calibrate apply``); otherwise it defaults to
102.4 Hz (the imucal example) and is reported as assumed. Units are declared with
``accel_unit`` / ``gyro_unit`` (``--accel-unit``, ``--gyro-unit``:
:func:`parse_declared_unit`; default m/s^2 and deg/s). Generic IMU files are read
with :func:`strapdown.io.load.load_imu`.
"""
from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError, OptionError
from ._csv import _check_min_rows, check_increasing
from ._csv_table import CsvTable
from .imu_csv import ImuData

__all__ = ["read_imucal", "read_session_imu", "read_calibration_data",
           "read_calibration_imu", "is_imucal_file", "parse_declared_unit", "counts_to_unit",
           "ImucalPart", "IMUCAL_COLUMNS", "IMUCAL_RATE"]

IMUCAL_COLUMNS = ("n_samples", "gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z")
#: Sampling rate of the imucal example session [Hz].
IMUCAL_RATE = 102.4


def parse_declared_unit(text: str, quantity: str, option: str | None = None) -> float:
    """Factor to SI of a declared unit of rates: :func:`strapdown.io.units.parse_unit`'s
    ``[factor] unit`` (``g``, ``m/s^2``, ``deg/s``, ``rad/s``, ``1/131 deg/s``) or raw
    counts ``counts:N/unit`` (``counts:16384/g``, ``counts:131/(deg/s)``): N counts per
    unit, i.e. ``1/N unit``."""
    from .units import parse_unit
    return parse_unit(counts_to_unit(text, option or f"--{quantity}-unit"), quantity,
                      "rates", option=option)


_COUNTS = re.compile(r"^\s*counts?\s*:\s*([0-9.eE+-]+)\s*/\s*(.+?)\s*$", re.IGNORECASE)


def counts_to_unit(text: str, option: str) -> str:
    """``counts:N/unit`` -> ``1/N unit`` (the :func:`~strapdown.io.units.parse_unit` form);
    anything else unchanged."""
    if not text.strip().lower().startswith("count"):
        return text
    m = _COUNTS.match(text)
    if not m:
        raise OptionError(f"'{text}': expected counts:N/unit, e.g. counts:16384/g or "
                          "counts:131/(deg/s)", option)
    try:
        n = float(m.group(1))
    except ValueError:
        n = math.nan
    if not (math.isfinite(n) and n > 0):
        raise OptionError(f"'{text}': the number of counts per unit must be a positive "
                          f"number, got {m.group(1)!r}", option)
    unit = m.group(2)
    if unit.startswith("(") and unit.endswith(")"):
        unit = unit[1:-1]
    return f"1/{n!r} {unit.strip()}"


_COUNTERS = ("n_samples", "samples")
_SENSOR_COLUMNS = IMUCAL_COLUMNS[1:]


@dataclass
class ImucalPart:
    """One ``part`` block of an annotated session: rows ``start .. stop-1`` of the data
    returned (recording order), ``lines`` the first and last line of the block in the
    file, ``label`` its text, ``value`` what ``part_label`` made of it (None without)."""

    label: str
    start: int
    stop: int
    lines: tuple[int, int]
    value: Any = None


def read_imucal(path: str | os.PathLike, rate: float | None = None, *,
                accel_unit: str | None = None, gyro_unit: str | None = None,
                require_rate: bool = False,
                part_label: Callable[[str], Any] | None = None
                ) -> tuple[ImuData, list[ImucalPart] | None]:
    """Read an imucal session CSV, either form (module notes).

    Returns the data (rad/s, m/s^2) and, for the annotated form (``part`` column),
    its blocks in recording order (None for the continuous form).
    ``rate`` [Hz]: None is an error naming ``--rate`` if ``require_rate``, else
    102.4 Hz (``imu.extra``-free: the caller reports the assumption).
    ``part_label``: called with each label as its block is met; what it returns is
    the block's :attr:`ImucalPart.value`, a :class:`ValueError` it raises becomes an
    :class:`~strapdown.errors.InputError` naming the line and the ``part`` column.
    """
    src = os.fspath(path)
    if rate is None:
        if require_rate:
            raise InputError("no time column (the imucal session format has sample numbers "
                             "only): give the sampling rate with --rate HZ", file=src)
        rate = IMUCAL_RATE
    if not rate or rate <= 0 or not math.isfinite(rate):
        raise OptionError(f"sampling rate must be positive, got {rate!r} ({src})", "--rate")
    table = CsvTable.open(path, ",".join(IMUCAL_COLUMNS))
    has_part = "part" in table.names
    counter = next((c for c in _COUNTERS if c in table.names), None)
    if has_part:
        table.require(_SENSOR_COLUMNS, what="part, samples, " + ", ".join(_SENSOR_COLUMNS))
    else:
        table.require((counter or "n_samples",) + _SENSOR_COLUMNS,
                      what=", ".join(IMUCAL_COLUMNS))
    _check_min_rows(table, 2, "an IMU file needs at least 2 samples")
    numeric = ([counter] if counter else []) + list(_SENSOR_COLUMNS)
    d = table.read(numeric, ["part"] if has_part else [])
    gscale = math.pi / 180 if gyro_unit is None else parse_declared_unit(gyro_unit, "gyro")
    ascale = 1.0 if accel_unit is None else parse_declared_unit(accel_unit, "accel")
    gyro = np.column_stack([d[c] for c in _SENSOR_COLUMNS[:3]]) * gscale
    accel = np.column_stack([d[c] for c in _SENSOR_COLUMNS[3:]]) * ascale
    if not has_part:
        ns = d[counter]
        check_increasing(ns, table, counter)
        bad = np.flatnonzero(np.diff(ns) != 1)
        if bad.size:
            k = int(bad[0])
            raise table.error(f"{counter} jumps from {ns[k]:g} to {ns[k + 1]:g}: dropped "
                              "samples; expected consecutive sample numbers", row=k + 1,
                              column=counter)
        return ImuData(t=ns / float(rate), kind="rates", gyro=gyro, accel=accel,
                       source=src), None
    labels = np.array([str(x).strip() if x == x else "" for x in d["part"]], dtype=object)
    empty = np.flatnonzero(labels == "")
    if empty.size:
        raise table.error("empty part label; every row of an annotated session names its "
                          "part (x_p, ..., z_rot)", row=int(empty[0]), column="part")
    cut = np.flatnonzero(labels[1:] != labels[:-1]) + 1
    starts = np.r_[0, cut]
    stops = np.r_[cut, len(labels)]
    seen: dict[str, int] = {}
    blocks = []
    for a, b in zip(starts, stops):
        lab = labels[a]
        if lab in seen:
            p0 = seen[lab]
            raise table.error(f"part '{lab}' appears in two separate blocks (lines "
                              f"{table.line(starts[p0])}-{table.line(stops[p0] - 1)} and "
                              f"{table.line(a)}-...): the rows of a part must be consecutive",
                              row=int(a), column="part")
        seen[lab] = len(blocks)
        value = None
        if part_label is not None:
            try:
                value = part_label(lab)
            except ValueError as exc:
                raise table.error(str(exc), row=int(a), column="part") from None
        if counter:
            c = d[counter][a:b]
            step = np.flatnonzero(np.diff(c) != 1)
            if step.size:
                k = int(a + step[0])
                raise table.error(f"{counter} jumps from {d[counter][k]:g} to "
                                  f"{d[counter][k + 1]:g} within part '{lab}': dropped or "
                                  "unordered samples; expected consecutive sample numbers",
                                  row=k + 1, column=counter)
        blocks.append((int(a), int(b), lab, value))
    order = list(range(len(blocks)))
    chrono = False
    if counter:
        rng = sorted((d[counter][a], d[counter][b - 1], i)
                     for i, (a, b, _, _) in enumerate(blocks))
        if all(r1[0] > r0[1] for r0, r1 in zip(rng, rng[1:])):
            order = [i for _, _, i in rng]
            chrono = True
    rows = np.concatenate([np.arange(blocks[i][0], blocks[i][1]) for i in order])
    parts, pos = [], 0
    for i in order:
        a, b, lab, value = blocks[i]
        parts.append(ImucalPart(lab, pos, pos + (b - a), (table.line(a), table.line(b - 1)),
                                value))
        pos += b - a
    t = (d[counter][rows] if chrono else np.arange(len(rows), dtype=float)) / float(rate)
    return ImuData(t=t, kind="rates", gyro=gyro[rows], accel=accel[rows], source=src), parts


def read_session_imu(path: str | os.PathLike, rate: float | None = IMUCAL_RATE) -> ImuData:
    """Read an imucal session CSV (``n_samples, gyr_* [deg/s], acc_* [m/s^2]``, or the
    annotated form with ``part``: :func:`read_imucal`).

    ``t = n_samples / rate`` (``rate`` [Hz], default 102.4); the sample numbers
    must increase by one (no dropped samples). Rates converted to rad/s.
    """
    return read_imucal(path, rate)[0]


def is_imucal_file(path: str | os.PathLike) -> bool:
    """The file's header has imucal's ``gyr_*`` and ``acc_*`` columns."""
    return all(c in _sniff_header(path) for c in _SENSOR_COLUMNS)


def read_calibration_data(path: str | os.PathLike, rate: float | None = None,
                          imu_axes: str = "FRD", *, accel_unit: str | None = None,
                          gyro_unit: str | None = None, require_rate: bool = False,
                          part_label: Callable[[str], Any] | None = None
                          ) -> tuple[ImuData, list[ImucalPart] | None, dict[str, Any]]:
    """The IMU data of a calibration, the blocks of an annotated imucal session (else
    None; ``part_label`` as in :func:`read_imucal`) and notes: ``format``, ``rate_hz``
    and ``rate_source`` (given / assumed / the file's time column)."""
    if is_imucal_file(path):
        if imu_axes.upper() != "FRD":
            raise InputError("--imu-axes is not supported for the imucal session format "
                             "(calibration is done in the sensor axes)", file=os.fspath(path))
        imu, parts = read_imucal(path, rate, accel_unit=accel_unit, gyro_unit=gyro_unit,
                                 require_rate=require_rate, part_label=part_label)
        notes = {"format": "imucal annotated session (part column)" if parts is not None
                 else "imucal session CSV",
                 "rate_hz": IMUCAL_RATE if rate is None else float(rate),
                 "rate_source": "--rate" if rate is not None else
                 "assumed (imucal example rate; the file has no time column: set --rate)"}
        return imu, parts, notes
    from .load import ImuOptions, load_imu
    opts = ImuOptions(axes=imu_axes,
                      gyro_unit=None if gyro_unit is None else counts_to_unit(gyro_unit,
                                                                            "--gyro-unit"),
                      accel_unit=None if accel_unit is None else counts_to_unit(
                          accel_unit, "--accel-unit"))
    imu = load_imu(path, opts)
    dt = float(np.median(np.diff(imu.t))) if len(imu) > 1 else math.nan
    return imu, None, {"format": "IMU file", "rate_hz": 1.0 / dt if dt > 0 else math.nan,
                       "rate_source": "time column of the file"}


def read_calibration_imu(path: str | os.PathLike, rate: float | None = None,
                         imu_axes: str = "FRD", *, accel_unit: str | None = None,
                         gyro_unit: str | None = None, require_rate: bool = False) -> ImuData:
    """An IMU file for calibration: the imucal session CSV (detected by its columns;
    ``rate`` default 102.4 Hz unless ``require_rate``; ``part`` labels not interpreted)
    or an IMU record of any format :func:`strapdown.io.load.load_imu` reads."""
    return read_calibration_data(path, rate, imu_axes, accel_unit=accel_unit,
                                 gyro_unit=gyro_unit, require_rate=require_rate)[0]


def _sniff_header(path: str | os.PathLike) -> list[str]:
    """Column names of the first non-comment, non-blank line (cheap: no full read; the
    real reader reports any problem with the file)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                text = line.strip().lstrip("\ufeff")
                if text and not text.startswith("#"):
                    return [c.strip().strip('"') for c in text.split(",")]
    except OSError:
        pass
    return []
