"""NMEA 0183 logs (text, or interleaved in a binary u-blox UBX stream) -> GNSS fix frame.

Format
------
NMEA 0183 (NMEA, *NMEA 0183 Standard for Interfacing Marine Electronic
Devices*, v4.11; u-blox, *F9 HPG Interface Description*, section "NMEA
protocol") sentences are ASCII lines

``$<talker><type>,<field>,<field>,...*<hh>\\r\\n``

with a two-letter talker (``GP`` GPS, ``GL`` GLONASS, ``GA`` Galileo, ``BD``/``GB``
BeiDou, ``GQ`` QZSS, ``GN`` combined: all read alike) and ``hh`` the
hexadecimal XOR of every byte between ``$`` and ``*``. Read here:

=======  ==============================================  =============================
type     fields used                                     columns of the returned frame
=======  ==============================================  =============================
``GGA``  UTC ``hhmmss.ss``, lat ``ddmm.mmmm`` N/S, lon   ``lat, lon`` [deg];
         ``dddmm.mmmm`` E/W, fix quality (0 invalid,     ``alt = alt_msl + geoid_sep``
         1 GPS, 2 DGPS, 4 RTK fixed, 5 RTK float, 6      (ellipsoidal, h = H + N) [m];
         DR, ...), satellites, HDOP, altitude above      ``alt_msl``, ``geoid_sep`` [m],
         mean sea level [m], geoid separation N [m]      ``quality``, ``num_sv``, ``hdop``
``RMC``  UTC time, status, speed over ground [knots],    ``ground_speed`` [m/s],
         course over ground [deg true], date ``ddmmyy``  ``course`` [deg]; the date
``VTG``  course [deg true], speed [knots, km/h]          as RMC when the epoch has no RMC
``GST``  UTC time, 1-σ error of latitude, longitude,     ``sigma_n, sigma_e, sigma_d`` [m]
         altitude [m]
``GSA``  VDOP (for the HDOP σ model only)                ``vdop``
``ZDA``  UTC time, day, month, 4-digit year              the date
=======  ==============================================  =============================

Other sentences (``GLL``, ``GSV``, ``TXT``, proprietary ``$P...``) are counted
in ``attrs["n_other"]`` and skipped.

Epochs
------
Consecutive sentences with the same UTC time of day (``RMC``, ``GGA``,
``GST``... of one second or sub-second epoch) make one epoch; ``VTG`` and
``GSA``, which carry no time, belong to the epoch of the sentence before
them. An epoch needs a ``GGA``; fixes of quality 0 are dropped and counted
(``attrs["dropped"]``, by reason).

Date and time
-------------
The UTC date comes from each epoch's ``RMC`` or ``ZDA``; an epoch without one
takes the date of the epoch before, advanced by a day when the time of day
goes back by more than 12 h (midnight roll-over); epochs before the first
dated one are dated backwards the same way. With no ``RMC``/``ZDA`` in the
file, ``date=`` (the UTC date of the first epoch, ``"YYYY-MM-DD"``) is
required. UTC is moved to the GPS time scale with the leap seconds of
:mod:`strapdown.io.timescale` (18 s since 2017), so that ``t`` shares the
time axis of :func:`strapdown.io.rtklib_pos.read_rtklib_pos` and
:func:`strapdown.io.ubx.read_ubx_pvt`; ``time_origin`` is ``"unix"``,
``"gps"`` or ``"week"`` as there.

Accuracy
--------
``sigma_n, sigma_e, sigma_d`` are the ``GST`` latitude, longitude and
altitude errors where the epoch has a ``GST``. Otherwise they are modelled
from the dilution of precision and an assumed user-equivalent range error
(UERE) per fix quality, :data:`DEFAULT_UERE` (``uere=`` to change):

.. math:: \\sigma_n = \\sigma_e = \\mathrm{HDOP}\\,\\sigma_{UERE} / \\sqrt{2},\\qquad
          \\sigma_d = \\mathrm{VDOP}\\,\\sigma_{UERE}

(HDOP is defined by :math:`\\sigma_n^2 + \\sigma_e^2 = \\mathrm{HDOP}^2
\\sigma_{UERE}^2`; Misra & Enge, *Global Positioning System*, 2nd ed., sec.
6.1), with ``VDOP = 1.5 HDOP`` when the epoch has no ``GSA``. The UERE values
are this package's assumption (a single-frequency SPS range error of a few
metres, Misra & Enge ch. 6; centimetres for RTK fixed): treat them as coarse.
``attrs["sigma_source"]`` counts epochs by source (``"GST"``, ``"HDOP x
UERE"``) and ``attrs["uere"]`` holds the table used. An epoch with neither
``GST`` nor HDOP leaves the whole σ group out (``sigma_source`` says so).

NMEA has no vertical velocity and no velocity accuracy, so the ``VN, VE, VD``
group is not filled: ``ground_speed`` and ``course`` are extra columns.

Reading
-------
A hand-written parser, not pynmea2/pynmeagps: the sentences read here are
few and simple, and parsing them directly gives messages that name the line
(or byte offset), the sentence and the field, and lets one scanner walk a
binary UBX stream: u-blox frames (``0xB5 0x62``, class, id, length, payload,
Fletcher checksum) are skipped whole (so a ``$`` inside a payload is never
taken for a sentence), anything else up to the next ``$`` or frame is
ignored. Records are named by 1-based line in a text file and by byte offset
in a binary one (``attrs["binary"]``).

Counted and skipped (``attrs``): sentences with a wrong checksum
(``n_bad_checksum``, ``bad_checksum_first``), without a checksum
(``n_no_checksum``; read anyway with ``require_checksum=False``), broken UBX
frames (``n_bad_ubx``). Errors (:class:`~strapdown.errors.InputError`, one
line naming the file, the record and the field): missing or unreadable file,
no sentence at all (a binary file is named as binary), no ``GGA`` fix, a
sentence whose checksum is right but whose field cannot be read (too few
fields, bad number, bad time or date, N/S or E/W flag), a file that ends
inside a sentence or a UBX frame (truncated; ``allow_truncated=True`` drops
the partial record), no date, time not strictly increasing.
"""
from __future__ import annotations

