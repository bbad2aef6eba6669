"""GNSS time scales: GPS time, UTC with leap seconds, GPS week / seconds of week.

Time scales
-----------
*GPS time* (GPST) is a continuous atomic scale that coincided with UTC at the
GPS epoch 1980-01-06 00:00:00 and has no leap seconds; *UTC* inserts a leap
second now and then, so that

.. math:: \\mathrm{GPST} - \\mathrm{UTC} = (\\mathrm{TAI} - \\mathrm{UTC}) - 19\\,\\mathrm{s}

grows by one at each step of :data:`LEAP_SECONDS` (18 s since 2017-01-01).

Unix-origin seconds
-------------------
Times here are float seconds. "Unix on the UTC scale" (``t_unix_utc``) is the
POSIX time of a UTC date and time: seconds since 1970-01-01 00:00:00 with
every day 86400 s long (a leap second has no number of its own). "Unix on the
GPS scale" (``t_unix_gps``) is RTKLIB's convention (``gtime_t`` and its
time-tag files, see :mod:`strapdown.io.rtklib_pos`): the date and time of a GPS
time read as if it were UTC, i.e. seconds since 1970-01-01 counted without
leap seconds, so that

.. math:: t_{unix,gps} = t_{unix,utc} + (\\mathrm{GPST} - \\mathrm{UTC}),\\qquad
          t_{unix,gps} = 315964800 + 604800\\,w + s

with ``w`` the GPS week and ``s`` the seconds of week.

Origins (``time_origin`` of the readers, :data:`TIME_ORIGINS`), all on the GPS
scale: ``"unix"`` seconds since 1970-01-01 (above), ``"gps"`` seconds since
the GPS epoch, ``"week"`` seconds of a given GPS week ``gps_week`` (a time in
the next week continues past 604800 s, one in the previous week is negative).
:func:`convert_origin` moves between them.

Leap seconds
------------
:data:`LEAP_SECONDS` is the history of TAI - UTC from IERS Bulletin C
(IERS Earth Orientation Centre, Paris Observatory, ``Leap_Second.dat``,
https://hpiers.obspm.fr/iers/bul/bulc/Leap_Second.dat) since the GPS epoch,
minus 19 s. A new leap second would be announced in a Bulletin C about six
months ahead; until this table is extended, times after the last step use
18 s (no leap second was introduced from 2017-01-01 up to this writing).
The leap second itself (23:59:60) cannot be written as a POSIX time; a GPS
time inside it converts to the first second of the next day's UTC minus one
(:func:`gps_to_utc` is the left inverse of :func:`utc_to_gps` elsewhere).
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "GPS_EPOCH_UNIX",
    "LEAP_SECONDS",
    "TIME_ORIGINS",
    "WEEK_SECONDS",
    "convert_origin",
    "from_week_sow",
    "gps_minus_utc",
    "gps_to_utc",
    "time_scale_comment",
    "time_scale_from_comments",
    "utc_to_gps",
    "week_sow",
]

#: Accepted values of ``time_origin``.
TIME_ORIGINS = ("unix", "gps", "week")
#: 1980-01-06 00:00:00 in seconds since 1970-01-01 (no leap seconds: GPS scale).
GPS_EPOCH_UNIX = 315964800.0
#: Seconds per GPS week.
WEEK_SECONDS = 604800.0

#: Steps of GPS - UTC: (UTC date from which it holds, GPS - UTC [s]); IERS Bulletin C
#: history of TAI - UTC minus 19 s (module notes). 0 s from the GPS epoch 1980-01-06.
LEAP_SECONDS: tuple[tuple[str, int], ...] = (
    ("1981-07-01", 1), ("1982-07-01", 2), ("1983-07-01", 3), ("1985-07-01", 4),
    ("1988-01-01", 5), ("1990-01-01", 6), ("1991-01-01", 7), ("1992-07-01", 8),
    ("1993-07-01", 9), ("1994-07-01", 10), ("1996-01-01", 11), ("1997-07-01", 12),
    ("1999-01-01", 13), ("2006-01-01", 14), ("2009-01-01", 15), ("2012-07-01", 16),
    ("2015-07-01", 17), ("2017-01-01", 18),
)

# unix UTC seconds of each step and the value from then on
_STEP_UTC = np.array([np.datetime64(d, "s").astype(np.int64) for d, _ in LEAP_SECONDS],
                     dtype=np.float64)
_STEP_VALUE = np.array([n for _, n in LEAP_SECONDS], dtype=np.float64)
# the same instants on the GPS scale (unix origin)
_STEP_GPS = _STEP_UTC + _STEP_VALUE


def _out(x: np.ndarray, scalar: bool):
    return float(x) if scalar else x


def _check_after_epoch(t: np.ndarray, what: str) -> None:
    early = t < GPS_EPOCH_UNIX
    if np.any(early):
        first = float(t[early].reshape(-1)[0])
        raise ValueError(f"{what} {first!r} s is before the GPS epoch 1980-01-06 00:00:00 "
                         f"(= {GPS_EPOCH_UNIX:.0f} s); GPS - UTC is not defined there")


def gps_minus_utc(t_unix_utc: ArrayLike) -> float | np.ndarray:
    """GPS - UTC [s] at a UTC time (leap seconds since the GPS epoch).

    Parameters
    ----------
    t_unix_utc
        POSIX time(s) of the UTC instant(s) [s] (scalar or array).

    Returns
    -------
    float or numpy.ndarray
        0 from 1980-01-06, then +1 at each date of :data:`LEAP_SECONDS`
        (18 s from 2017-01-01).

    Raises
    ------
    ValueError
        A time before 1980-01-06 00:00:00 UTC.

    References
    ----------
    IERS Bulletin C, history of TAI - UTC (``Leap_Second.dat``); GPS - UTC =
    TAI - UTC - 19 s.
    """
    t = np.asarray(t_unix_utc, dtype=np.float64)
    _check_after_epoch(t, "UTC time")
    n = np.searchsorted(_STEP_UTC, t, side="right")
    value = np.where(n > 0, _STEP_VALUE[np.maximum(n - 1, 0)], 0.0)
    return _out(value, t.ndim == 0)


def utc_to_gps(t_unix_utc: ArrayLike) -> float | np.ndarray:
    """UTC POSIX time -> unix-origin seconds on the GPS scale.

    ``t_gps = t_utc + (GPS - UTC)(t_utc)`` (module notes).

    Parameters
    ----------
    t_unix_utc
        POSIX time(s) [s] of UTC instants, not before 1980-01-06.

    Returns
    -------
    float or numpy.ndarray
        Seconds since 1970-01-01 on the GPS scale [s].
    """
    t = np.asarray(t_unix_utc, dtype=np.float64)
    return _out(t + np.asarray(gps_minus_utc(t)), t.ndim == 0)


def gps_to_utc(t_unix_gps: ArrayLike) -> float | np.ndarray:
    """Unix-origin GPS-scale seconds -> UTC POSIX time.

    ``t_utc = t_gps - n`` with ``n`` the number of steps whose GPS-scale
    instant ``t_step,utc + (GPS - UTC)_after`` is at or before ``t_gps``.

    Parameters
    ----------
    t_unix_gps
        Seconds since 1970-01-01 on the GPS scale [s], not before the GPS epoch.

    Returns
    -------
    float or numpy.ndarray
        POSIX time(s) of the same instants on the UTC scale [s].

    Raises
    ------
    ValueError
        A time before the GPS epoch.
    """
    t = np.asarray(t_unix_gps, dtype=np.float64)
    _check_after_epoch(t, "GPS time")
    n = np.searchsorted(_STEP_GPS, t, side="right")
    value = np.where(n > 0, _STEP_VALUE[np.maximum(n - 1, 0)], 0.0)
    return _out(t - value, t.ndim == 0)


def week_sow(t_unix_gps: ArrayLike) -> tuple[int, float] | tuple[np.ndarray, np.ndarray]:
    """GPS week and seconds of week of unix-origin GPS-scale seconds.

    ``w = floor((t - 315964800) / 604800)``, ``s = t - 315964800 - 604800 w``.

    Parameters
    ----------
    t_unix_gps
        Seconds since 1970-01-01 on the GPS scale [s] (scalar or array).

    Returns
    -------
    (week, sow)
        ``int`` and ``float`` for a scalar, ``int64`` and ``float64`` arrays
        otherwise; ``0 <= sow < 604800``. The week is the full week number
        (no 1024-week roll-over).
    """
    t = np.asarray(t_unix_gps, dtype=np.float64)
    since = t - GPS_EPOCH_UNIX
    week = np.floor(since / WEEK_SECONDS)
    sow = since - week * WEEK_SECONDS
    if t.ndim == 0:
        return int(week), float(sow)
    return week.astype(np.int64), sow


def from_week_sow(week: ArrayLike, sow: ArrayLike) -> float | np.ndarray:
    """Unix-origin GPS-scale seconds of a GPS week and seconds of week.

    ``t = 315964800 + 604800 week + sow`` [s].

    Parameters
    ----------
    week
        Full GPS week number(s).
    sow
        Seconds of week [s] (values outside [0, 604800) are accepted and
        continue into the neighbouring weeks).

    Returns
    -------
    float or numpy.ndarray
    """
    w = np.asarray(week, dtype=np.float64)
    s = np.asarray(sow, dtype=np.float64)
    out = (GPS_EPOCH_UNIX + w * WEEK_SECONDS) + s
    return _out(out, out.ndim == 0)


def _origin_offset(origin: str, gps_week: int | None, role: str) -> float:
    """Seconds since 1970-01-01 (GPS scale) of the zero of ``origin``."""
    if origin == "unix":
        return 0.0
    if origin == "gps":
        return GPS_EPOCH_UNIX
    if origin == "week":
        if gps_week is None:
            raise ValueError(f"converting {role} time origin 'week' needs gps_week (the GPS "
                             "week that the seconds of week count from)")
        if int(gps_week) != gps_week or gps_week < 0:
            raise ValueError(f"gps_week must be a non-negative integer; got {gps_week!r}")
        return GPS_EPOCH_UNIX + int(gps_week) * WEEK_SECONDS
    raise ValueError(f"time origin must be one of {', '.join(TIME_ORIGINS)}; got {origin!r}")


def convert_origin(t: ArrayLike, from_origin: str, to_origin: str, *,
                   gps_week: int | None = None) -> float | np.ndarray:
    """Move GPS-scale times between the origins ``"unix"``, ``"gps"`` and ``"week"``.

    ``t_to = t_from + (o_from - o_to)`` where ``o`` is the zero of each origin
    in unix GPS-scale seconds: 0, 315964800 and ``315964800 + 604800 gps_week``
    (the offset is formed first, so ``"gps"`` <-> ``"week"`` keeps all digits).

    Parameters
    ----------
    t
        Times [s] in ``from_origin`` (scalar or array).
    from_origin, to_origin
        ``"unix"``, ``"gps"`` or ``"week"`` (module notes).
    gps_week
        The GPS week of the ``"week"`` origin; required when either origin is
        ``"week"``.

    Returns
    -------
    float or numpy.ndarray
        The same instants in ``to_origin`` [s].

    Raises
    ------
    ValueError
        An unknown origin, or ``"week"`` without ``gps_week`` (naming it).
    """
    off = (_origin_offset(from_origin, gps_week, "from")
           - _origin_offset(to_origin, gps_week, "to"))
    arr = np.asarray(t, dtype=np.float64)
    out = arr + off if off else arr.copy()
    return _out(out, out.ndim == 0)



#: Comment line a CSV writer puts at the top to record its time scale.
_SCALE_COMMENT = "time_origin:"


def time_scale_comment(attrs: dict) -> list[str]:
    """``["time_origin: unix"]`` (with ``, gps_week: N`` for ``"week"``) from a frame's
    ``attrs``; empty when the time scale is unknown. Written as a ``#`` line by the CSV
    writers of :mod:`strapdown.io` and read back by :func:`time_scale_from_comments`."""
    origin = attrs.get("time_origin")
    if origin not in TIME_ORIGINS:
        return []
    week = attrs.get("gps_week")
    text = f"{_SCALE_COMMENT} {origin}"
    if origin == "week" and week is not None:
        text += f", gps_week: {int(week)}"
    return [text]


def time_scale_from_comments(lines: list[str]) -> dict:
    """``{"time_origin": ..., "gps_week": ...}`` from the ``#`` lines of a file (the line
    of :func:`time_scale_comment`); empty when there is none."""
    for line in lines:
        text = line.lstrip("#").strip()
        if not text.startswith(_SCALE_COMMENT):
            continue
        parts = {k.strip(): v.strip() for k, v in (p.split(":", 1) for p in text.split(",")
                                                     if ":" in p)}
        origin = parts.get("time_origin", "")
        if origin in TIME_ORIGINS:
            week = parts.get("gps_week", "")
            return {"time_origin": origin, "gps_week": int(week) if week.isdigit() else None}
    return {}
