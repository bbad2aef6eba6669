"""Tests of strapdown.io.kfgins: KF-GINS text files (the YAML: test_kfgins_yaml.py).

Fixtures follow the KF-GINS README (section 2.2) and ``dataset/kf-gins.yaml``; expected
numbers are converted by hand with the factors of KF-GINS ``loadConfig``
(deg/sqrt(h) x pi/180/60, m/s/sqrt(h) / 60, deg/h x pi/180/3600, mGal x 1e-5,
ppm x 1e-6, hours x 3600).
"""
import math

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io.kfgins import (
    read_kfgins_gnss,
    read_kfgins_imu,
    read_kfgins_nav,
    write_kfgins_nav,
)
from strapdown.io.trajectory_csv import STATE_COLUMNS
from strapdown.rotation import mat_from_quat, mat_from_rph, quat_from_rph

D2R = math.pi / 180.0

# ---------------------------------------------------------------------- IMU
def _increments(n=400, seed=3):
    rng = np.random.default_rng(seed)
    t = 456300.0 + 0.005 * np.arange(n)
    dtheta = 1e-5 * rng.standard_normal((n, 3)) + [0.0, 0.0, 3.6e-7]
    dv = 1e-4 * rng.standard_normal((n, 3)) + [0.0, 0.0, -0.049]
    return t, dtheta, dv


def _write_imu(path, t, dtheta, dv, sep=" ", extra=None):
    body = np.column_stack([t, dtheta, dv] + ([extra] if extra is not None else []))
    fmt = ["%.3f"] + ["%.15e"] * (body.shape[1] - 1)
    np.savetxt(path, body, fmt=fmt, delimiter=sep)


@pytest.mark.parametrize("sep", [" ", ",", "\t", ",  "])
def test_imu_round_trip_at_printed_precision(tmp_path, sep):
    t, dtheta, dv = _increments()
    path = tmp_path / "imu.txt"
    _write_imu(path, t, dtheta, dv, sep=sep)
    imu = read_kfgins_imu(path)
    assert imu.kind == "increments" and imu.imu_axes == "FRD" and imu.source == str(path)
    np.testing.assert_allclose(imu.t, np.round(t, 3), rtol=0, atol=0)
    np.testing.assert_allclose(imu.gyro, dtheta, rtol=1e-14, atol=0)
    np.testing.assert_allclose(imu.accel, dv, rtol=1e-14, atol=0)
    if "time_origin" in type(imu).__dataclass_fields__:
        assert imu.time_origin == "week"


def test_imu_odometer_column_and_comments_and_axes(tmp_path):
    t, dtheta, dv = _increments(50)
    path = tmp_path / "imu8.txt"
    _write_imu(path, t, dtheta, dv, extra=np.full(50, 10.0))
    text = path.read_text()
    path.write_text("# converted by hand\n\n" + text.replace("\n", "\r\n"))
    imu = read_kfgins_imu(path, imu_axes="RFU")
    np.testing.assert_allclose(imu.gyro, np.column_stack((dtheta[:, 1], dtheta[:, 0],
                                                          -dtheta[:, 2])), rtol=1e-14)


def _imu_error(tmp_path, text, **kw):
    path = tmp_path / "bad.txt"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(InputError) as exc:
        read_kfgins_imu(path, **kw)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(str(path))
    return msg


GOOD = ("1.000 0 0 0 0 0 0\n1.005 1e-5 2e-5 3e-5 0.01 0.02 -0.049\n"
        "1.010 1e-5 2e-5 3e-5 0.01 0.02 -0.049\n")


