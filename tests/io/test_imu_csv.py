"""Tests of strapdown.io.imu_csv: reading generic IMU CSV files with validation.

Line numbers in the expected messages are counted by hand from the file text
written in each test (1-based, header and comment lines included).
"""
import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io import _csv_table, imu_csv
from strapdown.io.imu_csv import ImuData, read_imu, write_imu

HEADER = "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z"
INC_HEADER = "t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z"


def rate_row(k, dt=0.01):
    return f"{k * dt:.2f},0.001,-0.002,0.003,0.1,-0.2,-9.8"


def inc_row(k, dt=0.01):
    return f"{k * dt:.2f},1e-05,-2e-05,3e-05,0.001,-0.002,-0.098"


def write(tmp_path, lines, name="imu.csv"):
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def rates_file(tmp_path, n=10, extra=()):
    return write(tmp_path, [HEADER] + [rate_row(k) for k in range(n)] + list(extra))


def error_of(path, **kw):
    with pytest.raises(InputError) as info:
        read_imu(path, **kw)
    return str(info.value), info.value


# --------------------------------------------------------------- good files
def test_reads_rates_with_comments_and_extra_columns(tmp_path):
    lines = ["# recorded 2024-01-01", "# units: rad/s, m/s^2",
             HEADER + ",temp,label"]
    for k in range(5):
        lines.append(rate_row(k) + f",{20 + k},run{k}")
        if k == 2:
            lines += ["# a comment in the middle", "", "   "]
    path = write(tmp_path, lines)
    imu = read_imu(path)
    assert imu.kind == "rates"
    assert imu.source == path
    assert np.array_equal(imu.t, [0.0, 0.01, 0.02, 0.03, 0.04])
    assert np.array_equal(imu.gyro, np.tile([0.001, -0.002, 0.003], (5, 1)))
    assert np.array_equal(imu.accel, np.tile([0.1, -0.2, -9.8], (5, 1)))
    for arr in (imu.t, imu.gyro, imu.accel):
        assert arr.dtype == np.float64 and arr.flags["C_CONTIGUOUS"]
    assert imu.gaps.shape == (0, 2)
    assert len(imu) == 5


def test_reads_increments_and_to_frame(tmp_path):
    path = write(tmp_path, [INC_HEADER] + [inc_row(k) for k in range(4)])
    imu = read_imu(path)
    assert imu.kind == "increments"
    frame = imu.to_frame()
    assert list(frame.columns) == ["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"]
    assert frame.index.name == "t"
    assert np.array_equal(frame.index.to_numpy(), [0.0, 0.01, 0.02, 0.03])
    assert frame["dv_z"].iloc[2] == -0.098


def test_rates_frame_columns(tmp_path):
    frame = read_imu(rates_file(tmp_path, 3)).to_frame()
    assert list(frame.columns) == ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y",
                                   "accel_z"]


def test_crlf_bom_spaces_integer_time_and_trailing_comma(tmp_path):
    path = tmp_path / "win.csv"
    text = "\ufeff" + HEADER.replace(",", ", ") + ",\r\n" + "".join(
        f"{k}, 0.001 ,0,0,0,0,-9.8,\r\n" for k in range(3))
    path.write_bytes(text.encode("utf-8"))
    imu = read_imu(str(path))
    assert np.array_equal(imu.t, [0.0, 1.0, 2.0])
    assert imu.t.dtype == np.float64
    assert imu.gyro[1, 0] == 0.001


def test_trailing_comma_only_on_data_lines_is_tolerated(tmp_path):
    path = tmp_path / "trail.csv"
    path.write_bytes((HEADER + "\r\n" + "".join(rate_row(k) + ",\r\n" for k in range(3)))
                     .encode())
    assert np.array_equal(read_imu(str(path)).t, [0.0, 0.01, 0.02])


def test_quoted_fields(tmp_path):
    header = ",".join(f'"{c}"' for c in HEADER.split(",")) + ',"note, with comma"'
    lines = [header] + [rate_row(k) + ',"a, b"' for k in range(3)]
    lines.append('"0.03","0.001",0,0,0,0,-9.8,x')
    imu = read_imu(write(tmp_path, lines))
    assert np.array_equal(imu.t, [0.0, 0.01, 0.02, 0.03])
    lines.append("0.04,0,0,0,0,0")                   # short row, quoted file: line 6
    msg, err = error_of(write(tmp_path, lines, "b.csv"))
    assert (err.row, err.column) == (6, "accel_z")


