"""RTKLIB .pos reader: the walk data set's solution file and synthetic edge cases."""
from __future__ import annotations

import calendar
import math
from pathlib import Path

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.rtklib_pos import DEFAULT_QUALITY, read_rtklib_pos

ROOT = Path(__file__).resolve().parents[2]
POS = ROOT.parent / "shared" / "data" / "rtklib-walk" / "gnss_1730_sf.pos"

HEAD = ("%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   "
        "sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n")
HEAD_V = HEAD.rstrip("\n") + "  vn(m/s)  ve(m/s)  vu(m/s)  sdvn  sdve  sdvu  sdvne  sdveu  sdvun\n"
ROW = "2025/08/28 17:30:{s:06.3f}  40.0966916 -105.1471665 1601.4350 {q} 25 0.0099 0.0099 0.0100 0 0 0 0.0 0.0"
VEL = " 0.100 -0.200 0.300 0.05 0.05 0.05 0 0 0"


def write(tmp_path, text, name="s.pos"):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.skipif(not POS.is_file(), reason=f"rtklib-walk data set not found at {POS.parent}")
def test_walk_pos_file():
    df = read_rtklib_pos(POS)
    assert len(df) == 536
    assert df.attrs["n_by_q"] == {1: 349, 2: 187}
    assert df.attrs["time_system"] == "GPST" and df.attrs["gps_week"] == 2381
    # first epoch 2025/08/28 17:30:39.749 GPST: Unix-origin GPS-scale seconds
    assert df.index[0] == pytest.approx(1756402239.749, abs=1e-6)
    assert np.allclose(np.diff(df.index), 0.25, atol=1e-6)
    assert {"lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "VN", "VE", "VD",
            "sigma_vn", "sigma_ve", "sigma_vd", "Q", "ns"} <= set(df.columns)
    assert df["VD"].iloc[0] == pytest.approx(-0.027)          # vu = +0.027 in the file
    wk = read_rtklib_pos(POS, time_origin="week")
    assert wk.index[0] == pytest.approx(408639.749, abs=1e-9)
    gps = read_rtklib_pos(POS, time_origin="gps")
    assert gps.index[0] == pytest.approx(2381 * 604800 + 408639.749, abs=1e-6)


def test_synthetic_rows_and_velocity(tmp_path):
    text = "% program : RTKPOST\n" + HEAD_V + "".join(
        ROW.format(s=40 + 0.25 * i, q=1 + (i % 2)) + VEL + "\n" for i in range(4))
    df = read_rtklib_pos(write(tmp_path, text), time_origin="week")
    assert len(df) == 4 and list(df["Q"]) == [1, 2, 1, 2]
    assert df["VN"].iloc[0] == 0.1 and df["VE"].iloc[0] == -0.2 and df["VD"].iloc[0] == -0.3
    assert df["sigma_vd"].iloc[0] == 0.05
    assert np.allclose(np.diff(df.index), 0.25)


def test_week_tow_form(tmp_path):
    head = HEAD.replace("GPST                 ", "GPST  ")
    rows = "".join(f"2381 {408640 + i:.3f} 40.0 -105.0 1600.0 5 8 1.0 1.0 2.0 0 0 0 0 0\n"
                   for i in range(3))
    df = read_rtklib_pos(write(tmp_path, head + rows), time_origin="week")
    assert list(df.index) == [408640.0, 408641.0, 408642.0]
    assert "VN" not in df and list(df["Q"]) == [5, 5, 5]


def test_truncated_line(tmp_path):
    rows = ROW.format(s=40, q=1) + "\n" + ROW.format(s=41, q=1)[:60] + "\n"
    with pytest.raises(InputError) as e:
        read_rtklib_pos(write(tmp_path, HEAD + rows))
    msg = str(e.value)
    assert "s.pos, line 3" in msg and "truncated line" in msg and "\n" not in msg


