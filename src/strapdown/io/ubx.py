"""u-blox UBX logs: the receiver's navigation solution (UBX-NAV-PVT) as a GNSS fix frame.

:func:`read_ubx_pvt` reads every NAV-PVT message of a UBX stream (other UBX
messages, NMEA sentences and RTCM3 frames interleaved in the same file are
skipped) through `pyubx2 <https://github.com/semuconsulting/pyubx2>`_ (the
optional extra ``strapdown[ubx]``) and returns the fix frame of
:mod:`strapdown.io.gnss_csv`:

=====================================  ======================================================
column                                 from NAV-PVT (u-blox M8/F9 interface description,
                                       UBX-NAV-PVT)
=====================================  ======================================================
index ``t`` [s]                        ``iTOW`` [ms, GPS time of week] + the GPS week, on the
                                       GPS time scale, origin ``time_origin`` (see below)
``lat, lon`` [deg]                     ``lat, lon``
``alt`` [m]                            ``height`` (above the WGS-84 ellipsoid)
``sigma_n, sigma_e`` [m]               ``hAcc / sqrt(2)`` (``hAcc`` is a horizontal, 2-D
                                       accuracy; split equally over north and east)
``sigma_d`` [m]                        ``vAcc``
``VN, VE, VD`` [m/s]                   ``velN, velE, velD``
``sigma_vn, sigma_ve, sigma_vd`` [m/s] ``sAcc / sqrt(3)`` (3-D speed accuracy, split equally)
``alt_msl`` [m]                        ``hMSL`` (above mean sea level)
``fixType, carrSoln, numSV, pDOP``     as logged (``carrSoln`` 0 none, 1 RTK float, 2 fixed)
``hAcc, vAcc, sAcc`` [m, m, m/s]       as logged, in SI units
=====================================  ======================================================

The GPS week is not in NAV-PVT: it is taken from the UTC date and time of the
same message as ``round((t_utc - iTOW - GPS epoch) / 1 week)`` -- the
difference between UTC and GPS time (18 s since 2017) is far below half a
week, so no leap-second table is needed. An epoch whose date/time are not
valid (``validDate``/``validTime`` = 0) is dropped (counted).

Time origins (``time_origin``, as in :mod:`strapdown.io.rtklib_pos`):
``"unix"`` seconds since 1970-01-01 on the GPS scale (RTKLIB time tags),
``"gps"`` since 1980-01-06, ``"week"`` seconds of the first epoch's GPS week.

Dropped epochs (counted in ``df.attrs["dropped"]`` by reason, never silently):
``fixType`` not 3 (3-D) or 4 (GNSS + dead reckoning), ``gnssFixOk = 0``,
``invalidLlh = 1``, invalid date/time. Corrupt UBX frames (bad checksum or
length) are counted in ``attrs["n_corrupt"]`` and skipped; non-increasing
``iTOW`` is an error naming the message and its byte offset.

High precision (``high_precision=True``, default): a UBX-NAV-HPPOSLLH message
with the same ``iTOW`` as a kept NAV-PVT epoch (and ``invalidLlh = 0``)
replaces ``lat, lon`` by ``lat + latHp`` [1e-7 + 1e-9 deg], ``alt`` and
``alt_msl`` by ``height + heightHp``, ``hMSL + hMSLHp`` [mm + 0.1 mm], and
``hAcc, vAcc`` (hence the σ) by its 0.1 mm values; the column ``hp`` (bool)
marks those epochs and ``attrs`` holds ``n_hppos`` (messages read) and
``n_hppos_merged``. The payload is decoded here from the interface
description's byte layout (36 bytes: version, reserved, flags, iTOW, lon,
lat, height, hMSL [I4], lonHp, latHp, heightHp, hMSLHp [I1], hAcc, vAcc [U4]).

A frame cut off by the end of the file is an error naming its byte offset
(``allow_truncated=True`` drops it).

IMU (:func:`read_ubx_imu`)
--------------------------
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

In the walk data set (``rtklib-walk/gnss_1730.ubx``) all 536 NAV-PVT epochs
are RTK solutions of the receiver itself (``carrSoln`` 2 = fixed on 349
epochs, 1 = float on 187; ``hAcc`` 14-16 mm), identical in position to the
``.pos`` file of the set; it has no NAV-HPPOSLLH and no ESF messages.
"""
from __future__ import annotations