def test_imu_errors(tmp_path):
    msg = _imu_error(tmp_path, GOOD + "1.015 1e-5 2e-5\n")           # truncated last line
    assert "line 4" in msg and "column 'dtheta_z'" in msg and "found 3, expected 7" in msg
    msg = _imu_error(tmp_path, GOOD.replace("2e-5 3e-5 0.01", "2e-5 abc 0.01", 1))
    assert "line 2" in msg and "column 'dtheta_z'" in msg and "not a number: 'abc'" in msg
    msg = _imu_error(tmp_path, GOOD + "1.010 0 0 0 0 0 0\n")
    assert "line 4" in msg and "column 'sow'" in msg and "duplicated" in msg
    msg = _imu_error(tmp_path, GOOD.replace("1.010", "1.002"))
    assert "line 3" in msg and "decreasing" in msg
    msg = _imu_error(tmp_path, b"1.0 0 0 0 0 0 0\n" + np.arange(7.0).tobytes())
    assert "binary" in msg and "line 2" in msg
    msg = _imu_error(tmp_path, GOOD.replace("1e-5 2e-5 3e-5", "0.5 2e-5 3e-5"))
    assert "rates, or degrees" in msg and "column 'dtheta_x'" in msg
    msg = _imu_error(tmp_path, GOOD + "2.0 0 0 0 0 0 0\n")
    assert "time gap" in msg and "line 4" in msg
    assert "nan" in _imu_error(tmp_path, GOOD.replace("0.02", "nan", 1))
    assert "no data records" in _imu_error(tmp_path, "# only a comment\n\n")


# ---------------------------------------------------------------------- GNSS
GNSS7 = """456250.000    30.4447858054   114.4718661162     21.095    0.010    0.009    0.019 
456251.000    30.4447857891   114.4718661133     21.091    0.010    0.009    0.019 
456252.000    30.4447858189   114.4718661201     21.087    0.011    0.009    0.020 
"""


def test_gnss_7_fields(tmp_path):
    path = tmp_path / "gnss.txt"
    path.write_text(GNSS7)
    g = read_kfgins_gnss(path)
    assert list(g.columns) == ["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d", "stale"]
    assert g.index.name == "t" and list(g.index) == [456250.0, 456251.0, 456252.0]
    assert g["lat"].iloc[2] == 30.4447858189 and g["sigma_d"].iloc[2] == 0.020
    assert g.attrs["time_origin"] == "week" and g.attrs["source"] == str(path)


def test_gnss_13_fields(tmp_path):
    path = tmp_path / "gnss13.txt"
    path.write_text("100.0,30.1,114.2,20.5,1.0,-2.0,0.1,0.02,0.03,0.05,0.01,0.02,0.04\n"
                    "101.0,30.1,114.2,20.6,1.1,-2.1,0.2,0.02,0.03,0.05,0.01,0.02,0.04\n")
    g = read_kfgins_gnss(path)
    row = g.iloc[1]
    assert (row["VN"], row["VE"], row["VD"]) == (1.1, -2.1, 0.2)
    assert (row["sigma_n"], row["sigma_e"], row["sigma_d"]) == (0.02, 0.03, 0.05)
    assert (row["sigma_vn"], row["sigma_ve"], row["sigma_vd"]) == (0.01, 0.02, 0.04)


def test_gnss_errors(tmp_path):
    path = tmp_path / "g.txt"
    path.write_text(GNSS7 + "456253.000 30.44 114.47 21.0 0.01\n")
    with pytest.raises(InputError) as exc:
        read_kfgins_gnss(path)
    assert "line 4" in str(exc.value) and "column 'sigma_e'" in str(exc.value)
    path.write_text(GNSS7.replace("0.009    0.019 \n456252", "0.000    0.019 \n456252"))
    with pytest.raises(InputError, match=r"line 2, column 'sigma_e'.*> 0"):
        read_kfgins_gnss(path)
    path.write_text(GNSS7.replace("30.4447857891", "130.4447857891"))
    with pytest.raises(InputError, match=r"line 2, column 'lat'"):
        read_kfgins_gnss(path)
    path.write_text(GNSS7.replace(" 0.019 \n", " 0.019 1 2\n", 1))
    with pytest.raises(InputError, match=r"line 1: wrong number of fields: found 9"):
        read_kfgins_gnss(path)


