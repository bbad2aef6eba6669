"""Format detection by content, the loaders, --columns, declared units and the mounting."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError, OptionError
from strapdown.io.axes import mat_from_axes
from strapdown.io.detect import sniff, sniff_bytes
from strapdown.io.imu_csv import ImuData, read_imu, write_imu
from strapdown.io.load import ImuOptions, data_kind, load_gnss, load_imu, parse_columns
from strapdown.io.mounting import mat_from_mounting
from strapdown.io.units import G0, parse_unit

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data"


def _imu(n=200, rate=100.0):
    rng = np.random.default_rng(1)
    t = np.arange(n) / rate
    gyro = 0.01 * rng.standard_normal((n, 3))
    accel = np.array([0.1, -0.2, -9.8]) + 0.01 * rng.standard_normal((n, 3))
    return ImuData(t=t, kind="rates", gyro=gyro, accel=accel)


def test_sniff_by_content_not_extension(tmp_path):
    (tmp_path / "a.csv").write_bytes(b"\xb5\x62\x01\x07\x00\x00\x08\x19")   # UBX, empty payload
    (tmp_path / "b.txt").write_text("% program   : RTKPOST\n%  GPST  latitude(deg)\n")
    (tmp_path / "c").write_text("$GPGGA,1,2*00\r\n$GPRMC,3*00\r\n")
    (tmp_path / "d.pos").write_text("t,gyro_x\n0,1\n")
    (tmp_path / "e.csv").write_text("# c\n0.1 0.2 0.3\n")
    (tmp_path / "f.bin").write_bytes(bytes(range(256)) * 4)
    got = {p.name: sniff(p) for p in sorted(tmp_path.iterdir())}
    assert got == {"a.csv": "ubx", "b.txt": "rtklib-pos", "c": "nmea", "d.pos": "csv",
                   "e.csv": "headerless", "f.bin": "binary"}
    assert sniff_bytes(b"MATLAB 5.0 MAT-file, x") == "mat"
    assert sniff_bytes(b"#ROSBAG V2.0\n") == "rosbag1"
    assert sniff_bytes(b"PAR1....") == "parquet"


@pytest.mark.parametrize("payload, phrase", [
    (b"\xb5\x62\x01\x07\x00\x00\x08\x19" * 50, "u-blox UBX"),
    (b"MATLAB 5.0 MAT-file" + bytes(200), "MATLAB"),
    (bytes(range(256)) * 8, "binary")])
def test_binary_file_named_never_printed(tmp_path, payload, phrase):
    p = tmp_path / "imu.csv"
    p.write_bytes(payload)
    with pytest.raises(InputError) as err:
        read_imu(p)
    msg = str(err.value)
    assert phrase in msg and "imu.csv" in msg and "\n" not in msg and len(msg) < 200


def test_parquet_reads_through_the_csv_checks(tmp_path):
    imu = _imu()
    p = tmp_path / "imu.parquet"
    imu.to_frame().reset_index().to_parquet(p)
    got = load_imu(p)
    assert np.array_equal(got.t, imu.t) and np.array_equal(got.gyro, imu.gyro)
    bad = imu.to_frame().reset_index()
    bad.loc[5, "gyro_y"] = np.nan
    bad.to_parquet(tmp_path / "bad.parquet")
    with pytest.raises(InputError, match=r"bad.parquet, line 7, column 'gyro_y'"):
        load_imu(tmp_path / "bad.parquet")


def test_columns_rename_and_units(tmp_path):
    imu = _imu()
    df = pd.DataFrame({"time_ms": imu.t * 1e3,
                       **{f"w{a}": np.degrees(imu.gyro[:, i]) for i, a in enumerate("xyz")},
                       **{f"f{a}": imu.accel[:, i] / G0 for i, a in enumerate("xyz")}})
    p = tmp_path / "mine.csv"
    df.to_csv(p, index=False)
    with pytest.raises(InputError, match="missing column 't'"):
        load_imu(p)
    cols = "t=time_ms,gyro_x=wx,gyro_y=wy,gyro_z=wz,accel_x=fx,accel_y=fy,accel_z=fz"
    got = load_imu(p, ImuOptions(columns=cols, gyro_unit="deg/s", accel_unit="g",
                                 time_unit="ms"))
    assert np.allclose(got.t, imu.t, atol=1e-15) and np.allclose(got.gyro, imu.gyro)
    assert np.allclose(got.accel, imu.accel)
    # without the units the plausibility check names the option to use
    with pytest.raises(InputError, match="--accel-unit g"):
        load_imu(p, ImuOptions(columns=cols, time_unit="ms", gyro_unit="deg/s"))
    with pytest.raises(InputError, match="'time_m'.*did you mean 'time_ms'"):
        load_imu(p, ImuOptions(columns="t=time_m"))


def test_headerless_fields_by_position_and_counts(tmp_path):
    imu = _imu()
    counts = np.round(np.degrees(imu.gyro) * 131.0)
    rows = np.column_stack([imu.t, counts, imu.accel])
    p = tmp_path / "raw.txt"
    np.savetxt(p, rows, delimiter=",", fmt="%.10g")
    got = load_imu(p, ImuOptions(columns="t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z",
                                 gyro_unit="1/131 deg/s"))
    assert np.allclose(got.gyro, np.radians(counts / 131.0), rtol=1e-12)
    lines = p.read_text().splitlines()
    lines[9] = lines[9].rsplit(",", 1)[0]
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as err:
        load_imu(p, ImuOptions(columns="t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z",
                               gyro_unit="1/131 deg/s"))
    assert "line 10" in str(err.value) and "--columns" in str(err.value)


def test_parse_columns_and_units_errors():
    assert parse_columns("a,,b") == (["a", "_unused1", "b"], None)
    assert parse_columns("t=time, gyro_x=wx") == (None, {"time": "t", "wx": "gyro_x"})
    with pytest.raises(OptionError, match="option '--columns'"):
        parse_columns("t=time,gyro_x")
    assert parse_unit("0.061 mg", "accel", "rates") == pytest.approx(0.061e-3 * G0)
    assert parse_unit("deg/h", "gyro", "rates") == pytest.approx(np.pi / 180 / 3600)
    assert parse_unit("arcsec", "gyro", "increments") == pytest.approx(np.pi / 180 / 3600)
    with pytest.raises(OptionError, match="unit of rates, but the file holds increments"):
        parse_unit("deg/s", "gyro", "increments")
    with pytest.raises(OptionError, match="unknown unit 'furlong'"):
        parse_unit("furlong", "accel", "rates")
    with pytest.raises(OptionError, match="positive"):
        parse_unit("0 g", "accel", "rates")


def test_mounting_is_the_rotation_of_the_axis_code(tmp_path):
    """180,0,-90 (the walk's IMU) is the axis code LBU; a yaw of 90 deg maps x to y."""
    assert np.allclose(mat_from_mounting(180, 0, -90), mat_from_axes("LBU"))
    assert np.allclose(mat_from_mounting(0, 0, 90) @ [1, 0, 0], [0, 1, 0])
    imu = _imu()
    write_imu(imu, tmp_path / "i.csv")
    got = load_imu(tmp_path / "i.csv", ImuOptions(mounting="0,0,90"))
    assert np.allclose(got.gyro[:, 1], imu.gyro[:, 0]) and np.allclose(got.accel[:, 0],
                                                                        -imu.accel[:, 1])
    with pytest.raises(OptionError, match="option '--mounting'"):
        load_imu(tmp_path / "i.csv", ImuOptions(mounting="1,2"))


def test_wrong_kind_of_file(tmp_path):
    p = tmp_path / "g.pos"
    p.write_text("%  GPST                  latitude(deg) longitude(deg)  height(m)   Q  ns\n"
                 "2025/08/28 17:30:21.000   40.0  -105.0  1600.0   1   9\n")
    with pytest.raises(InputError, match="GNSS solution file .*--gnss"):
        load_imu(p)
    assert data_kind(p) == "gnss"
    assert len(load_gnss(p)) == 1


@pytest.mark.skipif(not (DATA / "psins-lasergyro" / "lasergyro.imu").is_file(),
                    reason="psins-lasergyro data set not found")
def test_psins_log_read_by_the_imu_loader():
    imu = load_imu(DATA / "psins-lasergyro" / "lasergyro.imu")
    assert imu.kind == "increments" and len(imu) == 184719
    with pytest.raises(OptionError, match="fixes its fields and units"):
        load_imu(DATA / "psins-lasergyro" / "lasergyro.imu", ImuOptions(gyro_unit="deg"))


@pytest.mark.skipif(not (DATA / "kingston-2008" / "f_w_IMSseconds_dt.mat").is_file(),
                    reason="kingston-2008 data set not found")
def test_kingston_mat_read_by_the_imu_loader():
    from strapdown.io.kingston import read_kingston
    imu = load_imu(DATA / "kingston-2008" / "f_w_IMSseconds_dt.mat")
    ref = read_kingston(DATA / "kingston-2008").imu
    assert np.array_equal(imu.t, ref.t) and np.array_equal(imu.gyro, ref.gyro)
    assert imu.time_origin == "week"


@pytest.mark.skipif(not (DATA / "kingston-2008" / "rover" / "Mat" / "BESTGPSPOS.mat").is_file(),
                    reason="kingston-2008 data set not found")
def test_kingston_gnss_and_reference_mat_read_by_the_loaders():
    """The rover's own files through load_gnss / load_trajectory: the same fixes and the same
    SPAN reference as the data-set reader (heights of the fixes as logged, above MSL)."""
    from strapdown.io.kingston import read_kingston
    from strapdown.io.load import load_trajectory
    mat = DATA / "kingston-2008" / "rover" / "Mat"
    drive = read_kingston(DATA / "kingston-2008")
    g = load_gnss(mat / "BESTGPSPOS.mat")
    assert g.attrs["time_origin"] == "week" and len(g) == len(drive.gnss)
    assert np.array_equal(g["lat"], drive.gnss["lat"]) and np.array_equal(g["VD"],
                                                                         drive.gnss["VD"])
    assert np.array_equal(g["alt"], drive.gnss["alt_msl"])
    ref = load_trajectory(mat / "INSPVA.mat")
    assert np.array_equal(ref.to_numpy(), drive.reference.to_numpy())