import math
import os
import struct
import warnings
from collections import Counter
from pathlib import Path

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.timescale import GPS_EPOCH_UNIX, TIME_ORIGINS, WEEK_SECONDS

__all__ = ["ESF_TYPES", "GOOD_FIX_TYPES", "read_ubx_imu", "read_ubx_pvt"]

#: ESF data types used: name -> (type, scale to SI). Gyro 2^-12 deg/s, accel 2^-10 m/s^2.
ESF_TYPES: dict[str, tuple[int, float]] = {
    "gyro_x": (14, math.radians(2.0 ** -12)), "gyro_y": (13, math.radians(2.0 ** -12)),
    "gyro_z": (5, math.radians(2.0 ** -12)), "accel_x": (16, 2.0 ** -10),
    "accel_y": (17, 2.0 ** -10), "accel_z": (18, 2.0 ** -10),
}
_HPPOSLLH = struct.Struct("<BxxBIiiiibbbbII")

#: NAV-PVT ``fixType`` values kept: 3-D fix, GNSS + dead reckoning.
GOOD_FIX_TYPES = (3, 4)


def _pyubx2():
    try:
        import pyubx2
    except ImportError:                                        # pragma: no cover
        raise InputError("reading UBX files needs pyubx2: pip install 'strapdown[ubx]' "
                         "(or pip install pyubx2)") from None
    return pyubx2


def _decode_hpposllh(payload: bytes) -> tuple[int, tuple[float, ...]] | None:
    """NAV-HPPOSLLH payload -> (iTOW [ms], (lat, lon [deg], height, hMSL, hAcc, vAcc [m]));
    None when ``invalidLlh`` is set or the payload is not 36 bytes."""
    if len(payload) != _HPPOSLLH.size:
        return None
    (_ver, flags, itow, lon, lat, height, hmsl, lon_hp, lat_hp, h_hp, hmsl_hp, hacc,
     vacc) = _HPPOSLLH.unpack(payload)
    if flags & 1:
        return None
    return itow, ((lat * 100 + lat_hp) * 1e-9, (lon * 100 + lon_hp) * 1e-9,
                  (height * 10 + h_hp) * 1e-4, (hmsl * 10 + hmsl_hp) * 1e-4, hacc * 1e-4,
                  vacc * 1e-4)


