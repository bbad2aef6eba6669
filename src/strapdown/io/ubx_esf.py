"""u-blox UBX sensor data: ESF-RAW / ESF-MEAS messages as an IMU record.

:func:`read_ubx_imu` reads the gyro and accelerometer samples that a u-blox
dead-reckoning receiver (ZED-F9R, NEO-M8U, ...) logs in its UBX stream and
returns :class:`~strapdown.io.imu_csv.ImuData` (rates, FRD after
``imu_axes``). The frames are walked by :mod:`strapdown.io.ubx_frame` (no
pyubx2 needed).

UBX-ESF-RAW (class 0x10, id 0x03: 4 reserved bytes, then ``(data X4, sTtag
U4)`` pairs) or UBX-ESF-MEAS (0x10 0x02: ``timeTag U4, flags X2, id U2``, then
``numMeas`` words ``data X4``, then ``calibTtag U4`` when ``calibTtagValid``).
Each data word holds a signed 24-bit value in bits 0-23 and the data type in
bits 24-29 (u-blox, *ZED-F9R HPS 1.30 Interface Description* / *u-blox 8 /
M8 Receiver Description*, section "ESF measurement data", table of data
types):

=========  =============================  =============================
type       quantity                       scaling
=========  =============================  =============================
14, 13, 5  gyro x, y, z angular rate      2^-12 deg/s
16, 17, 18 accelerometer x, y, z          2^-10 m/s^2
12         gyro temperature               1e-2 deg C (not returned)
=========  =============================  =============================

Samples with the same time tag make one IMU epoch; an epoch needs all six
gyro/accel types exactly once, others are dropped (counted in a warning).

Time: the sensor time tag (``sTtag`` of ESF-RAW, ``timeTag`` of ESF-MEAS)
counts ``tag_unit`` seconds (default 1 ms) in an unsigned ``tag_bits``-bit
(default 32) counter; wrap-arounds are unwrapped (a step back of more than
half the counter range is a wrap). The tag is the receiver's local sensor
clock and is not tied to GPS time in these messages, so ``t`` is *relative*:
seconds since the first epoch (``ImuData.time_origin`` is left unset). The
tag unit differs between firmware generations -- check the returned sample
rate against the configured one (the warning and docstring of
:func:`read_ubx_imu` say how).

The walk data set (``rtklib-walk/gnss_1730.ubx``) has no ESF messages: this
reader is tested on streams generated with pyubx2.
"""
from __future__ import annotations

import math
import os
import struct
import warnings

import numpy as np

from strapdown.errors import InputError
from strapdown.io.files import read_bytes
from strapdown.io.ubx_frame import iter_frames

__all__ = ["ESF_TYPES", "read_ubx_imu"]

#: ESF data types used: name -> (type, scale to SI). Gyro 2^-12 deg/s, accel 2^-10 m/s^2.
ESF_TYPES: dict[str, tuple[int, float]] = {
    "gyro_x": (14, math.radians(2.0 ** -12)), "gyro_y": (13, math.radians(2.0 ** -12)),
    "gyro_z": (5, math.radians(2.0 ** -12)), "accel_x": (16, 2.0 ** -10),
    "accel_y": (17, 2.0 ** -10), "accel_z": (18, 2.0 ** -10),
}


def _esf_words(cls_id: tuple[int, int], payload: bytes) -> tuple[np.ndarray, np.ndarray] | None:
    """(data words, time tags) of an ESF-RAW or ESF-MEAS payload (uint32 arrays)."""
    if cls_id == (0x10, 0x03):                               # ESF-RAW
        if len(payload) < 4 or (len(payload) - 4) % 8:
            return None
        pairs = np.frombuffer(payload, dtype="<u4", offset=4).reshape(-1, 2)
        return pairs[:, 0], pairs[:, 1]
    if len(payload) < 8:                                     # ESF-MEAS
        return None
    tag, flags = struct.unpack_from("<IH", payload)
    n = (flags >> 11) & 0x1F
    if len(payload) < 8 + 4 * n:
        return None
    words = np.frombuffer(payload, dtype="<u4", count=n, offset=8)
    return words, np.full(n, tag, dtype=np.uint32)