def test_bad_number(tmp_path):
    rows = ROW.format(s=40, q=1) + "\n" + ROW.format(s=41, q=1).replace("1601.4350", "16o1.4") \
        + "\n"
    with pytest.raises(InputError, match=r"s\.pos, line 3, column 'alt': not a number: '16o1\.4'"):
        read_rtklib_pos(write(tmp_path, HEAD + rows))


def test_non_monotonic_time(tmp_path):
    rows = "".join(ROW.format(s=s, q=1) + "\n" for s in (40, 41, 40.5))
    with pytest.raises(InputError, match=r"s\.pos, line 4, column 'time': decreasing time .* "
                                         r"on line 3"):
        read_rtklib_pos(write(tmp_path, HEAD + rows))
    rows = "".join(ROW.format(s=s, q=1) + "\n" for s in (40, 40))
    with pytest.raises(InputError, match="duplicated time"):
        read_rtklib_pos(write(tmp_path, HEAD + rows))


@pytest.mark.parametrize("text, match", [
    ("2025/08/28 17:30:40 40 -105 1600 1 5\n", "data before the column header"),
    ("% just a comment\n", "no column header"),
    (HEAD.replace("GPST", "UTC "), "no solution epochs after the header"),
    ("%  GPST x-ecef(m) y-ecef(m) z-ecef(m) Q ns\n", "no solution epochs after the header"),
    ("%  GPST e-baseline(m) n-baseline(m) u-baseline(m) Q ns\n", "baseline .* not read"),
    (HEAD.replace("GPST", "UTC ") + "2381 408640.000 40.0 -105.0 1600.0 5 8 1 1 2 0 0 0 0 0\n",
     "'week tow' times with time system UTC"),
    (HEAD.replace("GPST", "UTC ") + ROW.format(s=40, q=1).replace("2025/08/28", "1979/08/28")
     + "\n", r"line 2, column 'time': UTC time .* before the GPS epoch"),
    (HEAD + ROW.format(s=40, q=7) + "\n", "quality flag Q = 7; expected an integer 1..6"),
    (HEAD + ROW.format(s=40, q=1).replace("2025/08/28", "2025/13/28") + "\n", "bad date"),
    (HEAD + ROW.format(s=40, q=1).replace("17:30:", "17-30:") + "\n", "bad time"),
])
def test_errors(tmp_path, text, match):
    with pytest.raises(InputError, match=match):
        read_rtklib_pos(write(tmp_path, text))


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_rtklib_pos(tmp_path / "none.pos")


def test_binary_file_named(tmp_path):
    with pytest.raises(InputError, match=r"s\.pos: binary file"):
        read_rtklib_pos(write(tmp_path, "\x00\x01\x02" * 10))


# --- UTC / JST time systems ------------------------------------------------------------------

def _utc(y, mo, d, h, mi, s):
    return calendar.timegm((y, mo, d, h, mi, 0, 0, 0, 0)) + s


@pytest.mark.parametrize("system, date, clock, leap", [
    ("UTC", "2025/08/28", "17:30:21.750", 18.0),
    ("JST", "2025/08/29", "02:30:21.750", 18.0),                # JST = UTC + 9 h
])
def test_utc_and_jst(tmp_path, system, date, clock, leap):
    row = ROW.format(s=40, q=1).replace("2025/08/28 17:30:40.000", f"{date} {clock}")
    df = read_rtklib_pos(write(tmp_path, HEAD.replace("GPST", system.ljust(4)) + row + "\n"))
    # the walk's first NAV-PVT epoch: 17:30:21.75 UTC = 17:30:39.75 GPST
    assert df.index[0] == pytest.approx(_utc(2025, 8, 28, 17, 30, 39.75), abs=1e-6)
    assert df.attrs["time_system"] == system and df.attrs["leap_seconds"] == leap


def test_utc_in_2016_uses_17_seconds(tmp_path):
    row = ROW.format(s=40, q=1).replace("2025/08/28", "2016/08/28")
    df = read_rtklib_pos(write(tmp_path, HEAD.replace("GPST", "UTC ") + row + "\n"),
                         time_origin="gps")
    assert df.index[0] == pytest.approx(_utc(2016, 8, 28, 17, 30, 40.0) + 17 - 315964800,
                                        abs=1e-6)


