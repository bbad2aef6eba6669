"""KF-GINS text files and configuration (i2Nav group, Wuhan University).

KF-GINS (https://github.com/i2Nav-WHU/KF-GINS, README section 2.2 "Data
format", ``dataset/kf-gins.yaml`` and the loaders in ``src/fileio``) is an
EKF GNSS/INS loosely coupled integration; the data sets of
``awesome-gins-datasets`` use the same files. Frames (README 2.1): IMU axes
forward-right-down (``FRD``, our body frame), navigation frame north-east-down,
Euler angles roll, pitch, yaw with the z-y-x rotation order (ours:
``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``, the yaw is our heading).

All files are text without a header, one record per line, fields separated by
any run of blanks, tabs or commas (KF-GINS splits on ``", \\t"`` and skips
empty fields). This reader also skips blank lines and lines starting with
``#`` or ``%`` (KF-GINS itself would not).

IMU file (:func:`read_kfgins_imu`, :func:`write_kfgins_imu`)
    ====  ======================================  =====
    col   content                                 unit
    ====  ======================================  =====
    1     GPS seconds of week                     s
    2-4   angle increments x, y, z (FRD)          rad
    5-7   velocity increments x, y, z (FRD)       m/s
    8     optional: odometer speed (some data     m/s
          sets; ``imudatalen: 8``), not read
    ====  ======================================  =====

    Each increment covers the interval ending at its time tag, as in
    :class:`~strapdown.io.imu_csv.ImuData` (row 0 unused: KF-GINS uses the first
    record at ``starttime`` only as the previous epoch).
GNSS file (:func:`read_kfgins_gnss`, :func:`write_kfgins_gnss`)
    7 fields: SOW [s], latitude, longitude [deg], ellipsoidal height [m], σ
    north, east, down [m]. The loader also reads 13 fields: after the height the
    velocity north, east, down [m/s], then the 3 position σ and 3 velocity σ
    [m/s] (``gnssfileloader.h``: any other count than 7 takes the position σ from
    fields 8-10); 10 fields (velocity, no velocity σ) are accepted by the same
    rule.
Navigation result / ground truth (:func:`read_kfgins_nav`, :func:`write_kfgins_nav`)
    11 fields: GPS week (KF-GINS writes 0), SOW [s], latitude, longitude [deg],
    ellipsoidal height [m], velocity north, east, down [m/s], roll, pitch, yaw
    [deg]. KF-GINS prints ``%-15.9lf``; :func:`write_kfgins_nav` prints 9
    decimals (11 for latitude and longitude, 1e-11 deg ~ 1 µm).
Configuration
    ``kf-gins.yaml``: :mod:`strapdown.io.kfgins_yaml`.

Time: every time is GPS seconds of week (``time_origin = "week"``); the week
number is not in the IMU and GNSS files (``gps_week`` None).

Errors: every problem is an :class:`~strapdown.errors.InputError` on one line
naming the file, the 1-based line in the file and the column: a binary file,
a wrong number of fields, a field that is not a finite number, a time that does
not strictly increase, a latitude outside ±90°, a σ <= 0, a time gap or an
increment too large for its interval (IMU).
"""
from __future__ import annotations

import io
import os
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io._csv_write import atomic_text
from strapdown.io.files import read_bytes
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.gnss_csv import StaleEpochWarning, find_stale
from strapdown.io.imu_csv import GAP_FACTOR, ImuData
from strapdown.io.plausibility import MAX_ACCEL, MAX_RATE
from strapdown.io.timescale import GPS_EPOCH_UNIX
from strapdown.io.trajectory_csv import QUAT_COLUMNS, STATE_COLUMNS
from strapdown.rotation import quat_from_rph

__all__ = [
    "write_kfgins_imu",
    "write_kfgins_gnss",
    "GNSS_FIELDS",
    "IMU_FIELDS",
    "NAV_FIELDS",
    "SECONDS_PER_WEEK",
    "read_kfgins_gnss",
    "read_kfgins_imu",
    "read_kfgins_nav",
    "write_kfgins_nav",
]