def test_imu_axes_rotates_to_frd(tmp_path):
    # RFU sensor: x right, y forward, z up. At rest, level: f = +9.8 along z (up).
    lines = [HEADER] + [f"{k * 0.01:.2f},0.001,0.002,0.003,0.1,0.2,9.8" for k in range(3)]
    imu = read_imu(write(tmp_path, lines), imu_axes="RFU")
    # FRD: forward = sensor y, right = sensor x, down = -sensor z
    assert np.array_equal(imu.gyro[0], [0.002, 0.001, -0.003])
    assert np.array_equal(imu.accel[0], [0.2, 0.1, -9.8])
    assert imu.imu_axes == "RFU"
    imu = read_imu(write(tmp_path, lines, "b.csv"), imu_axes="FUR")   # x fwd, y up, z right
    assert np.array_equal(imu.gyro[0], [0.001, 0.003, -0.002])


def test_bad_axes_code(tmp_path):
    msg, _ = error_of(rates_file(tmp_path), imu_axes="FRU")
    assert "'FRU'" in msg and "left-handed" in msg


def test_write_read_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    n = 50
    t = np.cumsum(rng.uniform(0.009, 0.011, n))
    imu = ImuData(t=t, kind="rates", gyro=rng.normal(0, 0.1, (n, 3)),
                  accel=rng.normal([0, 0, -9.8], 0.3, (n, 3)))
    path = tmp_path / "out.csv"
    write_imu(imu, path, comments=["simulated"])
    assert path.read_text().startswith("# simulated\n" + HEADER + "\n")
    back = read_imu(path)
    assert np.array_equal(back.t, imu.t)
    assert np.array_equal(back.gyro, imu.gyro)
    assert np.array_equal(back.accel, imu.accel)
    # and from a DataFrame
    write_imu(imu.to_frame(), tmp_path / "out2.csv")
    assert np.array_equal(read_imu(tmp_path / "out2.csv").accel, imu.accel)


def test_allow_gaps_reports_them(tmp_path):
    rows = [rate_row(k) for k in range(10)]
    del rows[4:6]                                 # t = 0.04, 0.05 missing
    path = write(tmp_path, [HEADER] + rows)
    imu = read_imu(path, allow_gaps=True)
    assert np.array_equal(imu.gaps, [[0.03, 0.06]])


def test_chunked_field_count_keeps_line_numbers(tmp_path, monkeypatch):
    monkeypatch.setattr(_csv_table, "_CHUNK_LINES", 7)
    lines = [HEADER] + [rate_row(k) for k in range(40)]
    lines.insert(12, "# note")
    lines[30] = lines[30] + ",1"                 # index 30 -> line 31
    msg, err = error_of(write(tmp_path, lines))
    assert err.row == 31 and "line 31" in msg and "wrong number of fields" in msg


# --------------------------------------------------------------- errors
def test_file_not_found(tmp_path):
    msg, err = error_of(str(tmp_path / "nope.csv"))
    assert "nope.csv" in msg and "file not found" in msg


def test_empty_file(tmp_path):
    path = write(tmp_path, [])
    msg, _ = error_of(path)
    assert path in msg and "empty file" in msg


def test_only_comments_is_empty(tmp_path):
    msg, _ = error_of(write(tmp_path, ["# nothing here", ""]))
    assert "empty file" in msg


def test_missing_header(tmp_path):
    path = write(tmp_path, ["# comment", "# comment", rate_row(0), rate_row(1)])
    msg, err = error_of(path)
    assert msg.startswith(f"{path}, line 3:")
    assert "missing header row" in msg and "t,gyro_x" in msg


def test_misnamed_column_suggests_expected_name(tmp_path):
    header = HEADER.replace("gyro_y", "gyr_y")
    path = write(tmp_path, ["# x", header, rate_row(0), rate_row(1)])
    msg, err = error_of(path)
    assert msg.startswith(f"{path}, line 2, column 'gyro_y':")
    assert "missing column 'gyro_y'" in msg
    assert "'gyr_y' found: did you mean 'gyro_y'?" in msg
    assert "found columns: t, gyro_x, gyr_y, gyro_z" in msg
    assert err.column == "gyro_y" and err.row == 2


