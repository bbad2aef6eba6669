"""NMEA 0183 reader: sentences rendered by pynmeagps / pynmea2, hand-computed values, the walk."""
from __future__ import annotations

import calendar
import math
from pathlib import Path

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.nmea import DEFAULT_UERE, read_nmea

pynmeagps = pytest.importorskip("pynmeagps", reason="pynmeagps not installed (comes with pyubx2)")
pynmea2 = pytest.importorskip("pynmea2", reason="pynmea2 not installed")

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT.parent / "shared" / "data" / "rtklib-walk"
G = pynmeagps.GET


def gga(time, lat=40.1, lon=-105.2, q=4, hdop=0.62, alt=1601.435, sep=-21.387, talker="GN"):
    return pynmeagps.NMEAMessage(talker, "GGA", G, time=time, lat=lat, NS="N" if lat >= 0 else "S",
                                 lon=lon, EW="E" if lon >= 0 else "W", quality=q, numSV=12,
                                 HDOP=hdop, alt=alt, altUnit="M", sep=sep,
                                 sepUnit="M").serialize()


def rmc(time, date="2025-08-28", spd=1.944, cog=90.0):
    return pynmeagps.NMEAMessage("GN", "RMC", G, time=time, status="A", lat=40.1, NS="N",
                                 lon=-105.2, EW="W", spd=spd, cog=cog, date=date,
                                 posMode="R").serialize()


def gst(time, lat=0.011, lon=0.009, alt=0.021):
    return pynmeagps.NMEAMessage("GP", "GST", G, time=time, rangeRms=0.02, stdMajor=0.012,
                                 stdMinor=0.008, orient=30.0, stdLat=lat, stdLong=lon,
                                 stdAlt=alt).serialize()


def utc(y, mo, d, h=0, mi=0, s=0.0):
    return calendar.timegm((y, mo, d, h, mi, 0, 0, 0, 0)) + s


def write(tmp_path, data: bytes, name="log.nmea"):
    p = tmp_path / name
    p.write_bytes(data)
    return p


def test_midnight_rollover_gst_and_leap_seconds(tmp_path):
    # RMC only on the first epoch: the two epochs after 00:00 must move to the next day
    data = (rmc("23:59:59.50") + gga("23:59:59.50") + gst("23:59:59.50")
            + gga("00:00:00.00") + gst("00:00:00.00") + gga("00:00:00.50", q=5))
    df = read_nmea(write(tmp_path, data))
    t0 = utc(2025, 8, 28, 23, 59, 59.5) + 18.0                   # UTC -> GPS: 18 s since 2017
    assert np.allclose(df.index, [t0, t0 + 0.5, t0 + 1.0], rtol=0, atol=1e-6)
    assert df.attrs["leap_seconds"] == 18.0 and df.attrs["gps_week"] == 2381
    # GST used where present, HDOP x UERE otherwise (q 5: RTK float)
    assert list(df["sigma_from_gst"]) == [True, True, False]
    assert (df["sigma_n"].iloc[0], df["sigma_e"].iloc[0], df["sigma_d"].iloc[0]) == \
        (0.011, 0.009, 0.021)
    u = DEFAULT_UERE[5]
    assert df["sigma_n"].iloc[2] == pytest.approx(0.62 * u / math.sqrt(2))
    assert df["sigma_d"].iloc[2] == pytest.approx(1.5 * 0.62 * u)
    assert df.attrs["sigma_source"] == {"GST": 2, "HDOP x UERE": 1}
    # 40.1 N, 105.2 W; ellipsoidal height = MSL + geoid separation
    assert df["lat"].iloc[0] == pytest.approx(40.1, abs=1e-12)
    assert df["lon"].iloc[0] == pytest.approx(-105.2, abs=1e-12)
    assert df["alt"].iloc[0] == pytest.approx(1601.435 - 21.387, abs=1e-9)
    assert df["alt_msl"].iloc[0] == 1601.435 and list(df["quality"]) == [4, 4, 5]
    assert df["ground_speed"].iloc[0] == pytest.approx(1.944 * 1852 / 3600)
    assert df["course"].iloc[0] == 90.0 and np.isnan(df["ground_speed"].iloc[1])
    assert "VN" not in df and "sigma_vn" not in df
    wk = read_nmea(write(tmp_path, data), time_origin="week")
    assert wk.index[0] == pytest.approx(4 * 86400 + 86399.5 + 18.0, abs=1e-9)