#: Names used in messages for the fields of an IMU record.
IMU_FIELDS: tuple[str, ...] = ("sow", "dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y",
                               "dv_z", "odometer")
#: Names of the fields of a 13-field GNSS record (7-field: sow, lat, lon, alt, sigma_*).
GNSS_FIELDS: tuple[str, ...] = ("sow", "lat", "lon", "alt", "VN", "VE", "VD", "sigma_n",
                                "sigma_e", "sigma_d", "sigma_vn", "sigma_ve", "sigma_vd")
#: Names of the fields of a navigation-result record.
NAV_FIELDS: tuple[str, ...] = ("week", "sow", "lat", "lon", "alt", "VN", "VE", "VD", "roll",
                               "pitch", "yaw")
SECONDS_PER_WEEK = 604800.0

_GNSS7 = ("sow", "lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d")
_SEPARATORS = np.array([ord(" "), ord("\t"), ord(","), ord("\r"), ord("\f"), ord("\v")],
                       dtype=np.uint8)
#: Byte classes: 0 part of a field, 1 separator (blank, tab, comma, CR, FF, VT), 2 newline,
#: 3 control byte of a binary file.
_BYTE_KIND = np.zeros(256, dtype=np.uint8)
_BYTE_KIND[:32] = 3
_BYTE_KIND[127] = 3
_BYTE_KIND[_SEPARATORS] = 1
_BYTE_KIND[10] = 2
_TO_SPACE = bytes.maketrans(b",\t\r\f\v", b"     ")


# ---------------------------------------------------------------------- text tables
def _read_table(path: str | os.PathLike, counts_allowed: Sequence[int],
                names: Sequence[str] | Mapping[int, Sequence[str]],
                what: str) -> tuple[np.ndarray, np.ndarray]:
    """Parse a header-less KF-GINS text table.

    Returns ``(values, lines)``: ``values`` (n, k) float64 with k the field count
    of the file (one of ``counts_allowed``), ``lines`` the 1-based line number
    of each record. Vectorized: fields are counted on the byte array, numbers
    parsed by the pandas C parser.
    """
    name = os.fspath(path)
    buf = read_bytes(path, "KF-GINS text file")
    if buf.startswith(b"\xef\xbb\xbf"):
        buf = b"   " + buf[3:]
    arr = np.frombuffer(buf, dtype=np.uint8)
    kind = _BYTE_KIND[arr]                     # 0 token, 1 separator, 2 newline, 3 control
    if arr.size and kind.max() == 3:
        k = int(np.argmax(kind == 3))
        line = buf.count(b"\n", 0, k) + 1
        raise InputError(f"binary data (byte 0x{int(arr[k]):02x} at offset {k}); expected a "
                         f"KF-GINS text file ({what}); KF-GINS binary files are not read",
                         file=name, row=line)
    nl = np.flatnonzero(kind == 2)
    n_lines = nl.size + (1 if arr.size and arr[-1] != 10 else 0)
    tok = kind == 0
    start = tok.copy()
    start[1:] &= ~tok[:-1]
    pos = np.flatnonzero(start)
    tok_line = np.searchsorted(nl, pos)         # 0-based line of every field
    counts = np.bincount(tok_line, minlength=n_lines) if n_lines else np.zeros(0, np.int64)
    first = np.ones(pos.size, dtype=bool)
    first[1:] = tok_line[1:] != tok_line[:-1]
    comment = np.zeros(n_lines, dtype=bool)
    comment[tok_line[first]] = np.isin(arr[pos[first]], [ord("#"), ord("%")])
    data_lines = np.flatnonzero((counts > 0) & ~comment)
    expected = "/".join(map(str, counts_allowed))
    if data_lines.size == 0:
        raise InputError(f"no data records; expected lines of {expected} numbers ({what})",
                         file=name)
    c = counts[data_lines]
    k = int(c[0]) if int(c[0]) in counts_allowed else int(counts_allowed[0])
    if isinstance(names, Mapping):
        names = names[k]
    bad = np.flatnonzero(c != k)
    if bad.size:
        r = int(bad[0])
        n = int(c[r])
        line = int(data_lines[r]) + 1
        ref = "" if r == 0 else f" as on line {int(data_lines[0]) + 1}"
        if n < k:
            raise InputError(f"wrong number of fields: found {n}, expected {k}{ref} ({what}); "
                             f"the record ends before field {n + 1} ({names[n]}) (truncated "
                             "line?)", file=name, row=line, column=names[n])
        raise InputError(f"wrong number of fields: found {n}, expected {expected} ({what})",
                         file=name, row=line)
    if comment.any():                      # blank out comment lines (pandas skips them)
        work = bytearray(buf)
        line_start = np.concatenate(([0], nl + 1))
        for j in np.flatnonzero(comment):   # comment lines only
            a, b = int(line_start[j]), int(nl[j]) if j < nl.size else len(buf)
            work[a:b] = b" " * (b - a)
        text = bytes(work)
    else:
        text = buf
    text = text.translate(_TO_SPACE)
    frame = pd.read_csv(io.BytesIO(text), sep=r"\s+", header=None,
                        skip_blank_lines=True, engine="c", low_memory=False)
    if frame.shape != (data_lines.size, k):                     # pragma: no cover
        raise InputError(f"cannot parse: found {frame.shape[0]} records x {frame.shape[1]} "
                         f"fields for {data_lines.size} data lines of {k} fields", file=name)
    values = np.empty((data_lines.size, k), dtype=np.float64)
    worst: tuple[int, int] | None = None
    for j in range(k):
        col = frame[j]
        if col.dtype.kind in "fiu":
            v = col.to_numpy(dtype=np.float64)
        else:
            v = pd.to_numeric(col, errors="coerce").to_numpy(dtype=np.float64, na_value=np.nan)
        values[:, j] = v
        badj = ~np.isfinite(v)
        if badj.any():
            r = int(np.argmax(badj))
            if worst is None or (r, j) < worst:
                worst = (r, j)
    if worst is not None:
        r, j = worst
        raw = str(frame.iat[r, j])
        try:
            float(raw)
            problem = f"'{raw}' is not finite"
        except ValueError:
            problem = f"not a number: '{raw[:40]}'"
        raise InputError(f"{problem}; expected a number (field {j + 1} of {k})", file=name,
                         row=int(data_lines[r]) + 1, column=names[j])
    return values, data_lines + 1