def read_ubx_pvt(path: str | os.PathLike, *, time_origin: str = "unix",
                 fix_types: tuple[int, ...] = GOOD_FIX_TYPES, high_precision: bool = True,
                 allow_truncated: bool = False) -> pd.DataFrame:
    """Read the NAV-PVT solutions of a u-blox UBX log.

    Parameters
    ----------
    path
        UBX file (other UBX, NMEA and RTCM3 messages may be interleaved).
    time_origin
        ``"unix"`` (default), ``"gps"`` or ``"week"`` (module notes).
    fix_types
        ``fixType`` values kept (default 3-D and GNSS + DR).
    high_precision
        Merge NAV-HPPOSLLH positions into the NAV-PVT epochs of the same
        ``iTOW`` (module notes).
    allow_truncated
        Drop a frame cut off by the end of the file instead of raising.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s]; the columns of the module notes. ``attrs``:
        ``source``, ``time_origin``, ``gps_week``, ``n_messages`` (NAV-PVT
        read), ``dropped`` (dict reason -> count), ``n_corrupt``,
        ``n_hppos``, ``n_hppos_merged``, ``n_truncated``.

    Raises
    ------
    InputError
        File missing or unreadable, no NAV-PVT message, no valid epoch,
        ``iTOW`` not strictly increasing (naming message and byte offset), a
        truncated last frame (naming its byte offset).

    References
    ----------
    u-blox, *u-blox F9 HPG 1.32 Interface Description* (UBX-22008968), UBX-NAV-PVT
    and UBX-NAV-HPPOSLLH.
    """
    if time_origin not in TIME_ORIGINS:
        raise ValueError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}; "
                         f"got {time_origin!r}")
    pyubx2 = _pyubx2()
    name = os.fspath(path)
    corrupt: list[str] = []
    rows: list[tuple] = []
    dropped: Counter = Counter()
    n_msg = 0
    hppos: dict[int, tuple[float, ...]] = {}
    n_hppos = 0
    last_end = [0]
    truncated: list[int] = []

    def on_error(err) -> None:
        text = str(err)
        if "terminated unexpectedly" in text:
            truncated.append(last_end[0])
        else:
            corrupt.append(text)

    try:
        stream = open(path, "rb")
    except FileNotFoundError:
        raise InputError("file not found", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None
    with stream:
        reader = pyubx2.UBXReader(stream, protfilter=pyubx2.UBX_PROTOCOL,
                                  quitonerror=pyubx2.ERR_LOG,
                                  errorhandler=on_error)
        for raw, msg in reader:
            last_end[0] = stream.tell()
            identity = getattr(msg, "identity", "") if msg is not None else ""
            if identity == "NAV-HPPOSLLH":
                n_hppos += 1
                hp = _decode_hpposllh(bytes(raw[6:-2]))
                if hp is not None:
                    hppos[hp[0]] = hp[1]
                continue
            if identity != "NAV-PVT":
                continue
            n_msg += 1
            offset = stream.tell() - len(raw)
            if msg.fixType not in fix_types:
                dropped[f"fixType {msg.fixType}"] += 1
                continue
            if not msg.gnssFixOk:
                dropped["gnssFixOk 0"] += 1
                continue
            if getattr(msg, "invalidLlh", 0):
                dropped["invalidLlh"] += 1
                continue
            if not (msg.validDate and msg.validTime):
                dropped["invalid date/time"] += 1
                continue
            utc = (np.datetime64(f"{msg.year:04d}-{msg.month:02d}-{msg.day:02d}T"
                                 f"{msg.hour:02d}:{msg.min:02d}:{msg.second:02d}", "s")
                   .astype(np.int64) + msg.nano * 1e-9)
            tow = msg.iTOW / 1000.0
            week = int(round((utc - tow - GPS_EPOCH_UNIX) / WEEK_SECONDS))
            rows.append((n_msg, offset, week, msg.iTOW, msg.lat, msg.lon, msg.height * 1e-3,
                         msg.hMSL * 1e-3, msg.hAcc * 1e-3, msg.vAcc * 1e-3, msg.velN * 1e-3,
                         msg.velE * 1e-3, msg.velD * 1e-3, msg.sAcc * 1e-3, msg.fixType,
                         getattr(msg, "carrSoln", 0), msg.numSV, msg.pDOP))
    if truncated and not allow_truncated:
        raise InputError(f"truncated file: the UBX frame after byte offset {truncated[0]} is "
                         "cut off by the end of the file; pass allow_truncated=True to drop it",
                         file=name)
    if n_msg == 0:
        raise InputError("no UBX NAV-PVT message found (enable NAV-PVT output on the "
                         "receiver); expected a u-blox UBX log", file=name)
    if not rows:
        raise InputError(f"no valid NAV-PVT epoch among {n_msg} messages (dropped: "
                         + ", ".join(f"{k} x{v}" for k, v in dropped.items()) + ")", file=name)
    a = np.array(rows, dtype=np.float64)
    is_hp = np.zeros(len(rows), dtype=bool)
    if high_precision and hppos:
        for k, r in enumerate(rows):
            hp = hppos.get(r[3])
            if hp is not None:
                a[k, 4], a[k, 5], a[k, 6], a[k, 7], a[k, 8], a[k, 9] = hp
                is_hp[k] = True
    week0 = int(a[0, 2])
    tow = a[:, 3] / 1000.0
    t_week = (a[:, 2] - week0) * WEEK_SECONDS + tow
    bad = np.flatnonzero(np.diff(t_week) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(f"NAV-PVT message {int(a[k, 0])} (byte offset {int(a[k, 1])}): "
                         f"iTOW {int(a[k, 3])} ms does not follow {int(a[k - 1, 3])} ms of "
                         f"message {int(a[k - 1, 0])}; epochs must strictly increase",
                         file=name, column="iTOW")
    if time_origin == "unix":
        t = (GPS_EPOCH_UNIX + week0 * WEEK_SECONDS) + t_week
    elif time_origin == "gps":
        t = week0 * WEEK_SECONDS + t_week
    else:
        t = t_week
    s2, s3 = math.sqrt(2.0), math.sqrt(3.0)
    df = pd.DataFrame({
        "lat": a[:, 4], "lon": a[:, 5], "alt": a[:, 6],
        "sigma_n": a[:, 8] / s2, "sigma_e": a[:, 8] / s2, "sigma_d": a[:, 9],
        "VN": a[:, 10], "VE": a[:, 11], "VD": a[:, 12],
        "sigma_vn": a[:, 13] / s3, "sigma_ve": a[:, 13] / s3, "sigma_vd": a[:, 13] / s3,
        "alt_msl": a[:, 7], "fixType": a[:, 14].astype(np.int64),
        "carrSoln": a[:, 15].astype(np.int64), "numSV": a[:, 16].astype(np.int64),
        "pDOP": a[:, 17], "hAcc": a[:, 8], "vAcc": a[:, 9], "sAcc": a[:, 13], "hp": is_hp,
    }, index=pd.Index(t, name="t"))
    # a zero accuracy (never seen, but legal in the message) would be an infinite weight
    for c in ("sigma_n", "sigma_e", "sigma_d", "sigma_vn", "sigma_ve", "sigma_vd"):
        df[c] = df[c].clip(lower=1e-3)
    df.attrs.update(source=name, time_origin=time_origin, gps_week=week0, n_messages=n_msg,
                    dropped=dict(dropped), n_corrupt=len(corrupt),
                    corrupt_first=corrupt[:3], n_hppos=n_hppos,
                    n_hppos_merged=int(is_hp.sum()), n_truncated=len(truncated))
    return df


def _ubx_frames(buf: bytes, name: str, allow_truncated: bool):
    """Yield ``(number, offset, cls, id, payload)`` of every UBX frame with a good checksum.

    Bytes outside frames (NMEA, RTCM3, noise) are skipped. Returns the number of
    frames with a bad checksum through ``StopIteration.value``.
    """
    i, size, k, bad = 0, len(buf), 0, 0
    while True:
        j = buf.find(b"\xb5\x62", i)
        if j < 0:
            return bad
        n = buf[j + 4] | (buf[j + 5] << 8) if j + 6 <= size else -1
        if n < 0 or j + 8 + n > size:
            if allow_truncated:
                return bad
            raise InputError(f"truncated file: the UBX frame at byte offset {j} is cut off by "
                             f"the end of the file ({size - j} of "
                             f"{'?' if n < 0 else n + 8} bytes); pass allow_truncated=True to "
                             "drop it", file=name)
        body = np.frombuffer(buf, dtype=np.uint8, count=4 + n, offset=j + 2).astype(np.int64)
        ck_a = int(body.sum()) & 0xFF
        ck_b = int((np.arange(body.size, 0, -1) * body).sum()) & 0xFF
        if buf[j + 6 + n] != ck_a or buf[j + 7 + n] != ck_b:
            bad += 1
            i = j + 2
            continue
        k += 1
        yield k, j, buf[j + 2], buf[j + 3], buf[j + 6:j + 6 + n]
        i = j + 8 + n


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
    try:
        buf = Path(path).read_bytes()
    except FileNotFoundError:
        raise InputError("file not found", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None
    found: dict[str, list] = {"ESF-RAW": [], "ESF-MEAS": []}
    n_frames, n_malformed = 0, 0
    gen = _ubx_frames(buf, name, allow_truncated)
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