import datetime as _dt
import math
import os
import re
from collections import Counter

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io.files import read_bytes
from strapdown.io.ubx_frame import checksum_ok
from strapdown.io.timescale import TIME_ORIGINS, convert_origin, utc_to_gps, week_sow

__all__ = ["DEFAULT_UERE", "KNOT", "read_nmea"]

#: Metres per second in one knot (1852 m per hour).
KNOT = 1852.0 / 3600.0
#: Assumed 1-σ user-equivalent range error [m] by GGA fix quality, for the HDOP σ model.
DEFAULT_UERE: dict[int, float] = {
    1: 5.0,     # autonomous GNSS (SPS)
    2: 1.5,     # differential (DGPS, SBAS)
    3: 5.0,     # PPS
    4: 0.02,    # RTK fixed
    5: 0.5,     # RTK float
    6: 10.0,    # dead reckoning
    7: 5.0,     # manual input
    8: 5.0,     # simulator
}
#: VDOP assumed per HDOP when the epoch has no GSA.
VDOP_PER_HDOP = 1.5

_FRAME_OR_SENTENCE = re.compile(rb"\$|\xb5\x62")
_SENTENCE = re.compile(rb"\$([\x20-\x23\x25-\x7e]*)")
_ADDRESS = re.compile(r"[A-Z][A-Z0-9]{2,7}[,*]")
_CHECKSUM = re.compile(r"\*([0-9A-Fa-f]{2})\s*$")
_NL = b"\n"