def _check_increasing(t: np.ndarray, lines: np.ndarray, name: str, column: str = "sow") -> None:
    bad = np.flatnonzero(~(np.diff(t) > 0.0))
    if bad.size:
        k = int(bad[0])
        kind = "duplicated" if t[k + 1] == t[k] else "decreasing"
        raise InputError(f"{kind} time {float(t[k + 1])!r} s after {float(t[k])!r} s on line "
                         f"{int(lines[k])}; the time must strictly increase", file=name,
                         row=int(lines[k + 1]), column=column)


def _check_range(values: np.ndarray, bad: np.ndarray, lines: np.ndarray, name: str,
                 column: str, message: str) -> None:
    idx = np.flatnonzero(bad)
    if idx.size:
        r = int(idx[0])
        raise InputError(message.format(value=repr(float(values[r]))), file=name,
                         row=int(lines[r]), column=column)


# ---------------------------------------------------------------------- IMU
def read_kfgins_imu(path: str | os.PathLike, *, imu_axes: str = "FRD",
                    allow_gaps: bool = False, check_units: bool = True) -> ImuData:
    """Read a KF-GINS IMU text file (increments, GPS seconds of week).

    Parameters
    ----------
    path
        Text file of 7 (or more) fields per line: SOW [s], angle increments
        x, y, z [rad], velocity increments x, y, z [m/s] (see the module notes;
        fields after the seventh, e.g. an odometer speed, are not read).
    imu_axes
        Axes of the file; KF-GINS uses ``FRD`` (README 2.1). Others are
        rotated to FRD with :func:`strapdown.io.axes.mat_from_axes`.
    allow_gaps
        Accept intervals longer than 1.5 times the median and list them in
        :attr:`ImuData.gaps` instead of raising.
    check_units
        Reject an angle increment above 50 rad/s or a velocity increment
        above 2000 m/s² over its interval (rates or degrees in the file?).

    Returns
    -------
    ImuData
        ``kind="increments"``, FRD, ``t`` in GPS seconds of week (and
        ``time_origin="week"`` when :class:`ImuData` has that field).

    Raises
    ------
    InputError
        Binary file, fewer than 7 fields or a varying field count, a
        non-number, non-increasing time, a gap, implausible increments, fewer
        than 2 records; naming file, line and field.
    """
    name = os.fspath(path)
    code = normalize_axes(imu_axes)
    values, lines = _read_table(path, tuple(range(7, 40)), IMU_FIELDS + tuple(
        f"field{j}" for j in range(9, 41)), "IMU: SOW, 3 angle increments [rad], 3 velocity "
        "increments [m/s]")
    if values.shape[0] < 2:
        raise InputError("fewer than 2 IMU records; an IMU file needs at least 2", file=name,
                         row=int(lines[-1]))
    t = np.ascontiguousarray(values[:, 0])
    _check_increasing(t, lines, name)
    dt = np.diff(t)
    med = float(np.median(dt))
    gap_idx = np.flatnonzero(dt > GAP_FACTOR * med)
    if gap_idx.size and not allow_gaps:
        k = int(gap_idx[0])
        raise InputError(f"time gap: {dt[k]:.6g} s after line {int(lines[k])} = "
                         f"{dt[k] / med:.3g} x the median interval {med:.6g} s "
                         f"({gap_idx.size} gap{'s' if gap_idx.size > 1 else ''}); allow gaps "
                         "with allow_gaps=True", file=name, row=int(lines[k + 1]), column="sow")
    if check_units:
        for j, limit, unit, rate_unit in ((1, MAX_RATE, "rad", "rad/s"),
                                          (2, MAX_RATE, "rad", "rad/s"),
                                          (3, MAX_RATE, "rad", "rad/s"),
                                          (4, MAX_ACCEL, "m/s", "m/s²"),
                                          (5, MAX_ACCEL, "m/s", "m/s²"),
                                          (6, MAX_ACCEL, "m/s", "m/s²")):
            rate = np.abs(values[1:, j]) / dt
            over = np.flatnonzero(rate > limit)
            if over.size:
                r = int(over[0])
                raise InputError(
                    f"{IMU_FIELDS[j]} = {float(values[r + 1, j])!r} {unit} over {dt[r]:.6g} s is "
                    f"{rate[r]:.4g} {rate_unit} > {limit:g} {rate_unit}: too large for an "
                    f"increment (rates, or degrees, instead of increments in {unit}?)",
                    file=name, row=int(lines[r + 1]), column=IMU_FIELDS[j])
    gyro = values[:, 1:4]
    accel = values[:, 4:7]
    if code != "FRD":
        mat_bs = mat_from_axes(code)
        gyro = gyro @ mat_bs.T
        accel = accel @ mat_bs.T
    gaps = (np.column_stack((t[gap_idx], t[gap_idx + 1])) if gap_idx.size
            else np.empty((0, 2)))
    kwargs: dict[str, Any] = {}
    if "time_origin" in ImuData.__dataclass_fields__:
        kwargs["time_origin"] = "week"
    return ImuData(t=t, kind="increments", gyro=gyro, accel=accel, source=name, gaps=gaps,
                   imu_axes=code, **kwargs)