def test_date_argument_and_missing_date(tmp_path):
    data = gga("12:00:00.00") + gga("12:00:01.00")
    p = write(tmp_path, data, "gga_only.nmea")
    with pytest.raises(InputError) as e:
        read_nmea(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}: no date") and "date='YYYY-MM-DD'" in msg and "\n" not in msg
    df = read_nmea(p, date="2016-07-01")
    assert df.index[0] == utc(2016, 7, 1, 12) + 17.0           # 17 s in mid 2016
    assert "date= argument" in df.attrs["date_source"]


def test_bad_checksum_counted_and_talkers(tmp_path):
    good = gga("12:00:01.00", talker="GP")
    bad = bytearray(gga("12:00:02.00", talker="GL"))
    bad[20] = ord("9") if bad[20] != ord("9") else ord("8")     # corrupt a digit, keep '*hh'
    other = pynmea2.GGA("BD", "GGA", ("120003.00", "4006.0000000", "S", "10512.0000000", "E",
                                      "1", "08", "1.2", "10.0", "M", "5.0", "M", "", ""))
    data = (rmc("12:00:01.00") + good + bytes(bad) + (other.render() + "\r\n").encode()
            + b"$GPTXT,01,01,02,hello*" + b"00\r\n")
    df = read_nmea(write(tmp_path, data))
    assert df.attrs["n_bad_checksum"] == 2 and df.attrs["bad_checksum_first"] == ["line 3",
                                                                                 "line 5"]
    assert len(df) == 2 and list(df["quality"]) == [4, 1]
    # BeiDou talker, southern / eastern hemisphere, HDOP x UERE (autonomous: 5 m)
    assert df["lat"].iloc[1] == pytest.approx(-40.1) and df["lon"].iloc[1] == \
        pytest.approx(105.2)
    assert df["alt"].iloc[1] == pytest.approx(15.0)
    assert df["sigma_e"].iloc[1] == pytest.approx(1.2 * 5.0 / math.sqrt(2))


def test_quality_zero_dropped(tmp_path):
    data = (rmc("12:00:00.00") + gga("12:00:00.00") + b"$GNGGA,120001.00,,,,,0,00,99.99,,,,,,*"
            + b"%02X\r\n" % _xor(b"GNGGA,120001.00,,,,,0,00,99.99,,,,,,") + gga("12:00:02.00"))
    df = read_nmea(write(tmp_path, data))
    assert len(df) == 2 and df.attrs["dropped"] == {"quality 0": 1}


def _xor(body: bytes) -> int:
    x = 0
    for b in body:
        x ^= b
    return x


def test_truncated_file(tmp_path):
    data = rmc("12:00:00.00") + gga("12:00:00.00") + gga("12:00:01.00")[:30]
    p = write(tmp_path, data, "cut.nmea")
    with pytest.raises(InputError) as e:
        read_nmea(p)
    msg = str(e.value)
    assert msg.startswith(f"{p}: truncated file") and "line 3" in msg and "\n" not in msg
    df = read_nmea(p, allow_truncated=True)
    assert len(df) == 1 and df.attrs["n_truncated"] == 1