def test_time_column_alias_suggested(tmp_path):
    path = write(tmp_path, [HEADER.replace("t,", "time,", 1), rate_row(0), rate_row(1)])
    msg, _ = error_of(path)
    assert "line 1, column 't'" in msg and "'time' found: did you mean 't'?" in msg


def test_both_column_sets(tmp_path):
    header = HEADER + ",dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z"
    path = write(tmp_path, [header] + [rate_row(k) + ",0,0,0,0,0,0" for k in range(3)])
    msg, _ = error_of(path)
    assert "line 1" in msg and "both rate columns" in msg and "exactly one" in msg


def test_neither_column_set(tmp_path):
    path = write(tmp_path, ["t,a,b,c", "0,1,2,3", "1,1,2,3"])
    msg, err = error_of(path)
    assert err.row == 1 and "no IMU columns" in msg and "found columns: t, a, b, c" in msg


def test_partial_increment_set_names_missing_column(tmp_path):
    path = write(tmp_path, ["t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y", "0,0,0,0,0,0"])
    msg, err = error_of(path)
    assert err.column == "dv_z" and "missing column 'dv_z'" in msg


def test_duplicated_column(tmp_path):
    path = write(tmp_path, [HEADER + ",gyro_x", rate_row(0) + ",1", rate_row(1) + ",1"])
    msg, _ = error_of(path)
    assert "column 'gyro_x' appears 2 times" in msg and "line 1" in msg


def test_non_numeric_cell(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(8)]
    lines.insert(3, "# operator note")               # comment at line 4
    lines[6] = lines[6].replace("-0.002", "abc")    # data row at line 7
    path = write(tmp_path, lines)
    msg, err = error_of(path)
    assert msg.startswith(f"{path}, line 7, column 'gyro_y':")
    assert "not a number: 'abc'" in msg
    assert (err.row, err.column) == (7, "gyro_y")


def test_earliest_bad_cell_wins(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(8)]
    lines[6] = lines[6].replace("-9.8", "x")        # line 7, accel_z
    lines[4] = lines[4].replace("0.1,", "y,")       # line 5, accel_x  (earlier)
    msg, err = error_of(write(tmp_path, lines))
    assert (err.row, err.column) == (5, "accel_x")


@pytest.mark.parametrize("cell, words", [
    ("nan", "missing value 'nan'"),
    ("NA", "missing value 'NA'"),
    ("", "empty cell"),
    ("inf", "infinite value 'inf'"),
    ("-1e999", "infinite value '-1e999'"),
])
def test_nan_inf_empty(tmp_path, cell, words):
    lines = [HEADER] + [rate_row(k) for k in range(5)]
    fields = lines[3].split(",")
    fields[3] = cell                                 # gyro_z of line 4
    lines[3] = ",".join(fields)
    msg, err = error_of(write(tmp_path, lines))
    assert "line 4" in msg and "column 'gyro_z'" in msg and words in msg


def test_too_many_fields(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(5)]
    lines[2] += ",5,6"
    msg, err = error_of(write(tmp_path, lines))
    assert "line 3" in msg and "found 9, expected 7" in msg and "'accel_z'" in msg


def test_too_few_fields_names_column(tmp_path):
    lines = ["# c", HEADER] + [rate_row(k) for k in range(5)]
    lines[4] = ",".join(lines[4].split(",")[:5])      # line 5 lacks accel_y, accel_z
    msg, err = error_of(write(tmp_path, lines))
    assert msg.startswith(f"{tmp_path / 'imu.csv'}, line 5, column 'accel_y':")
    assert "found 5, expected 7" in msg


def test_fewer_than_two_rows(tmp_path):
    msg, err = error_of(write(tmp_path, [HEADER, rate_row(0)]))
    assert "fewer than 2 data rows: found 1" in msg and "line 2" in msg
    msg, err = error_of(write(tmp_path, ["# c", HEADER], "b.csv"))
    assert "no data rows after the header (line 2)" in msg