# ---------------------------------------------------------------------- GNSS
def read_kfgins_gnss(path: str | os.PathLike) -> pd.DataFrame:
    """Read a KF-GINS GNSS position file into the GNSS fix frame.

    Parameters
    ----------
    path
        Text file of 7 fields (SOW [s], lat, lon [deg], height [m], σ N, E, D
        [m]), 10 fields (SOW, lat, lon, h, VN, VE, VD [m/s], σ N, E, D) or 13
        fields (10 + velocity σ N, E, D [m/s]); see the module notes.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` = SOW [s]; ``lat, lon, alt, sigma_n, sigma_e, sigma_d`` [+
        ``VN, VE, VD`` [+ ``sigma_vn, sigma_ve, sigma_vd``]] and ``stale`` (an
        epoch repeating the previous one exactly, as
        :func:`strapdown.io.gnss_csv.read_gnss`). ``attrs``: ``source``,
        ``time_origin="week"``, ``gps_week=None``, ``n_stale``, ``stale_lines``.

    Raises
    ------
    InputError
        Binary file, a field count other than 7, 10 or 13 or varying, a
        non-number, non-increasing time, latitude outside [-90, 90] deg,
        longitude outside [-180, 360] deg, a σ <= 0; naming file, line, field.

    Warns
    -----
    StaleEpochWarning
        If stale epochs were found.
    """
    name = os.fspath(path)
    values, lines = _read_table(path, (7, 10, 13), {7: _GNSS7, 10: GNSS_FIELDS[:10],
                                                    13: GNSS_FIELDS}, "GNSS: SOW, lat, lon [deg], "
                                "h [m], (VN, VE, VD [m/s],) sigma N, E, D [m]")
    k = values.shape[1]
    names = _GNSS7 if k == 7 else GNSS_FIELDS[:k]
    cols = {n: np.ascontiguousarray(values[:, j]) for j, n in enumerate(names)}
    t = cols.pop("sow")
    _check_increasing(t, lines, name)
    _check_range(cols["lat"], np.abs(cols["lat"]) > 90.0, lines, name, "lat",
                 "lat = {value} deg is outside [-90, 90] deg")
    _check_range(cols["lon"], (cols["lon"] < -180.0) | (cols["lon"] > 360.0), lines, name,
                 "lon", "lon = {value} deg is outside [-180, 360] deg")
    for c in ("sigma_n", "sigma_e", "sigma_d", "sigma_vn", "sigma_ve", "sigma_vd"):
        if c in cols:
            unit = "m/s" if c.startswith("sigma_v") else "m"
            _check_range(cols[c], ~(cols[c] > 0.0), lines, name, c,
                         f"{c} = {{value}} {unit}: a standard deviation must be > 0")
    order = [c for c in ("lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD",
                         "sigma_vn", "sigma_ve", "sigma_vd") if c in cols]
    frame = pd.DataFrame({c: cols[c] for c in order}, index=pd.Index(t, name="t"))
    stale = find_stale(np.column_stack([cols[c] for c in order]))
    frame["stale"] = stale
    stale_lines = [int(x) for x in lines[stale]]
    frame.attrs.update(source=name, time_origin="week", gps_week=None,
                       n_stale=len(stale_lines), stale_lines=stale_lines)
    if stale_lines:
        warnings.warn(StaleEpochWarning(
            f"{name}: {len(stale_lines)} stale GNSS epoch{'s' if len(stale_lines) > 1 else ''} "
            f"(all fields repeat the previous epoch) at lines "
            f"{', '.join(map(str, stale_lines[:10]))}{', ...' if len(stale_lines) > 10 else ''}"
            "; flagged in column 'stale', not dropped"), stacklevel=2)
    return frame