class _Record:
    """Where a sentence is: 1-based line (text) or byte offset (binary)."""

    __slots__ = ("binary", "kind", "line", "offset")

    def __init__(self, line: int, offset: int, binary: bool, kind: str) -> None:
        self.line, self.offset, self.binary, self.kind = line, offset, binary, kind

    def where(self) -> str:
        return f"byte offset {self.offset}" if self.binary else f"line {self.line}"


def _error(name: str, rec: _Record, message: str, field: str | None = None) -> InputError:
    if rec.binary:
        return InputError(f"{rec.kind} sentence at byte offset {rec.offset}: {message}",
                          file=name, column=field)
    return InputError(f"{rec.kind} sentence: {message}", file=name, row=rec.line,
                      column=field)


def _scan(buf: bytes, stats: Counter):
    """Yield ``(offset, body)`` of each ``$...`` sentence, skipping whole UBX frames.

    ``body`` is the printable text after ``$`` (checksum included, line end
    excluded). Counts go to ``stats``: ``n_ubx``, ``n_bad_ubx``,
    ``n_truncated``; ``truncated`` / ``truncated_ubx`` hold the byte offset of
    a record cut off by the end of the file (the scan stops there).
    """
    i, size = 0, len(buf)
    while True:
        m = _FRAME_OR_SENTENCE.search(buf, i)
        if m is None:
            return
        j = m.start()
        if buf[j] == 0x24:                                   # '$'
            s = _SENTENCE.match(buf, j)
            body = s.group(1).decode("ascii")
            if s.end() >= size and not _CHECKSUM.search(body):
                stats["truncated"] = j
                stats["n_truncated"] += 1
                return
            i = max(s.end(), j + 1)
            if not _ADDRESS.match(body):
                stats["n_noise"] += 1                       # a '$' that starts no sentence
                continue
            yield j, body
            continue
        n = buf[j + 4] | (buf[j + 5] << 8) if j + 6 <= size else 0
        if j + 8 + n > size:
            stats["truncated_ubx"] = j
            stats["n_truncated"] += 1
            return
        if checksum_ok(buf, j, n):
            stats["n_ubx"] += 1
            i = j + 8 + n
        else:
            stats["n_bad_ubx"] += 1
            i = j + 2


def _time_of_day(name, rec, text, field="time") -> float:
    """``hhmmss.ss`` -> seconds of the day (a leap second 60.x is accepted)."""
    if len(text) < 6 or not text[:6].isdigit():
        raise _error(name, rec, f"bad UTC time '{text}'; expected hhmmss.ss", field)
    h, mi = int(text[0:2]), int(text[2:4])
    try:
        s = float(text[4:])
    except ValueError:
        raise _error(name, rec, f"bad UTC time '{text}'; expected hhmmss.ss", field) from None
    if h > 23 or mi > 59 or not 0.0 <= s < 61.0:
        raise _error(name, rec, f"bad UTC time '{text}'; expected hhmmss.ss", field)
    return h * 3600.0 + mi * 60.0 + s


def _number(name, rec, text, field, *, empty_ok=False):
    if text == "":
        if empty_ok:
            return math.nan
        raise _error(name, rec, "empty field; expected a number", field)
    try:
        v = float(text)
    except ValueError:
        raise _error(name, rec, f"not a number: '{text}'; expected a number", field) from None
    if not math.isfinite(v):
        raise _error(name, rec, f"not a finite number: '{text}'", field)
    return v


