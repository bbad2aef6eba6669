"""Raw text IMU logs recorded by RTKLIB (STR2STR / RTKNAVI) with their time-tag file.

An IMU streaming text lines over a serial port, logged by RTKLIB's stream
server with the ``::T`` option, gives two files:

``imu.csv``
    the bytes as received: one line per sample, here ``ax, ay, az, gx, gy, gz,
    counter`` (accelerometer, gyro, the IMU's millisecond counter); no header;
    the first and the last line are usually cut by the start and stop of the
    logging.
``imu.csv.tag``
    the RTKLIB time-tag file: a 64-byte header (the text ``TIMETAG RTKLIB
    <version>`` padded with zeros, its last 4 bytes the uint32 PC tick [ms]
    at the file opening), uint32 start time (seconds since 1970-01-01 on the
    GPS scale) and float64 fraction [s], then one record per write to the log:
    uint32 tick [ms] since the opening and uint32 file position *after* the
    write (little-endian). (The data set README calls the header's uint32 a
    tick frequency; in ``imu_1730.csv.tag`` it is 705026197 -- the PC tick
    counter at the opening, ~8 days of uptime in ms. The tick unit is 1 ms:
    the ticks span 134.16 s while the IMU counter spans 134.26 s.)

Time of a sample (:func:`read_rtklib_imu`)
------------------------------------------
The byte that ends line ``i`` (its ``\\n``) was written at the first tag
record whose file position reaches it: its *receive time* is
``t_start + tick / 1000``. Receive times are quantized by the PC timer
(16 ms steps in the walk data) and delayed by the serial transfer, so the
sample times come from the IMU's own counter ``c_i`` (unwrapped modulo
``counter_modulus``) mapped to the receive times by a straight line,
``t_i = t_start + a + b (c_i - c_0) / 1000``, fitted by least squares and
refitted once without the receipts more than 5 robust σ from the line (late
deliveries). The line absorbs the clock-rate difference (``b - 1``: 9.5 ppm
in the walk data) and the mean transfer latency (the tags cannot separate
it: the samples are stamped at their mean receive time). The fit is
reported in :attr:`RtklibImuLog.clock` (``offset_s``: time of the first sample after the
tag start time, 21 ms in the walk data; ``rate_ppm``,
``residual_std_s``, ``residual_max_s``).

File positions count the bytes *as logged*. In the walk data set the log
was written with CR LF line ends and stored with LF only: the last tag
position (1,001,983) exceeds the file size (981,527) by exactly the number
of line ends (20,456), and with CR LF positions the receive-time residuals
are 4.8 ms RMS against 17.7 ms with LF positions. The reader detects this
(``line_ends="auto"``: CR LF when the last tag position equals the file
size plus the number of LF-only line ends) and reports it in
``clock["line_ends"]``.

Against the publisher's conversion ``imu_1730_sf.csv`` (its times are
``t_start + 1.000142 (c_i - c_0) / 1000``, starting at ``t_start`` itself)
these times are 4 to 21 ms later (median 12.5 ms).

Units and axes of the walk IMU (established from the data)
----------------------------------------------------------
* accelerometer in g (|f| = 1.012 at rest); converted with 9.80665 m/s²;
* gyro in **deg/s**, not rad/s as the data README says: the raw values reach
  114 (impossible in rad/s for a hand-held walk), the publisher's rad/s
  conversion equals raw / 57.3, and the integrated z rate over the walk
  (592 deg) matches the GNSS course change (-563 deg, opposite sign: z up);
* sensor axes ``LBU`` (x left, y back, z up of the carrying body), the
  author's mounting roll, pitch, yaw = 180°, 0°, -90° (``C_bs = R_z(-90°)
  R_x(180°)``, Groves 2nd ed. eq. 2.24; this matrix is its own inverse, so
  the two readings of "mounting with respect to the body" agree). Checked:
  the specific force at rest is along +z (up); the gyro z rate correlates
  -0.86 with the GNSS course rate; with the sensor's -y taken as forward, the
  low-passed horizontal specific force rotated by the gyro heading matches
  the GNSS acceleration best (correlation 0.64) at an initial heading whose
  difference to the GNSS course over the walk is -21° median -- the other
  three choices of forward axis would be 90° or 180° off.

Reported, never silently dropped (:attr:`RtklibImuLog.skipped`,
``duplicates``, ``gaps``, and an :class:`ImuLogWarning`): a cut first or
last line (fewer fields, or no line end), samples repeating the previous
counter value (dropped, the first kept), counter steps over ``gap_factor``
times the median step (kept, listed in :attr:`ImuData.gaps`). Anything else
-- a short or non-numeric line in the middle, the counter going backwards by
less than half the modulus -- is an :class:`InputError` naming the file, the
line and the column.
"""
from __future__ import annotations