# ---------------------------------------------------------------------- navigation result
def read_kfgins_nav(path: str | os.PathLike) -> pd.DataFrame:
    """Read a KF-GINS navigation result (``KF_GINS_Navresult.nav``) or ground truth.

    Parameters
    ----------
    path
        Text file of 11 fields: week, SOW [s], lat, lon [deg], h [m], VN, VE,
        VD [m/s], roll, pitch, yaw [deg].

    Returns
    -------
    pandas.DataFrame
        The trajectory frame of :mod:`strapdown.io.trajectory_csv`: index
        ``t`` [s] = SOW + 604800 (week - first week) (continues past the end of
        the week), columns ``lat, lon, alt, VN, VE, VD, roll, pitch, heading``
        (heading = yaw in [0, 360) deg) and ``q_w, q_x, q_y, q_z`` = ``q_nb`` of
        ``Rz(yaw) Ry(pitch) Rx(roll)``. ``attrs``: ``source``,
        ``time_origin="week"``, ``gps_week`` (first week; None when the file
        has 0, the KF-GINS placeholder).

    Raises
    ------
    InputError
        Binary file, a field count other than 11, a non-number, a
        non-integer or negative week, non-increasing time, latitude or pitch
        outside [-90, 90] deg; naming file, line and field.
    """
    name = os.fspath(path)
    values, lines = _read_table(path, (11,), NAV_FIELDS, "navigation result: week, SOW, lat, "
                                "lon [deg], h [m], VN, VE, VD [m/s], roll, pitch, yaw [deg]")
    week = values[:, 0]
    _check_range(week, (week != np.round(week)) | (week < 0), lines, name, "week",
                 "week = {value}: expected a GPS week number (integer >= 0)")
    t = values[:, 1] + SECONDS_PER_WEEK * (week - week[0])
    _check_increasing(t, lines, name)
    for j, c in ((2, "lat"), (9, "pitch")):
        _check_range(values[:, j], np.abs(values[:, j]) > 90.0, lines, name, c,
                     c + " = {value} deg is outside [-90, 90] deg")
    roll, pitch, yaw = values[:, 8], values[:, 9], values[:, 10]
    heading = np.mod(yaw, 360.0)
    heading = np.where(heading >= 360.0, 0.0, heading)
    q_nb = quat_from_rph(np.radians(roll), np.radians(pitch), np.radians(yaw))
    data = dict(zip(STATE_COLUMNS, (values[:, 2], values[:, 3], values[:, 4], values[:, 5],
                                    values[:, 6], values[:, 7], roll, pitch, heading)))
    data.update(zip(QUAT_COLUMNS, q_nb.T))
    frame = pd.DataFrame({c: np.ascontiguousarray(v) for c, v in data.items()},
                         index=pd.Index(np.ascontiguousarray(t), name="t"))
    w0 = int(week[0])
    frame.attrs.update(source=name, time_origin="week", gps_week=w0 if w0 > 0 else None)
    return frame


