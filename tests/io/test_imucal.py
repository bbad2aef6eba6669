"""The imucal session CSV as a file format (:mod:`strapdown.io.imucal`): detection, both
forms, the blocks of an annotated session, the declared units; no calibration needed."""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.imucal import (ImucalPart, is_imucal_file, parse_declared_unit,
                                 read_calibration_imu, read_imucal, read_session_imu)

D2R = math.pi / 180
HEAD = "part,samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n"


def test_imucal_reader_errors(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,1,2,3,4,5,6\n"
                 "1,1,2,3,4,5,6\n3,1,2,3,4,5,6\n")
    with pytest.raises(InputError, match=r"s.csv, line 4, column 'n_samples': n_samples "
                                         "jumps from 1 to 3"):
        read_session_imu(p)
    p.write_text("n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n0,1,2,3,4,5,6\n"
                 "1,1,abc,3,4,5,6\n")
    with pytest.raises(InputError, match="line 3, column 'gyr_y'"):
        read_session_imu(p)


def test_declared_units_counts():
    assert parse_declared_unit("counts:16384/g", "accel") == pytest.approx(9.80665 / 16384)
    assert parse_declared_unit("counts:131/(deg/s)", "gyro") == pytest.approx(D2R / 131)
    assert parse_declared_unit("counts:131/deg/s", "gyro") == pytest.approx(D2R / 131)
    assert parse_declared_unit("g", "accel") == pytest.approx(9.80665)
    assert parse_declared_unit("rad/s", "gyro") == 1.0
    with pytest.raises(InputError, match="option '--accel-unit'.*counts:N/unit"):
        parse_declared_unit("counts:/g", "accel")
    with pytest.raises(InputError, match="option '--gyro-unit'.*positive"):
        parse_declared_unit("counts:0/(deg/s)", "gyro")


def test_annotated_blocks_back_in_recording_order(tmp_path):
    """Blocks written alphabetically ('a' recorded second): put back in the order of the
    counter, t = counter / rate, the labels kept as text without an interpretation."""
    p = tmp_path / "a.csv"
    p.write_text(HEAD + "a,3,3,0,0,0,0,0\na,4,4,0,0,0,0,0\n"
                 "b,0,0,0,0,0,0,90\nb,1,1,0,0,0,0,90\nb,2,2,0,0,0,0,90\n")
    assert is_imucal_file(p)
    imu, parts = read_imucal(p, 10.0)
    np.testing.assert_array_equal(imu.t, [0.0, 0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(imu.accel[:, 0], [0, 1, 2, 3, 4])
    np.testing.assert_allclose(imu.gyro[:, 2], [math.pi / 2] * 3 + [0, 0])
    assert parts == [ImucalPart("b", 0, 3, (4, 6)), ImucalPart("a", 3, 5, (2, 3))]
    assert np.array_equal(read_calibration_imu(p).accel, imu.accel)   # no label check


def test_part_label_interpretation_is_passed_in(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text(HEAD + "up,0,9.8,0,0,0,0,0\nup,1,9.8,0,0,0,0,0\nw_q,2,9.8,0,0,0,0,0\n")
    seen = []

    def meaning(label):
        seen.append(label)
        if label != "up":
            raise ValueError(f"label {label!r} unknown")
        return "static"

    with pytest.raises(InputError, match=r"a.csv, line 4, column 'part': label 'w_q' unknown"):
        read_imucal(p, part_label=meaning)
    assert seen == ["up", "w_q"]
    p.write_text(HEAD + "up,0,9.8,0,0,0,0,0\nup,1,9.8,0,0,0,0,0\n")
    _, parts = read_imucal(p, part_label=meaning)
    assert [q.value for q in parts] == ["static"]
