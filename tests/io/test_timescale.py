"""GNSS time scales: leap seconds (IERS Bulletin C), GPS week / seconds of week, origins."""
from __future__ import annotations

import calendar

import numpy as np
import pytest

from strapdown.io import rtklib_pos
from strapdown.io.timescale import (
    GPS_EPOCH_UNIX,
    LEAP_SECONDS,
    TIME_ORIGINS,
    WEEK_SECONDS,
    convert_origin,
    from_week_sow,
    gps_minus_utc,
    gps_to_utc,
    utc_to_gps,
    week_sow,
)


def utc(y, mo, d, h=0, mi=0, s=0.0):
    """POSIX seconds of a UTC date/time (calendar.timegm: independent of the module)."""
    return calendar.timegm((y, mo, d, h, mi, 0, 0, 0, 0)) + s


def test_constants_and_old_names():
    assert GPS_EPOCH_UNIX == utc(1980, 1, 6) and WEEK_SECONDS == 7 * 86400
    assert TIME_ORIGINS == ("unix", "gps", "week")
    # the old home of the constants still exports the same objects
    assert rtklib_pos.GPS_EPOCH_UNIX == GPS_EPOCH_UNIX
    assert rtklib_pos.WEEK_SECONDS == WEEK_SECONDS and rtklib_pos.TIME_ORIGINS == TIME_ORIGINS
    assert len(LEAP_SECONDS) == 18 and LEAP_SECONDS[0] == ("1981-07-01", 1)
    assert LEAP_SECONDS[-1] == ("2017-01-01", 18)


@pytest.mark.parametrize("when, expected", [
    (utc(1980, 1, 6), 0), (utc(1981, 6, 30, 23, 59, 59.9), 0), (utc(1981, 7, 1), 1),
    (utc(1999, 1, 1), 13), (utc(2005, 12, 31, 23, 59, 59), 13), (utc(2006, 1, 1), 14),
    (utc(2015, 7, 1), 17), (utc(2016, 7, 1), 17), (utc(2016, 12, 31, 23, 59, 59), 17),
    (utc(2017, 1, 1), 18), (utc(2025, 8, 28, 17, 30, 21.75), 18),
])
def test_published_leap_seconds(when, expected):
    # published TAI - UTC (IERS Bulletin C) minus 19 s
    assert gps_minus_utc(when) == expected
    assert isinstance(gps_minus_utc(when), float)


def test_leap_seconds_array_and_before_epoch():
    t = np.array([utc(2016, 7, 1), utc(2017, 1, 1), utc(1990, 1, 1)])
    assert list(gps_minus_utc(t)) == [17, 18, 6]
    with pytest.raises(ValueError, match="before the GPS epoch"):
        gps_minus_utc(utc(1980, 1, 5, 23, 59, 59))
    with pytest.raises(ValueError, match="before the GPS epoch"):
        gps_to_utc(GPS_EPOCH_UNIX - 1.0)


def test_utc_gps_round_trip_across_2017_step():
    # the walk data set: NMEA says 17:30:21.75 UTC where the .pos file says 17:30:39.75 GPST
    assert utc_to_gps(utc(2025, 8, 28, 17, 30, 21.75)) == utc(2025, 8, 28, 17, 30, 39.75)
    t = utc(2016, 12, 31, 23, 59, 50) + np.arange(0.0, 30.0, 0.5)
    g = utc_to_gps(t)
    assert np.array_equal(gps_to_utc(g), t)
    # GPS time runs on through the leap second: one more GPS second than UTC seconds
    assert g[-1] - g[0] == pytest.approx(t[-1] - t[0] + 1.0)
    assert gps_to_utc(utc(2017, 1, 1, 0, 0, 18.0)) == utc(2017, 1, 1)


def test_week_sow():
    # 2025-08-28 17:30:39.749 GPST (the walk's first .pos epoch): week 2381, Thursday
    t = utc(2025, 8, 28, 17, 30, 39.749)
    week, sow = week_sow(t)
    assert (week, sow) == (2381, pytest.approx(4 * 86400 + 17 * 3600 + 30 * 60 + 39.749,
                                                abs=1e-6))
    assert isinstance(week, int)
    assert week_sow(GPS_EPOCH_UNIX) == (0, 0.0)
    assert week_sow(GPS_EPOCH_UNIX + WEEK_SECONDS - 0.5) == (0, WEEK_SECONDS - 0.5)
    tt = t + np.linspace(-1e6, 1e6, 41)
    w, s = week_sow(tt)
    assert w.dtype == np.int64 and np.all((s >= 0) & (s < WEEK_SECONDS))
    assert np.allclose(from_week_sow(w, s), tt, rtol=0, atol=1e-6)
    assert from_week_sow(2381, 408639.749) == pytest.approx(t, abs=1e-6)


def test_convert_origin():
    t = utc(2025, 8, 28, 17, 30, 39.75)
    assert convert_origin(t, "unix", "gps") == t - 315964800.0
    assert convert_origin(t, "unix", "week", gps_week=2381) == pytest.approx(408639.75,
                                                                             abs=1e-6)
    # "week" continues past 604800 s into the next week, and gps <-> week keeps all digits
    assert convert_origin(2382 * 604800.0 + 10.125, "gps", "week", gps_week=2381) == \
        604810.125
    a = np.array([1.0, 2.0])
    assert np.array_equal(convert_origin(a, "week", "week", gps_week=5), a)
    assert convert_origin(408639.75, "week", "unix", gps_week=2381) == pytest.approx(t, abs=1e-6)
    with pytest.raises(ValueError, match="gps_week"):
        convert_origin(t, "unix", "week")
    with pytest.raises(ValueError, match="gps_week"):
        convert_origin(1.0, "week", "gps")
    with pytest.raises(ValueError, match="one of unix, gps, week"):
        convert_origin(t, "utc", "gps")