# --- ddd mm ss ---------------------------------------------------------------------------------

def test_dms_angles(tmp_path):
    head = HEAD.replace("latitude(deg) longitude(deg)", "latitude(d'\")  longitude(d'\")")
    rows = ("2025/08/28 17:30:40.000  40 05 48.08976 -105 08 49.79940 1601.4350 1 25 0.0099 "
            "0.0099 0.0100 0 0 0 0.0 0.0\n"
            "2025/08/28 17:30:41.000  -0 30 00.00000  -0 00 36.00000 1601.4350 1 25 0.0099 "
            "0.0099 0.0100 0 0 0 0.0 0.0\n")
    df = read_rtklib_pos(write(tmp_path, head + rows))
    assert df["lat"].iloc[0] == pytest.approx(40 + 5 / 60 + 48.08976 / 3600, abs=1e-12)
    assert df["lon"].iloc[0] == pytest.approx(-(105 + 8 / 60 + 49.79940 / 3600), abs=1e-12)
    assert df["lat"].iloc[1] == -0.5 and df["lon"].iloc[1] == pytest.approx(-0.01)
    assert df.attrs["angle_format"] == "dms"
    with pytest.raises(InputError, match=r"line 2, column 'lat': minutes 65"):
        read_rtklib_pos(write(tmp_path, head + rows.replace("40 05 48", "40 65 48")))


# --- ECEF layout -------------------------------------------------------------------------------

A_WGS84, F_WGS84 = 6378137.0, 1.0 / 298.257223563


def _lla_to_ecef(lat_deg, lon_deg, h):
    """Closed-form geodetic -> ECEF (e.g. Hofmann-Wellenhof et al., GNSS, eq. 2.11)."""
    e2 = F_WGS84 * (2.0 - F_WGS84)
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    n = A_WGS84 / math.sqrt(1.0 - e2 * math.sin(la) ** 2)
    return np.array([(n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
                     (n * (1.0 - e2) + h) * math.sin(la)])


def _enu_axes(lat_deg, lon_deg):
    """Columns: east, north, up unit vectors in ECEF."""
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    e = [-math.sin(lo), math.cos(lo), 0.0]
    n = [-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la)]
    u = [math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)]
    return np.column_stack([e, n, u])


def _root(c):
    return math.copysign(math.sqrt(abs(c)), c)