def _angle(name, rec, value, hemi, field, deg_digits, pos, neg) -> float:
    """``(d)ddmm.mmmm`` + hemisphere letter -> signed degrees."""
    dot = value.find(".")
    head = value if dot < 0 else value[:dot]
    if len(head) < 3 or not head.isdigit():
        raise _error(name, rec, f"bad {field} '{value}'; expected {'d' * deg_digits}mm.mmmm",
                     field)
    deg = int(head[:-2])
    minutes = _number(name, rec, value[len(head) - 2:], field)
    if minutes >= 60.0:
        raise _error(name, rec, f"bad {field} '{value}': minutes {minutes:g} >= 60", field)
    if hemi not in (pos, neg):
        raise _error(name, rec, f"hemisphere '{hemi}'; expected {pos} or {neg}",
                     f"{field} {pos}/{neg}")
    v = deg + minutes / 60.0
    limit = 90.0 if deg_digits == 2 else 180.0
    if v > limit:
        raise _error(name, rec, f"{field} {v:g} deg > {limit:g}", field)
    return -v if hemi == neg else v


def _need(name, rec, f, n, names):
    if len(f) < n:
        missing = names[len(f)] if len(f) < len(names) else f"field {len(f) + 1}"
        raise _error(name, rec, f"{len(f)} fields, expected at least {n} "
                     f"({', '.join(names[:n])}); the sentence ends before '{missing}'",
                     missing)


_GGA = ("time", "lat", "lat N/S", "lon", "lon E/W", "quality", "num_sv", "hdop", "alt_msl",
        "alt unit", "geoid_sep")
_RMC = ("time", "status", "lat", "lat N/S", "lon", "lon E/W", "speed", "course", "date")
_GST = ("time", "rms", "sigma major", "sigma minor", "orientation", "sigma lat",
        "sigma lon", "sigma alt")
_VTG = ("course", "T", "course magnetic", "M", "speed knots", "N", "speed km/h", "K")
_ZDA = ("time", "day", "month", "year")


def _parse_gga(name, rec, f) -> dict:
    _need(name, rec, f, 6, _GGA)
    q = _number(name, rec, f[5], "quality")
    out = {"quality": int(q)}
    if q == 0:
        return out
    if f[1] == "" or f[3] == "":
        out["no_position"] = True
        return out
    _need(name, rec, f, 9, _GGA)
    out["lat"] = _angle(name, rec, f[1], f[2], "lat", 2, "N", "S")
    out["lon"] = _angle(name, rec, f[3], f[4], "lon", 3, "E", "W")
    out["num_sv"] = _number(name, rec, f[6], "num_sv", empty_ok=True)
    out["hdop"] = _number(name, rec, f[7], "hdop", empty_ok=True)
    out["alt_msl"] = _number(name, rec, f[8], "alt_msl")
    out["geoid_sep"] = (_number(name, rec, f[10], "geoid_sep", empty_ok=True)
                        if len(f) > 10 else math.nan)
    return out


def _parse_date(name, rec, text) -> int:
    """``ddmmyy`` -> days since 1970-01-01 (years 80..99 -> 19xx, else 20xx)."""
    if len(text) != 6 or not text.isdigit():
        raise _error(name, rec, f"bad date '{text}'; expected ddmmyy", "date")
    d, mo, y = int(text[:2]), int(text[2:4]), int(text[4:])
    return _days(name, rec, 1900 + y if y >= 80 else 2000 + y, mo, d, "date")


def _days(name, rec, y, mo, d, field) -> int:
    try:
        return (_dt.date(y, mo, d) - _dt.date(1970, 1, 1)).days
    except ValueError:
        raise _error(name, rec, f"bad date {y:04d}-{mo:02d}-{d:02d}", field) from None


def _parse_rmc(name, rec, f) -> dict:
    _need(name, rec, f, 9, _RMC)
    out = {"day": _parse_date(name, rec, f[8]) if f[8] else None}
    spd = _number(name, rec, f[6], "speed", empty_ok=True)
    out["ground_speed"] = spd * KNOT
    out["course"] = _number(name, rec, f[7], "course", empty_ok=True)
    return out