import os
import struct
import warnings
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.axes import mat_from_axes, normalize_axes
from strapdown.io.files import read_bytes
from strapdown.io.imu_csv import ImuData
from strapdown.io.rtklib_pos import TIME_ORIGINS, gps_time_from_unix

__all__ = [
    "G0",
    "WALK_AXES",
    "WALK_COLUMNS",
    "ImuLogWarning",
    "RtklibImuLog",
    "TimeTag",
    "read_rtklib_imu",
    "read_rtklib_imu_log",
    "read_time_tag",
]

#: Standard gravity [m/s²] (unit 'g').
G0 = 9.80665
#: Field layout of the walk IMU log.
WALK_COLUMNS = ("accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z", "counter")
#: Sensor axes of the walk IMU (see the module notes).
WALK_AXES = "LBU"
_TAG_HEADER = 64
_TAG_MAGIC = b"TIMETAG RTKLIB"


class ImuLogWarning(UserWarning):
    """Lines skipped, duplicated samples dropped or gaps found in a raw IMU log."""


@dataclass(frozen=True, eq=False)
class TimeTag:
    """An RTKLIB time-tag file.

    Attributes
    ----------
    version : str
        Text after ``TIMETAG RTKLIB``.
    tick0 : int
        PC tick [ms] at the opening of the log (header bytes 60-63).
    start_unix : int
        Start time, whole seconds since 1970-01-01 on the GPS scale.
    start_fraction : float
        Fraction of a second of the start time.
    tick : numpy.ndarray of float64
        Tick [ms] since the opening of each write.
    position : numpy.ndarray of int64
        Log file position after each write [bytes].
    """

    version: str
    tick0: int
    start_unix: int
    start_fraction: float
    tick: np.ndarray
    position: np.ndarray


@dataclass(frozen=True, eq=False)
class RtklibImuLog:
    """A raw IMU log read with its time tags (:func:`read_rtklib_imu_log`).

    Attributes
    ----------
    imu : ImuData
        Rates [rad/s, m/s²], FRD, ``t`` on the GPS scale (``time_origin``).
    counter : numpy.ndarray
        Unwrapped IMU counter [ms] of each sample.
    receive_time : numpy.ndarray
        Receive time of each sample from the tags, same origin as ``imu.t``.
    clock : dict
        Fit of the counter to the receive times (module notes).
    lines : numpy.ndarray
        1-based line number in the log of each sample.
    skipped : list of tuple
        ``(line, reason)`` of the lines not read (cut first/last line).
    duplicates : list of int
        Lines dropped because they repeat the previous counter value.
    tag : TimeTag
        The time-tag file.
    """

    imu: ImuData
    counter: np.ndarray
    receive_time: np.ndarray
    clock: dict
    lines: np.ndarray
    skipped: list = field(default_factory=list)
    duplicates: list = field(default_factory=list)
    tag: TimeTag | None = None

    def to_frame(self) -> pd.DataFrame:
        """:meth:`ImuData.to_frame` plus ``counter`` and ``line`` columns."""
        df = self.imu.to_frame()
        df["counter"] = self.counter
        df["line"] = self.lines
        return df