def test_ecef_round_trip_against_geodetic(tmp_path):
    lat, lon, h = 40.0966916, -105.1471665, 1580.048
    sdn, sde, sdu, sdne, sdeu, sdun = 0.5, 0.8, 1.5, 0.3, -0.2, 0.4
    vn, ve, vu = 1.0, -2.0, 0.3
    geo = ("%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   "
           "sde(m)   sdu(m)  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio vn(m/s) ve(m/s) vu(m/s) "
           "sdvn sdve sdvu sdvne sdveu sdvun\n"
           f"2025/08/28 17:30:40.000 {lat:14.9f} {lon:14.9f} {h:10.4f} 2 25 {sdn:8.4f} "
           f"{sde:8.4f} {sdu:8.4f} {sdne:8.4f} {sdeu:8.4f} {sdun:8.4f} 0.00 0.0 "
           f"{vn:10.5f} {ve:10.5f} {vu:10.5f} 0.1000 0.2000 0.3000 0 0 0\n")
    # ENU covariance from RTKLIB's signed roots, rotated to ECEF by hand
    c_enu = np.array([[sde ** 2, sdne * abs(sdne), sdeu * abs(sdeu)],
                      [sdne * abs(sdne), sdn ** 2, sdun * abs(sdun)],
                      [sdeu * abs(sdeu), sdun * abs(sdun), sdu ** 2]])
    m = _enu_axes(lat, lon)
    c = m @ c_enu @ m.T
    cv = m @ np.diag([0.2 ** 2, 0.1 ** 2, 0.3 ** 2]) @ m.T
    r = _lla_to_ecef(lat, lon, h)
    v = m @ np.array([ve, vn, vu])
    ecef = ("%  GPST                      x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   "
            "sdx(m)   sdy(m)   sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio vx(m/s) vy(m/s) "
            "vz(m/s) sdvx sdvy sdvz sdvxy sdvyz sdvzx\n"
            f"2025/08/28 17:30:40.000 {r[0]:14.4f} {r[1]:14.4f} {r[2]:14.4f} 2 25 "
            + " ".join(f"{x:8.4f}" for x in (math.sqrt(c[0, 0]), math.sqrt(c[1, 1]),
                                              math.sqrt(c[2, 2]), _root(c[0, 1]),
                                              _root(c[1, 2]), _root(c[2, 0])))
            + f" 0.00 0.0 {v[0]:10.5f} {v[1]:10.5f} {v[2]:10.5f} "
            + " ".join(f"{x:8.4f}" for x in (math.sqrt(cv[0, 0]), math.sqrt(cv[1, 1]),
                                              math.sqrt(cv[2, 2]), _root(cv[0, 1]),
                                              _root(cv[1, 2]), _root(cv[2, 0])))
            + "\n")
    g = read_rtklib_pos(write(tmp_path, geo, "g.pos"))
    e = read_rtklib_pos(write(tmp_path, ecef, "e.pos"))
    assert e.attrs["layout"] == "ecef" and g.attrs["layout"] == "llh"
    assert e["lat"].iloc[0] == pytest.approx(lat, abs=2e-9)       # 0.1 mm printed in x/y/z
    assert e["lon"].iloc[0] == pytest.approx(lon, abs=2e-9)
    assert e["alt"].iloc[0] == pytest.approx(h, abs=2e-4)
    for col in ("sigma_n", "sigma_e", "sigma_d", "sdne", "sdeu", "sdun", "VN", "VE", "VD",
                "sigma_vn", "sigma_ve", "sigma_vd"):
        assert e[col].iloc[0] == pytest.approx(g[col].iloc[0], abs=3e-4), col
    assert e["x_ecef"].iloc[0] == pytest.approx(r[0], abs=1e-4)


# --- quality selection and σ scaling ------------------------------------------------------------

def test_quality(tmp_path):
    text = HEAD + "".join(ROW.format(s=40 + i, q=q) + "\n" for i, q in enumerate((1, 2, 5, 1)))
    p = write(tmp_path, text)
    assert len(read_rtklib_pos(p)) == 4 and read_rtklib_pos(p).attrs["quality"] is None
    fix = read_rtklib_pos(p, quality={1})
    assert list(fix["Q"]) == [1, 1] and fix.attrs["dropped_by_q"] == {2: 1, 5: 1}
    assert fix["sigma_n"].iloc[0] == 0.0099 and fix.attrs["n_by_q"] == {1: 2, 2: 1, 5: 1}
    d = read_rtklib_pos(p, quality="default")
    assert len(d) == 4 and d.attrs["sigma_source"] == "file, rescaled by quality"
    # fix: max(0.0099, 0.01) and max(0.0100, 0.02); float: max(3 x 0.0099, 0.10); single 1.5/3
    assert list(d["sigma_n"]) == pytest.approx([0.01, 0.10, 1.5, 0.01])
    assert list(d["sigma_d"]) == pytest.approx([0.02, 0.20, 3.0, 0.02])
    assert d.attrs["quality"] == {k: list(v) for k, v in DEFAULT_QUALITY.items()}
    c = read_rtklib_pos(p, quality={1: (2.0, 0.0, 0.0), 2: (10.0, 0.0, 0.0)})
    assert list(c["Q"]) == [1, 2, 1] and list(c["sigma_e"]) == pytest.approx([0.0198, 0.099,
                                                                                0.0198])
    with pytest.raises(InputError, match=r"no epoch left after the quality selection"):
        read_rtklib_pos(p, quality={6})
    with pytest.raises(ValueError, match="quality"):
        read_rtklib_pos(p, quality="strict")