def write_kfgins_nav(traj: pd.DataFrame, path: str | os.PathLike, *, gps_week: int = 0) -> None:
    """Write a trajectory frame as a KF-GINS navigation result (11 fields), atomically.

    Parameters
    ----------
    traj
        Trajectory frame indexed by ``t`` [s] (or with a ``t`` column) with
        ``lat, lon, alt, VN, VE, VD, roll, pitch, heading`` [deg, m, m/s, deg].
        ``t`` is taken as GPS seconds of week of ``gps_week`` (values past
        604800 s go to the following weeks); with
        ``traj.attrs["time_origin"] == "gps"`` (seconds since 1980-01-06) the
        week is computed from ``t``; likewise for ``"unix"`` (seconds since
        1970 on the GPS scale, :mod:`strapdown.io.timescale`).
    path
        Output file; written to a temporary file in the same directory, then
        renamed with :func:`os.replace`.
    gps_week
        GPS week of ``t = 0`` (KF-GINS writes 0, meaning unknown).

    Raises
    ------
    InputError
        A missing column, a non-finite value, a
        negative time.
    """
    name = os.fspath(path)
    need = STATE_COLUMNS
    missing = [c for c in need if c not in traj.columns]
    if missing:
        raise InputError(f"cannot write a KF-GINS navigation result: missing column "
                         f"'{missing[0]}'; expected {', '.join(need)}", file=name,
                         column=missing[0])
    origin = traj.attrs.get("time_origin")
    t = np.asarray(traj["t"] if "t" in traj.columns else traj.index, dtype=np.float64)
    if origin in ("unix", "gps"):
        # seconds on the GPS scale (no leap seconds): weeks since 1980-01-06 directly
        t = t - (GPS_EPOCH_UNIX if origin == "unix" else 0.0)
        gps_week = 0
    if t.size and (not np.all(np.isfinite(t)) or t.min() < 0.0):
        raise InputError("time must be finite and >= 0 s (GPS seconds of week)", file=name,
                         column="t")
    k = np.floor(t / SECONDS_PER_WEEK)
    week = int(gps_week) + k
    sow = t - k * SECONDS_PER_WEEK
    cols = [np.asarray(traj[c], dtype=np.float64) for c in need]
    body = np.column_stack([week, sow] + cols)
    bad = ~np.isfinite(body)
    if bad.any():
        r, j = np.argwhere(bad)[0]
        raise InputError(f"non-finite value at t = {float(t[r])!r} s; cannot write", file=name,
                         column=NAV_FIELDS[j] if j < 2 else need[j - 2])
    fmt = ["%d", "%.9f", "%.11f", "%.11f"] + ["%.9f"] * 7
    with atomic_text(name, encoding="ascii") as fh:
        np.savetxt(fh, body, fmt=fmt, delimiter=" ")