def read_time_tag(path: str | os.PathLike) -> TimeTag:
    """Read an RTKLIB time-tag file (``<log>.tag``; layout in the module notes).

    Raises
    ------
    InputError
        Missing file, wrong header, a length that is not header + whole
        records, ticks going backwards or positions decreasing (naming the
        record and its byte offset).
    """
    name = os.fspath(path)
    buf = read_bytes(path, "time-tag file")
    if not buf.startswith(_TAG_MAGIC):
        raise InputError(f"not an RTKLIB time-tag file: it does not start with "
                         f"'{_TAG_MAGIC.decode()}'", file=name)
    if len(buf) < _TAG_HEADER + 12:
        raise InputError(f"time-tag file truncated: {len(buf)} bytes, the header alone is "
                         f"{_TAG_HEADER + 12}", file=name)
    rest = len(buf) - _TAG_HEADER - 12
    if rest % 8:
        raise InputError(f"time-tag file truncated: {rest} bytes of records is not a whole "
                         f"number of 8-byte (tick, position) records (last record at byte "
                         f"{len(buf) - rest % 8})", file=name)
    version = buf[len(_TAG_MAGIC):_TAG_HEADER - 4].split(b"\0")[0].decode(
        "ascii", errors="replace").strip()
    (tick0,) = struct.unpack_from("<I", buf, _TAG_HEADER - 4)
    start, frac = struct.unpack_from("<Id", buf, _TAG_HEADER)
    rec = np.frombuffer(buf, dtype="<u4", offset=_TAG_HEADER + 12).reshape(-1, 2)
    tick = rec[:, 0].astype(np.float64)
    pos = rec[:, 1].astype(np.int64)
    for what, x in (("tick", tick), ("file position", pos)):
        back = np.flatnonzero(np.diff(x) < 0)
        if back.size:
            k = int(back[0]) + 1
            raise InputError(f"record {k}: {what} {x[k]} is below the previous {x[k - 1]}; "
                             "expected non-decreasing", file=name,
                             column=f"byte {_TAG_HEADER + 12 + 8 * k}")
    if not (0.0 <= frac < 1.0):
        raise InputError(f"start-time fraction {frac!r} outside [0, 1)", file=name)
    return TimeTag(version=version, tick0=int(tick0), start_unix=int(start),
                   start_fraction=float(frac), tick=tick, position=pos)


def _split_lines(buf: bytes):
    """Line contents, their 1-based numbers, whether each ends with LF, LF-stream ends."""
    arr = np.frombuffer(buf, dtype=np.uint8)
    nl = np.flatnonzero(arr == 10)
    starts = np.r_[0, nl + 1]
    ends = np.r_[nl, arr.size]
    if starts[-1] >= arr.size:           # file ends with LF
        starts, ends = starts[:-1], ends[:-1]
    has_lf = ends < arr.size
    return starts, ends, has_lf


def _fit_clock(c: np.ndarray, tr: np.ndarray) -> tuple[float, float, np.ndarray]:
    x = (c - c[0]) / 1000.0
    keep = np.ones(x.size, dtype=bool)
    for _ in range(2):
        A = np.column_stack([np.ones(keep.sum()), x[keep]])
        coef = np.linalg.lstsq(A, tr[keep], rcond=None)[0]
        res = tr - (coef[0] + coef[1] * x)
        mad = 1.4826 * np.median(np.abs(res - np.median(res)))
        keep = np.abs(res) <= max(5.0 * mad, 1e-3)
    return float(coef[0]), float(coef[1]), res