# ---------------------------------------------------------------------- navigation result
def _trajectory():
    t = 456300.0 + 0.005 * np.arange(1, 21)
    roll = np.full(20, 10.0)
    pitch = np.full(20, -5.0)
    heading = np.full(20, 120.0)
    heading[-3:] = 359.9999
    q = quat_from_rph(roll * D2R, pitch * D2R, heading * D2R)
    df = pd.DataFrame({"lat": 30.4447873701 + 1e-7 * np.arange(20), "lon": 114.4718632047,
                       "alt": 20.899, "VN": 3.0, "VE": -4.0, "VD": 0.5, "roll": roll,
                       "pitch": pitch, "heading": heading, "q_w": q[:, 0], "q_x": q[:, 1],
                       "q_y": q[:, 2], "q_z": q[:, 3]}, index=pd.Index(t, name="t"))
    return df


def test_nav_round_trip(tmp_path):
    traj = _trajectory()
    path = tmp_path / "KF_GINS_Navresult.nav"
    write_kfgins_nav(traj, path, gps_week=2200)
    fields = path.read_text().splitlines()[0].split()
    assert len(fields) == 11 and fields[0] == "2200" and fields[1] == "456300.005000000"
    back = read_kfgins_nav(path)
    assert back.attrs["gps_week"] == 2200 and back.attrs["time_origin"] == "week"
    np.testing.assert_allclose(back.index, traj.index, atol=1e-9, rtol=0)
    for c in STATE_COLUMNS:
        tol = 1e-11 if c in ("lat", "lon") else 1e-9
        np.testing.assert_allclose(back[c], traj[c], atol=tol, rtol=0, err_msg=c)
    np.testing.assert_allclose(back[["q_w", "q_x", "q_y", "q_z"]], traj[["q_w", "q_x", "q_y",
                                                                          "q_z"]], atol=1e-10)
    assert not list(tmp_path.glob(".*.tmp"))


def test_nav_reads_kfgins_line_by_hand(tmp_path):
    path = tmp_path / "truth.nav"
    path.write_text("0 456300.000000000 30.444787370 114.471863205 20.899000000 0.001 -0.002 "
                    "0.003 0.854215020 -2.034802950 -174.297648670\n"
                    "0 456300.005000000 30.444787370 114.471863205 20.899000000 0.001 -0.002 "
                    "0.003 0.854215020 -2.034802950 185.702351330\n")
    df = read_kfgins_nav(path)
    assert df.attrs["gps_week"] is None
    np.testing.assert_allclose(df["heading"], 185.70235133, atol=1e-9)
    mat = mat_from_quat(df[["q_w", "q_x", "q_y", "q_z"]].to_numpy())
    np.testing.assert_allclose(mat, np.broadcast_to(mat_from_rph(0.85421502 * D2R,
                                                                 -2.03480295 * D2R,
                                                                 185.70235133 * D2R), mat.shape),
                               atol=1e-12)
    assert (df["VN"].iloc[0], df["VE"].iloc[0], df["VD"].iloc[0]) == (0.001, -0.002, 0.003)


def test_nav_errors(tmp_path):
    path = tmp_path / "n.nav"
    path.write_text("0 1.0 30 114 20 0 0 0 0 0 0\n0 1.5 30 114 20 0 0 0 0 0\n")
    with pytest.raises(InputError, match=r"n.nav, line 2, column 'yaw'"):
        read_kfgins_nav(path)
    path.write_text("0.5 1.0 30 114 20 0 0 0 0 0 0\n")
    with pytest.raises(InputError, match=r"line 1, column 'week'"):
        read_kfgins_nav(path)
    # unix time on the GPS scale: week and second of week by arithmetic (no leap seconds);
    # 2025-08-28 17:30:39.749 GPST is week 2381, second 408639.749
    traj = _trajectory()
    traj.index = pd.Index(traj.index.to_numpy(float) - traj.index[0] + 1756402239.749,
                          name="t")
    traj.attrs["time_origin"] = "unix"
    write_kfgins_nav(traj, path)
    first = path.read_text().split()[:2]
    assert first[0] == "2381" and float(first[1]) == pytest.approx(408639.749, abs=1e-6)
    with pytest.raises(InputError, match="missing column 'heading'"):
        write_kfgins_nav(_trajectory().drop(columns="heading"), path)