def _parse_vtg(name, rec, f) -> dict:
    _need(name, rec, f, 7, _VTG)
    knots = _number(name, rec, f[4], "speed knots", empty_ok=True)
    kmh = _number(name, rec, f[6], "speed km/h", empty_ok=True)
    speed = knots * KNOT if math.isfinite(knots) else kmh / 3.6
    return {"ground_speed": speed, "course": _number(name, rec, f[0], "course", empty_ok=True)}


def _parse_gst(name, rec, f) -> dict:
    _need(name, rec, f, 8, _GST)
    vals = [_number(name, rec, f[k], c, empty_ok=True)
            for k, c in ((5, "sigma lat"), (6, "sigma lon"), (7, "sigma alt"))]
    if all(math.isfinite(v) and v > 0 for v in vals):
        return {"sigma": tuple(vals)}
    return {}


def _parse_zda(name, rec, f) -> dict:
    _need(name, rec, f, 4, _ZDA)
    try:
        d, mo, y = int(f[1]), int(f[2]), int(f[3])
    except ValueError:
        raise _error(name, rec, f"bad date fields '{f[1]},{f[2]},{f[3]}'; expected dd,mm,yyyy",
                     "date") from None
    return {"day": _days(name, rec, y, mo, d, "date")}


def _parse_gsa(name, rec, f) -> dict:
    if len(f) < 17:
        return {}
    return {"vdop": _number(name, rec, f[16].split("*")[0], "vdop", empty_ok=True)}


_PARSERS = {"GGA": _parse_gga, "RMC": _parse_rmc, "VTG": _parse_vtg, "GST": _parse_gst,
            "ZDA": _parse_zda, "GSA": _parse_gsa}
_TIMED = {"GGA", "RMC", "GST", "ZDA"}


def _checksum(body: str) -> tuple[str, str | None, bool]:
    """(data, checksum text or None, checksum ok)."""
    m = _CHECKSUM.search(body)
    if m is None:
        return body.rstrip(), None, False
    data = body[:m.start()]
    x = 0
    for ch in data.encode("ascii"):
        x ^= ch
    return data, m.group(1), x == int(m.group(1), 16)


def _date_argument(date) -> int | None:
    if date is None:
        return None
    if isinstance(date, _dt.datetime):
        date = date.date()
    if isinstance(date, _dt.date):
        return (date - _dt.date(1970, 1, 1)).days
    try:
        return int(np.datetime64(str(date), "D").astype(np.int64))
    except ValueError:
        raise ValueError(f"date must be 'YYYY-MM-DD' (UTC date of the first epoch); "
                         f"got {date!r}") from None


def _collect(buf, name, binary, require_checksum):
    """Walk the sentences into epochs (list of dicts) and counters."""
    stats: Counter = Counter()
    epochs: list[dict] = []
    other: Counter = Counter()
    bad_first: list[str] = []
    n_sentences = 0
    line, line_pos = 1, 0
    current = None
    for off, body in _scan(buf, stats):
        if not binary:
            line += buf.count(b"\n", line_pos, off)
            line_pos = off
        n_sentences += 1
        data, ck, ok = _checksum(body)
        address = data.split(",", 1)[0]
        kind = address[2:5] if len(address) >= 5 and not address.startswith("P") else address
        rec = _Record(line, off, binary, address or "empty")
        if ck is None:
            stats["n_no_checksum"] += 1
            if require_checksum:
                continue
        elif not ok:
            stats["n_bad_checksum"] += 1
            if len(bad_first) < 3:
                bad_first.append(rec.where())
            continue
        if kind not in _PARSERS or address.startswith("P"):
            other[address[2:] if len(address) == 5 else address] += 1
            continue
        f = data.split(",")[1:]
        parsed = _PARSERS[kind](name, rec, f)
        if kind in _TIMED:
            tod = _time_of_day(name, rec, f[0])
            key = round(tod * 1000.0)
            if current is None or current["key"] != key:
                current = {"key": key, "tod": tod, "rec": rec}
                epochs.append(current)
        elif current is None:
            stats[f"{kind} before any timed sentence"] += 1
            continue
        if kind in current:
            stats[f"duplicate {kind}"] += 1
            continue
        current[kind] = parsed
    stats["n_sentences"] = n_sentences
    return epochs, stats, other, bad_first