def read_rtklib_imu_log(path: str | os.PathLike, tag: str | os.PathLike | None = None, *,
                        columns: tuple[str, ...] = WALK_COLUMNS, accel_unit: str = "g",
                        gyro_unit: str = "deg/s", imu_axes: str = WALK_AXES,
                        time_origin: str = "unix", counter_modulus: int = 2 ** 32,
                        gap_factor: float = 2.0, line_ends: str = "auto",
                        warn: bool = True) -> RtklibImuLog:
    """Read a raw text IMU log and its RTKLIB time tags (details in the module notes).

    Parameters
    ----------
    path
        The text log (comma-separated numbers, no header).
    tag
        Its time-tag file (default ``path + ".tag"``).
    columns
        Meaning of the fields, in order: ``accel_x..z``, ``gyro_x..z`` and
        ``counter`` must all appear (other names are read and ignored).
    accel_unit, gyro_unit
        Unit declarations of :func:`strapdown.io.units.parse_unit` (``"g"``,
        ``"m/s^2"``, ``"0.061 mg"``; ``"deg/s"``, ``"rad/s"``, ``"1/131 deg/s"``).
    imu_axes
        Sensor axis code (:mod:`strapdown.io.axes`); the result is FRD.
    time_origin
        ``"unix"``, ``"gps"`` or ``"week"`` (:mod:`strapdown.io.rtklib_pos`).
    counter_modulus
        The counter wraps to 0 after ``counter_modulus - 1`` [ms].
    gap_factor
        A counter step over ``gap_factor`` x the median step is a gap.
    line_ends
        ``"auto"``, ``"lf"`` or ``"crlf"``: line ends of the log *as written*
        (the tag positions count them).
    warn
        Issue an :class:`ImuLogWarning` for skipped lines, duplicates and gaps.

    Returns
    -------
    RtklibImuLog

    Raises
    ------
    InputError
        One line naming the file, line and column (module notes).
    """
    if time_origin not in TIME_ORIGINS:
        raise ValueError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}")
    from strapdown.io.units import parse_unit
    accel_scale = parse_unit(accel_unit, "accel", "rates")
    gyro_scale = parse_unit(gyro_unit, "gyro", "rates")
    need = ("accel_x", "accel_y", "accel_z", "gyro_x", "gyro_y", "gyro_z", "counter")
    missing = [c for c in need if c not in columns]
    if missing:
        from strapdown.errors import OptionError
        raise OptionError(f"the fields of a raw IMU log must include {', '.join(need)}; "
                          f"missing {', '.join(missing)}", "--columns")
    code = normalize_axes(imu_axes)
    name = os.fspath(path)
    tag_path = os.fspath(tag) if tag is not None else name + ".tag"
    buf = read_bytes(path, "IMU log")
    tt = read_time_tag(tag_path)
    starts, ends, has_lf = _split_lines(buf)
    nf = len(columns)
    texts = [buf[a:b].decode("ascii", errors="replace").strip() for a, b in zip(starts, ends)]
    counts = np.array([t.count(",") + 1 if t else 0 for t in texts], dtype=np.int64)
    skipped: list[tuple[int, str]] = []
    use = np.ones(len(texts), dtype=bool)
    use[counts == 0] = False                                      # blank lines
    idx = np.flatnonzero(use)
    if idx.size == 0:
        raise InputError("no data lines", file=name)
    k = int(idx[0])
    if counts[k] != nf:
        skipped.append((k + 1, f"first line cut by the logger ({counts[k]} fields, "
                        f"expected {nf})"))
        use[k] = False
    k = int(idx[-1])
    if use[k] and (counts[k] != nf or not has_lf[k]):
        why = (f"{counts[k]} fields, expected {nf}" if counts[k] != nf
               else "no line end: the counter may be cut")
        skipped.append((k + 1, f"last line cut by the logger ({why})"))
        use[k] = False
    idx = np.flatnonzero(use)
    bad = idx[counts[idx] != nf]
    if bad.size:
        k = int(bad[0])
        n = int(counts[k])
        col = columns[n] if n < nf else None
        msg = (f"truncated line: {n} fields, expected {nf} ({', '.join(columns)}); the line "
               f"ends before '{col}'" if n < nf else f"{n} fields, expected {nf} "
               f"({', '.join(columns)})")
        raise InputError(msg, file=name, row=k + 1, column=col)
    if idx.size < 2:
        raise InputError("fewer than 2 complete IMU lines", file=name)
    import io as _io
    body = "\n".join(texts[i] for i in idx)
    df = pd.read_csv(_io.StringIO(body), header=None, names=list(columns), dtype=str,
                     engine="c")
    vals = {}
    for j, c in enumerate(columns):
        v = pd.to_numeric(df[c], errors="coerce").to_numpy(np.float64)
        nonf = ~np.isfinite(v)
        if nonf.any():
            r = int(np.argmax(nonf))
            raise InputError(f"not a number: '{df[c].iloc[r]}'; expected a number",
                             file=name, row=int(idx[r]) + 1, column=c)
        vals[c] = v
    lines = idx + 1
    # counter: unwrap, duplicates, backwards steps, gaps
    c = vals["counter"].copy()
    d = np.diff(c)
    wraps = d < -counter_modulus / 2
    c[1:] += np.cumsum(wraps) * float(counter_modulus)
    d = np.diff(c)
    back = np.flatnonzero(d < 0)
    if back.size:
        r = int(back[0]) + 1
        raise InputError(f"IMU counter goes back from {vals['counter'][r - 1]:.0f} (line "
                         f"{lines[r - 1]}) to {vals['counter'][r]:.0f}; expected increasing "
                         f"values (or a wrap at {counter_modulus})", file=name,
                         row=int(lines[r]), column="counter")
    dup = np.r_[False, d == 0]
    duplicates = [int(x) for x in lines[dup]]
    # receive time of each line (its LF byte) from the tags
    mode = line_ends
    if mode == "auto":
        mode = ("crlf" if tt.position[-1] == len(buf) + int(has_lf.sum())
                and b"\r" not in buf else "lf")
    # position after the line end of each line in the stream as logged: with CR LF
    # written and LF stored, line k (0-based) is preceded by k CRs and has its own
    k_all = np.arange(starts.size)
    end_pos = ends + has_lf + ((k_all + has_lf) if mode == "crlf" else 0)
    e = end_pos[idx]
    kk = np.searchsorted(tt.position, e, side="left")
    if np.any(kk >= tt.position.size):
        r = int(np.argmax(kk >= tt.position.size))
        raise InputError(f"line {lines[r]} (byte {int(e[r])} as logged) is beyond the last "
                         f"time tag (position {int(tt.position[-1])}); wrong tag file?",
                         file=name, row=int(lines[r]))
    recv = tt.tick[kk] / 1000.0 + tt.start_fraction
    keep = ~dup
    cc, rr = c[keep], recv[keep]
    a0, b1, res = _fit_clock(cc, rr)
    t_rel = a0 + b1 * (cc - cc[0]) / 1000.0          # seconds after start_unix (whole)
    t, _week = gps_time_from_unix(np.full(t_rel.size, float(tt.start_unix)), time_origin,
                                  t_rel)
    recv_t, _ = gps_time_from_unix(np.full(rr.size, float(tt.start_unix)), time_origin, rr)
    step = np.diff(cc)
    med = float(np.median(step))
    gi = np.flatnonzero(step > gap_factor * med)
    gaps = np.column_stack((t[gi], t[gi + 1])) if gi.size else np.empty((0, 2))
    mat = mat_from_axes(code)
    acc = np.column_stack([vals[f"accel_{a}"] for a in "xyz"])[keep] * accel_scale
    gyr = np.column_stack([vals[f"gyro_{a}"] for a in "xyz"])[keep] * gyro_scale
    if np.abs(gyr).max() > 50.0:
        r = int(np.argmax(np.abs(gyr).max(axis=1) > 50.0))
        raise InputError(f"gyro {np.abs(gyr[r]).max():.4g} rad/s > 50 rad/s looks like "
                         "deg/s; declare the unit (--gyro-unit deg/s)", file=name,
                         row=int(lines[keep][r]), column="gyro_x")
    imu = ImuData(t=t, kind="rates", gyro=gyr @ mat.T, accel=acc @ mat.T, source=name,
                  gaps=gaps, imu_axes=code, time_origin=time_origin,
                  gps_week=_week if time_origin == "week" else None)
    clock = {"offset_s": a0 - tt.start_fraction, "rate_ppm": (b1 - 1.0) * 1e6,
             "residual_std_s": float(np.std(res)), "residual_max_s": float(np.max(np.abs(res))),
             "line_ends": mode, "counter_step_median_ms": med,
             "counter_wraps": int(wraps.sum()), "rate_hz": 1000.0 / float(np.mean(step)),
             "start_unix": tt.start_unix + tt.start_fraction}
    if warn and (skipped or duplicates or gi.size):
        parts = []
        if skipped:
            parts.append("skipped " + "; ".join(f"line {ln}: {why}" for ln, why in skipped))
        if duplicates:
            parts.append(f"{len(duplicates)} samples repeating the previous counter dropped "
                         f"(lines {', '.join(map(str, duplicates[:5]))}"
                         f"{', ...' if len(duplicates) > 5 else ''})")
        if gi.size:
            parts.append(f"{gi.size} gaps over {gap_factor:g} x the {med:g} ms median step "
                         f"(first after line {int(lines[keep][gi[0]])}, "
                         f"{step[gi[0]]:g} ms)")
        warnings.warn(ImuLogWarning(f"{name}: " + "; ".join(parts)), stacklevel=2)
    return RtklibImuLog(imu=imu, counter=cc, receive_time=recv_t, clock=clock,
                        lines=lines[keep], skipped=skipped, duplicates=duplicates, tag=tt)


def read_rtklib_imu(path: str | os.PathLike, tag: str | os.PathLike | None = None,
                    **kwargs) -> ImuData:
    """:func:`read_rtklib_imu_log` returning only the :class:`ImuData` (rates, FRD).

    Parameters
    ----------
    path, tag, **kwargs
        As for :func:`read_rtklib_imu_log`.

    Returns
    -------
    ImuData
    """
    return read_rtklib_imu_log(path, tag, **kwargs).imu