def _seconds_of_week(t: np.ndarray, origin: str | None, name: str) -> np.ndarray:
    """Time tags as KF-GINS writes them: GPS seconds of week (``t`` itself when its scale
    is unknown or already ``"week"``; Unix/GPS-epoch seconds reduced to their week)."""
    if origin in ("unix", "gps"):
        since = t - (GPS_EPOCH_UNIX if origin == "unix" else 0.0)
        return since - np.floor(since[0] / SECONDS_PER_WEEK) * SECONDS_PER_WEEK
    if t.size and (not np.all(np.isfinite(t)) or t.min() < 0.0):
        raise InputError("time must be finite and >= 0 s (GPS seconds of week)", file=name,
                         column="t")
    return t


def write_kfgins_imu(imu: ImuData, path: str | os.PathLike) -> None:
    """Write an IMU record as a KF-GINS IMU text file (atomic).

    One line per sample after the first: GPS seconds of week, angle increments x, y, z
    [rad], velocity increments x, y, z [m/s] over the interval ending at that time,
    FRD axes, blank-separated, ``%.9f`` s and ``%.12e`` increments (rates data are
    converted with :meth:`ImuData.increments`, the trapezoid rule). The first sample
    has no increment and is written with zeros, so that the record starts at the
    same time.
    """
    name = os.fspath(path)
    t, dth, dv = imu.increments()
    sow = _seconds_of_week(np.asarray(t, dtype=np.float64), imu.time_origin, name)
    body = np.column_stack([sow, dth, dv])
    with atomic_text(name, encoding="ascii") as fh:
        np.savetxt(fh, body, fmt=["%.9f"] + ["%.12e"] * 6, delimiter=" ")


def write_kfgins_gnss(gnss: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write GNSS fixes as a KF-GINS GNSS text file (atomic).

    Seven fields (SOW, lat, lon [deg], h [m], σ N, E, D [m]) or, with velocity and its
    σ, thirteen (SOW, lat, lon, h, VN, VE, VD, σ N, E, D, σ VN, VE, VD), the layouts
    :func:`read_kfgins_gnss` reads. Position σ are required.
    """
    name = os.fspath(path)
    need = ["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"]
    missing = [c for c in need if c not in gnss.columns]
    if missing:
        raise InputError(f"cannot write a KF-GINS GNSS file: missing column '{missing[0]}'",
                         file=name, column=missing[0])
    vel = [c for c in GNSS_FIELDS[4:7] + GNSS_FIELDS[10:]]
    cols = (GNSS_FIELDS[1:] if all(c in gnss.columns for c in vel)
            else ("lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"))
    t = np.asarray(gnss["t"] if "t" in gnss.columns else gnss.index, dtype=np.float64)
    sow = _seconds_of_week(t, gnss.attrs.get("time_origin"), name)
    body = np.column_stack([sow] + [np.asarray(gnss[c], dtype=np.float64) for c in cols])
    if not np.all(np.isfinite(body)):
        r, j = np.argwhere(~np.isfinite(body))[0]
        raise InputError(f"non-finite value at t = {float(t[r])!r} s; cannot write",
                         file=name, column=(("t",) + tuple(cols))[j])
    fmt = ["%.9f", "%.11f", "%.11f"] + ["%.6f"] * (len(cols) - 2)
    with atomic_text(name, encoding="ascii") as fh:
        np.savetxt(fh, body, fmt=fmt, delimiter=" ")