def _assign_days(name, epochs, date_arg) -> np.ndarray:
    """Date (days since 1970) of each epoch: own RMC/ZDA, else carried with roll-over."""
    n = len(epochs)
    own = [next((e[k]["day"] for k in ("RMC", "ZDA") if k in e and e[k].get("day") is not None),
                None) for e in epochs]
    tod = np.array([e["tod"] for e in epochs])
    days = np.full(n, np.nan)
    anchor = next((i for i, d in enumerate(own) if d is not None), None)
    if anchor is None:
        if date_arg is None:
            raise InputError("no date: the file has no RMC or ZDA sentence with a date; pass "
                             "date='YYYY-MM-DD' (the UTC date of the first epoch; --gnss-date on the "
                             "command line)", file=name)
        anchor, own = 0, [date_arg] + own[1:]
    elif date_arg is not None and anchor > 0:
        own = [date_arg] + own[1:]
        anchor = 0
    days[anchor] = own[anchor]
    for i in range(anchor + 1, n):
        if own[i] is not None:
            days[i] = own[i]
        else:
            days[i] = days[i - 1] + (1 if tod[i] < tod[i - 1] - 43200.0 else 0)
    for i in range(anchor - 1, -1, -1):
        days[i] = days[i + 1] - (1 if tod[i] > tod[i + 1] + 43200.0 else 0)
    return days


def _sigma(epochs, gga, uere) -> tuple[np.ndarray | None, Counter]:
    """(n, 3) σ [m] per kept epoch from GST, else HDOP x UERE; None when one has neither."""
    out = np.empty((len(epochs), 3))
    source: Counter = Counter()
    for i, (e, g) in enumerate(zip(epochs, gga)):
        if "sigma" in e.get("GST", {}):
            out[i] = e["GST"]["sigma"]
            source["GST"] += 1
            continue
        hdop = g.get("hdop", math.nan)
        u = uere.get(g["quality"])
        if not (math.isfinite(hdop) and hdop > 0 and u):
            source["none (no GST, no HDOP or no UERE for the quality)"] += 1
            return None, source
        vdop = e.get("GSA", {}).get("vdop", math.nan)
        if not (math.isfinite(vdop) and vdop > 0):
            vdop = VDOP_PER_HDOP * hdop
        out[i] = (hdop * u / math.sqrt(2.0), hdop * u / math.sqrt(2.0), vdop * u)
        source["HDOP x UERE"] += 1
    return out, source