def _unwrap(tags: np.ndarray, bits: int) -> np.ndarray:
    """Unsigned counter -> monotonic int64 (a step back by > half the range is a wrap)."""
    t = tags.astype(np.int64)
    d = np.diff(t)
    span = 1 << bits
    d = np.where(d < -(span // 2), d + span, d)
    return np.concatenate(([t[0]], t[0] + np.cumsum(d))) if t.size else t


def read_ubx_imu(path: str | os.PathLike, *, imu_axes: str = "FRD", message: str = "auto",
                 tag_unit: float = 1e-3, tag_bits: int = 32, allow_gaps: bool = False,
                 allow_truncated: bool = False):
    """Read the gyro and accelerometer samples of UBX-ESF-RAW (or ESF-MEAS) messages.

    Parameters
    ----------
    path
        UBX log (other UBX messages and NMEA may be interleaved).
    imu_axes
        Axis code of the sensor frame (:func:`strapdown.io.axes.mat_from_axes`);
        the data are rotated to FRD as :func:`strapdown.io.read_imu` does.
    message
        ``"auto"`` (ESF-RAW if the file has any, else ESF-MEAS), ``"ESF-RAW"``
        or ``"ESF-MEAS"``.
    tag_unit
        Seconds per count of the sensor time tag (default 1 ms). Check the
        sample interval of the result against the configured rate (e.g.
        ``numpy.median(numpy.diff(imu.t))`` = 0.01 s at 100 Hz); a warning is
        given when it is outside 0.2 ms .. 1 s.
    tag_bits
        Width of the time-tag counter (wrap-around at ``2**tag_bits`` counts).
    allow_gaps
        Accept intervals longer than 1.5x the median (reported in
        ``ImuData.gaps``) instead of raising.
    allow_truncated
        Drop a frame cut off by the end of the file instead of raising.

    Returns
    -------
    ImuData
        ``kind="rates"``: ``gyro`` [rad/s] and ``accel`` [m/s^2] in FRD,
        ``t`` [s] relative to the first epoch (module notes, *IMU*).

    Raises
    ------
    InputError
        File missing or unreadable, no ESF message or no complete epoch,
        a truncated frame (byte offset), time tags going back (message number
        and byte offset), a gap (unless ``allow_gaps``).

    Warns
    -----
    UserWarning
        Epochs dropped for missing or repeated data types; an implausible
        sample interval.

    References
    ----------
    u-blox, *ZED-F9R HPS 1.30 Interface Description* (UBX-22010984), UBX-ESF-RAW,
    UBX-ESF-MEAS and "ESF measurement data" (data types and scaling).
    """
    from strapdown.io.axes import mat_from_axes, normalize_axes
    from strapdown.io.imu_csv import GAP_FACTOR, ImuData

    if message not in ("auto", "ESF-RAW", "ESF-MEAS"):
        raise ValueError(f"message must be 'auto', 'ESF-RAW' or 'ESF-MEAS'; got {message!r}")
    if not (tag_unit > 0 and 8 <= int(tag_bits) <= 64):
        raise ValueError(f"tag_unit must be > 0 and tag_bits in 8..64; got {tag_unit!r}, "
                         f"{tag_bits!r}")
    code = normalize_axes(imu_axes)
    name = os.fspath(path)
    buf = read_bytes(path, "UBX log")
    found: dict[str, list] = {"ESF-RAW": [], "ESF-MEAS": []}
    n_frames, n_malformed = 0, 0
    gen = iter_frames(buf, name, allow_truncated)
    while True:
        try:
            k, off, cls, mid, payload = next(gen)
        except StopIteration as stop:
            n_bad = stop.value or 0
            break
        n_frames += 1
        if cls != 0x10 or mid not in (0x02, 0x03):
            continue
        words = _esf_words((cls, mid), payload)
        if words is None:
            n_malformed += 1
            continue
        found["ESF-RAW" if mid == 0x03 else "ESF-MEAS"].append((k, off) + words)
    if message == "auto":
        message = "ESF-RAW" if found["ESF-RAW"] else "ESF-MEAS"
    msgs = found[message]
    if not msgs:
        what = f"{n_frames} UBX frames" if n_frames else "no UBX frame at all"
        raise InputError(f"no UBX {message} message with IMU data found ({what}; enable "
                         "ESF-RAW or ESF-MEAS output); expected a u-blox log with sensor data",
                         file=name)
    data = np.concatenate([m[2] for m in msgs])
    tags = np.concatenate([m[3] for m in msgs])
    msg_no = np.concatenate([np.full(m[2].size, m[0]) for m in msgs])
    msg_off = np.concatenate([np.full(m[2].size, m[1]) for m in msgs])
    dtype = (data >> 24) & 0x3F
    value = (data & 0xFFFFFF).astype(np.int64)
    value -= (value & 0x800000) << 1                        # sign of the 24-bit field
    col = np.full(dtype.size, -1)
    for j, (_c, (typ, _s)) in enumerate(ESF_TYPES.items()):
        col[dtype == typ] = j
    use = col >= 0
    if not use.any():
        raise InputError(f"{message}: no gyro/accel data types (14, 13, 5, 16, 17, 18) among "
                         f"types {sorted(set(dtype.tolist()))}", file=name)
    data_col, value, tags = col[use], value[use], tags[use]
    msg_no, msg_off = msg_no[use], msg_off[use]
    epoch = np.concatenate(([0], np.cumsum(tags[1:] != tags[:-1])))
    n_ep = int(epoch[-1]) + 1
    count = np.zeros((n_ep, 6), dtype=np.int64)
    np.add.at(count, (epoch, data_col), 1)
    vals = np.zeros((n_ep, 6))
    scale = np.array([s for _t, s in ESF_TYPES.values()])
    vals[epoch, data_col] = value * scale[data_col]
    first = np.searchsorted(epoch, np.arange(n_ep))           # first sample of each epoch
    complete = np.all(count == 1, axis=1)
    n_missing = int(np.sum(np.any(count == 0, axis=1)))
    n_repeat = int(np.sum(np.any(count > 1, axis=1)))
    if not complete.any():
        raise InputError(f"{message}: no epoch has all six gyro/accel types once "
                         f"({n_ep} time tags)", file=name)
    ticks = _unwrap(tags[first], int(tag_bits))[complete]
    where_no, where_off = msg_no[first][complete], msg_off[first][complete]
    dt_ticks = np.diff(ticks)
    if np.any(dt_ticks <= 0):
        k = int(np.argmax(dt_ticks <= 0)) + 1
        raise InputError(f"{message} message {int(where_no[k])} (byte offset "
                         f"{int(where_off[k])}): sensor time tag does not increase (after message "
                         f"{int(where_no[k - 1])}); expected increasing sTtag", file=name,
                         column="sTtag")
    t = (ticks - ticks[0]) * float(tag_unit)
    if n_missing or n_repeat or n_bad or n_malformed:
        warnings.warn(f"{name}: {message}: {n_missing} epochs with a gyro/accel type missing "
                      f"and {n_repeat} with one repeated were dropped; {n_bad} UBX frames with "
                      f"a bad checksum and {n_malformed} malformed ESF payloads skipped "
                      f"({int(complete.sum())} epochs kept)", stacklevel=2)
    gyro, accel = vals[complete, :3], vals[complete, 3:]
    gaps = np.empty((0, 2))
    if t.size > 2:
        dt = np.diff(t)
        med = float(np.median(dt))
        gap_idx = np.flatnonzero(dt > GAP_FACTOR * med)
        if gap_idx.size and not allow_gaps:
            k = int(gap_idx[0])
            raise InputError(f"{message} message {int(where_no[k + 1])} (byte offset "
                             f"{int(where_off[k + 1])}): time gap of {dt[k]:.6g} s = "
                             f"{dt[k] / med:.3g} x the median interval {med:.6g} s "
                             f"({gap_idx.size} gaps); allow with allow_gaps=True", file=name,
                             column="sTtag")
        gaps = np.column_stack((t[gap_idx], t[gap_idx + 1]))
        if not 2e-4 <= med <= 1.0:
            warnings.warn(f"{name}: median IMU interval {med:.6g} s with tag_unit={tag_unit:g} s "
                          "is implausible; check tag_unit against the sensor rate",
                          stacklevel=2)
    if code != "FRD":
        mat = mat_from_axes(code)
        gyro, accel = gyro @ mat.T, accel @ mat.T
    return ImuData(t=t, kind="rates", gyro=gyro, accel=accel, source=name, gaps=gaps,
                   imu_axes=code)