def test_field_errors_name_line_and_field(tmp_path):
    body = b"GNGGA,120001.00,40x6.00,N,10512.00,W,1,08,1.2,10.0,M,5.0,M,,"
    data = rmc("12:00:00.00") + gga("12:00:00.00") + b"$" + body + b"*%02X\r\n" % _xor(body)
    with pytest.raises(InputError, match=r"log\.nmea, line 3, column 'lat': GNGGA sentence: "
                                         r"bad lat '40x6\.00'"):
        read_nmea(write(tmp_path, data))
    body = b"GNGGA,120001.00,4006.00,N"
    data = rmc("12:00:00.00") + b"$" + body + b"*%02X\r\n" % _xor(body)
    with pytest.raises(InputError, match=r"line 2, column 'lon': GNGGA sentence: 3 fields, "
                                         r"expected at least 6"):
        read_nmea(write(tmp_path, data))
    data = rmc("12:00:00.00") + gga("12:00:01.00") + gga("12:00:00.50")
    with pytest.raises(InputError, match=r"line 3, column 'time': .*decreasing epoch time"):
        read_nmea(write(tmp_path, data))


def test_structurally_broken_files(tmp_path):
    with pytest.raises(InputError, match=r"x\.bin: no NMEA sentence .* binary data"):
        read_nmea(write(tmp_path, bytes(range(256)) * 4, "x.bin"))
    with pytest.raises(InputError, match="text without NMEA sentences"):
        read_nmea(write(tmp_path, b"hello\nworld\n", "t.txt"))
    with pytest.raises(InputError, match="empty file"):
        read_nmea(write(tmp_path, b"", "e.nmea"))
    with pytest.raises(InputError, match="file not found"):
        read_nmea(tmp_path / "none.nmea")
    with pytest.raises(InputError, match="no GGA fix"):
        read_nmea(write(tmp_path, rmc("12:00:00.00"), "r.nmea"))


def test_nmea_inside_ubx_skips_binary_frames(tmp_path):
    pyubx2 = pytest.importorskip("pyubx2")
    # an ESF-RAW payload that *contains* a well-formed GGA sentence: it must not be read
    fake = gga("12:00:05.00", lat=10.0)
    frame = pyubx2.UBXMessage("ESF", "ESF-RAW", pyubx2.GET,
                              payload=b"\0" * 4 + fake + b"\0" * ((-len(fake)) % 8)).serialize()
    data = frame + rmc("12:00:00.00") + gga("12:00:00.00") + frame + gga("12:00:01.00")
    df = read_nmea(write(tmp_path, data, "s.ubx"))
    assert len(df) == 2 and df.attrs["binary"] and np.allclose(df["lat"], 40.1)
    bad = bytearray(data)
    bad[len(frame) + 30] ^= 0x01                               # corrupt the RMC sentence
    p = write(tmp_path, bytes(bad), "s.ubx")
    with pytest.raises(InputError, match=r"s\.ubx: no date"):
        read_nmea(p)
    df = read_nmea(p, date="2025-08-28")
    assert df.attrs["n_bad_checksum"] == 1 and len(df) == 2
    assert df.attrs["bad_checksum_first"] == [f"byte offset {len(frame)}"]
    with pytest.raises(InputError, match=r"truncated file: the UBX frame at byte offset \d+"):
        read_nmea(write(tmp_path, data + frame[:10], "s.ubx"))


@pytest.mark.skipif(not (WALK / "gnss_1730.ubx").is_file(),
                    reason=f"rtklib-walk data set not found at {WALK}")
def test_walk_ubx_nmea():
    df = read_nmea(WALK / "gnss_1730.ubx")
    assert len(df) == 536 and df.attrs["binary"] and df.attrs["n_bad_checksum"] == 0
    assert df.attrs["n_other"] == {"GLL": 536, "TXT": 402}
    assert df["quality"].value_counts().to_dict() == {4: 349, 5: 187}
    # first GGA 17:30:21.75 UTC on 28/08/25 = 17:30:39.75 GPST
    assert df.index[0] == pytest.approx(utc(2025, 8, 28, 17, 30, 39.75), abs=1e-6)
    assert np.allclose(np.diff(df.index), 0.25)
    assert np.allclose(df["geoid_sep"], -21.387)
    assert df.attrs["sigma_source"] == {"HDOP x UERE": 536}