def read_nmea(path: str | os.PathLike, *, time_origin: str = "unix", date=None,
              uere: dict[int, float] | None = None, require_checksum: bool = True,
              allow_truncated: bool = False) -> pd.DataFrame:
    """Read the GGA fixes of an NMEA 0183 log (text or inside a UBX stream).

    Parameters
    ----------
    path
        NMEA text log, or a binary u-blox UBX log with NMEA output interleaved.
    time_origin
        ``"unix"`` (default), ``"gps"`` or ``"week"``: origin of ``t`` on the
        GPS time scale (:mod:`strapdown.io.timescale`).
    date
        UTC date of the first epoch (``"YYYY-MM-DD"``, :class:`datetime.date`)
        for a log without ``RMC``/``ZDA`` dates; epochs before the first
        dated sentence take it too. Ignored where the log has dates.
    uere
        Assumed 1-σ range error [m] per GGA quality for the HDOP σ model
        (default :data:`DEFAULT_UERE`); module notes, *Accuracy*.
    require_checksum
        Skip (and count) sentences without ``*hh`` (default); ``False`` reads them.
    allow_truncated
        Drop a sentence or UBX frame cut off by the end of the file instead of
        raising.

    Returns
    -------
    pandas.DataFrame
        Index ``t`` [s, GPS scale]; ``lat, lon`` [deg], ``alt`` [m,
        ellipsoidal]; ``sigma_n, sigma_e, sigma_d`` [m] (module notes); extra
        columns ``alt_msl, geoid_sep`` [m], ``quality``, ``num_sv``, ``hdop``,
        ``ground_speed`` [m/s], ``course`` [deg] (NaN where absent),
        ``sigma_from_gst`` (bool). ``attrs``: ``source``, ``time_origin``,
        ``gps_week``, ``t0_unix``, ``leap_seconds``, ``binary``,
        ``n_sentences``, ``n_epochs``, ``n_bad_checksum``,
        ``bad_checksum_first``, ``n_no_checksum``, ``n_ubx``, ``n_bad_ubx``, ``n_other``
        (dict type -> count), ``dropped`` (dict reason -> count),
        ``sigma_source``, ``uere``, ``height``, ``date_source``.

    Raises
    ------
    InputError
        One line naming the file, the record (line or byte offset) and the
        field (module notes, *Reading*).
    ValueError
        Bad ``time_origin`` or ``date`` argument.
    """
    if time_origin not in TIME_ORIGINS:
        raise ValueError(f"time_origin must be one of {', '.join(TIME_ORIGINS)}; "
                         f"got {time_origin!r}")
    date_arg = _date_argument(date)
    uere = dict(DEFAULT_UERE if uere is None else uere)
    name = os.fspath(path)
    buf = read_bytes(path, "NMEA or UBX file")
    if not buf:
        raise InputError("empty file; expected NMEA 0183 sentences ($..*hh)", file=name)
    binary = b"\xb5\x62" in buf or b"\x00" in buf[:65536] or bool(
        re.search(rb"[\x00-\x08\x0e-\x1f\x80-\xff]", buf[:65536]))
    epochs, stats, other, bad_first = _collect(buf, name, binary,
                                               require_checksum)
    if "truncated" in stats and not allow_truncated:
        off = stats["truncated"]
        where = f"byte offset {off}" if binary else f"line {buf.count(_NL, 0, off) + 1}"
        raise InputError(f"truncated file: the sentence at {where} is cut off by the end of "
                         "the file (no '*hh' checksum); pass allow_truncated=True to drop it",
                         file=name)
    if "truncated_ubx" in stats and not allow_truncated:
        raise InputError(f"truncated file: the UBX frame at byte offset "
                         f"{stats['truncated_ubx']} is cut off by the end of the file; pass "
                         "allow_truncated=True to drop it", file=name)
    if stats["n_sentences"] == 0:
        what = ("a UBX stream without NMEA sentences" if stats["n_ubx"] else
                "binary data" if binary else "text without NMEA sentences")
        raise InputError(f"no NMEA sentence ('$..*hh') found: {what}; expected an NMEA 0183 "
                         "log (or a UBX log with NMEA output)", file=name)
    dropped: Counter = Counter()
    kept, gga, kept_idx = [], [], []
    for i, e in enumerate(epochs):
        g = e.get("GGA")
        if g is None:
            dropped["no GGA"] += 1
        elif g["quality"] == 0:
            dropped["quality 0"] += 1
        elif g.get("no_position"):
            dropped["GGA without position"] += 1
        else:
            kept.append(e)
            gga.append(g)
            kept_idx.append(i)
    if not kept:
        reasons = ", ".join(f"{k} x{v}" for k, v in dropped.items()) or "none"
        hint = (f"; {stats['n_no_checksum']} sentences without checksum were skipped "
                "(require_checksum=False reads them)" if stats["n_no_checksum"] else "")
        raise InputError(f"no GGA fix among {stats['n_sentences']} sentences (dropped epochs: "
                         f"{reasons}; bad checksums: {stats['n_bad_checksum']}){hint}",
                         file=name, column="GGA")
    days = _assign_days(name, epochs, date_arg)[kept_idx]   # dated over all epochs
    tod = np.array([e["tod"] for e in kept])
    whole_utc = days * 86400.0 + np.floor(tod)
    t_gps_whole = np.asarray(utc_to_gps(whole_utc))
    frac = tod - np.floor(tod)
    t_unix = t_gps_whole + frac
    dt = np.diff(t_unix)
    if np.any(dt <= 0):
        k = int(np.argmax(dt <= 0)) + 1
        rec, prev = kept[k]["rec"], kept[k - 1]["rec"]
        what = "duplicated" if dt[k - 1] == 0 else "decreasing"
        raise _error(name, rec, f"{what} epoch time (after the epoch at {prev.where()}); "
                     "epochs must strictly increase", "time")
    week0, _ = week_sow(float(t_unix[0]))
    if time_origin == "unix":
        t = t_unix
    else:
        off = float(convert_origin(0.0, "unix", time_origin, gps_week=week0))
        t = (t_gps_whole + off) + frac
    sigma, sigma_source = _sigma(kept, gga, uere)
    col = {c: np.array([g.get(c, math.nan) for g in gga], dtype=np.float64)
           for c in ("lat", "lon", "alt_msl", "geoid_sep", "num_sv", "hdop")}
    no_sep = ~np.isfinite(col["geoid_sep"])
    alt = col["alt_msl"] + np.where(no_sep, 0.0, col["geoid_sep"])
    motion = [e.get("RMC") or e.get("VTG") or {} for e in kept]
    frame = {"lat": col["lat"], "lon": col["lon"], "alt": alt}
    if sigma is not None:
        frame.update(sigma_n=sigma[:, 0], sigma_e=sigma[:, 1], sigma_d=sigma[:, 2])
    frame.update(
        alt_msl=col["alt_msl"], geoid_sep=col["geoid_sep"],
        quality=np.array([g["quality"] for g in gga], dtype=np.int64),
        num_sv=col["num_sv"], hdop=col["hdop"],
        ground_speed=np.array([m.get("ground_speed", math.nan) for m in motion]),
        course=np.array([m.get("course", math.nan) for m in motion]),
        sigma_from_gst=np.array(["sigma" in e.get("GST", {}) for e in kept]))
    df = pd.DataFrame(frame, index=pd.Index(t, name="t"))
    if np.all(np.isfinite(df["num_sv"])):
        df["num_sv"] = df["num_sv"].astype(np.int64)
    n_dated = sum(1 for e in kept if any(e.get(k, {}).get("day") is not None
                                         for k in ("RMC", "ZDA")))
    df.attrs.update(
        source=name, time_origin=time_origin, gps_week=int(week0),
        t0_unix=float(t_unix[0]), leap_seconds=float(t_gps_whole[0] - whole_utc[0]),
        binary=binary, n_sentences=int(stats["n_sentences"]), n_epochs=len(epochs),
        n_bad_checksum=int(stats["n_bad_checksum"]), bad_checksum_first=bad_first,
        n_no_checksum=int(stats["n_no_checksum"]), n_bad_ubx=int(stats["n_bad_ubx"]),
        n_ubx=int(stats["n_ubx"]),
        n_truncated=int(stats["n_truncated"]), n_other=dict(other),
        dropped=dict(dropped), sigma_source=dict(sigma_source),
        uere=uere if sigma_source.get("HDOP x UERE") else None,
        height=("ellipsoidal (alt_msl + geoid_sep)" if not no_sep.any() else
                f"MSL where GGA has no geoid separation ({int(no_sep.sum())} epochs)"),
        date_source=(f"RMC/ZDA on {n_dated} of {len(kept)} epochs"
                     + (", date= argument" if date_arg is not None else "")),
        duplicates={k: int(v) for k, v in stats.items() if k.startswith("duplicate")})
    return df