def test_duplicated_time(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(6)]
    lines[4] = lines[3]                         # line 5 repeats line 4 (t = 0.02)
    msg, err = error_of(write(tmp_path, lines))
    assert "line 5, column 't'" in msg
    assert "duplicated t = 0.02 (same as line 4)" in msg


def test_decreasing_time(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(6)]
    lines[3], lines[4] = lines[4], lines[3]     # t: 0, 0.01, 0.03, 0.02, ...
    msg, err = error_of(write(tmp_path, lines))
    assert "line 5, column 't'" in msg
    assert "decreasing t: 0.02 after 0.03 at line 4" in msg


def test_time_gap_is_an_error_by_default(tmp_path):
    rows = [rate_row(k) for k in range(10)]
    del rows[4:6]
    lines = [HEADER] + rows                      # 0.03 at line 5, 0.06 at line 6
    msg, err = error_of(write(tmp_path, lines))
    assert "line 6, column 't'" in msg
    assert "time gap: t jumps from 0.03 (line 5) to 0.06" in msg
    assert "allow_gaps" in msg and "1 gap in the file" in msg


def test_rates_in_deg_per_s(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(6)]
    lines[4] = "0.03,0.001,-0.002,57.3,0.1,-0.2,-9.8"
    msg, err = error_of(write(tmp_path, lines))
    assert "line 5, column 'gyro_z'" in msg and "looks like deg/s; expected rad/s" in msg


def test_accel_in_g(tmp_path):
    lines = [HEADER] + [f"{k * 0.01:.2f},0.001,0,0,0.01,-0.02,-1.0" for k in range(6)]
    path = write(tmp_path, ["# g units"] + lines)
    msg, err = error_of(path)
    assert msg.startswith(f"{path}, column 'accel_x':")
    assert "looks like g; expected m/s²" in msg and "lines 3-8" in msg
    imu = read_imu(path, check_units=False)       # the check can be turned off
    assert imu.accel[0, 2] == -1.0


def test_angle_increments_too_large(tmp_path):
    lines = [INC_HEADER] + [inc_row(k) for k in range(6)]
    lines[3] = "0.02,1e-05,0.9,3e-05,0.001,-0.002,-0.098"   # 0.9 rad in 0.01 s = 90 rad/s
    msg, err = error_of(write(tmp_path, lines))
    assert "line 4, column 'dtheta_y'" in msg
    assert "increment too large for its interval" in msg and "expected rad" in msg


def test_velocity_increments_too_large(tmp_path):
    lines = [INC_HEADER] + [inc_row(k) for k in range(6)]
    lines[5] = "0.04,1e-05,2e-05,3e-05,0.001,-0.002,-9.8"   # 980 m/s^2: fine
    lines[6] = "0.05,1e-05,2e-05,3e-05,0.001,-25,-0.098"    # 2500 m/s^2
    msg, err = error_of(write(tmp_path, lines))
    assert "line 7, column 'dv_y'" in msg and "2500 m/s²" in msg


def test_first_increment_row_is_not_checked(tmp_path):
    lines = [INC_HEADER, "0,1,1,1,100,100,100"] + [inc_row(k) for k in range(1, 5)]
    assert read_imu(write(tmp_path, lines)).kind == "increments"


def test_message_is_one_line(tmp_path):
    lines = [HEADER] + [rate_row(k) for k in range(3)]
    lines[2] = lines[2].replace("0.1", "a\tb")
    msg, _ = error_of(write(tmp_path, lines))
    assert "\n" not in msg


def test_imudata_validation():
    with pytest.raises(ValueError):
        ImuData(t=np.zeros(3), kind="rates", gyro=np.zeros((2, 3)), accel=np.zeros((3, 3)))
    with pytest.raises(ValueError):
        ImuData(t=np.zeros(3), kind="bogus", gyro=np.zeros((3, 3)), accel=np.zeros((3, 3)))
    with pytest.raises(ValueError):
        ImuData.from_frame(pd.DataFrame({"a": [1.0]}))


def test_module_constants():
    assert imu_csv.RATE_COLUMNS[0] == "gyro_x" and imu_csv.INCREMENT_COLUMNS[-1] == "dv_z"
