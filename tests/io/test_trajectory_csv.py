"""Tests of strapdown.io.trajectory_csv: atomic %.17g writing, validated reading, --init."""
import os

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io import _csv_write
from strapdown.io._csv import read_csv_columns
from strapdown.io._csv_write import write_csv_atomic
from strapdown.io.trajectory_csv import (TRAJECTORY_COLUMNS, parse_init, read_trajectory,
                                         write_trajectory)

STATE = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]
QUAT = ["q_w", "q_x", "q_y", "q_z"]


def make_trajectory(n=20, seed=0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.001, 0.2, n)) + 1 / 3
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    df = pd.DataFrame({
        "lat": rng.uniform(-89, 89, n), "lon": rng.uniform(-180, 180, n),
        "alt": rng.normal(100, 1e3, n), "VN": rng.normal(size=n), "VE": rng.normal(size=n),
        "VD": rng.normal(size=n), "roll": rng.uniform(-180, 180, n),
        "pitch": rng.uniform(-89, 89, n), "heading": rng.uniform(0, 360, n),
        "q_w": q[:, 0], "q_x": q[:, 1], "q_y": q[:, 2], "q_z": q[:, 3]},
        index=pd.Index(t, name="t"))
    if n < 5:
        return df
    # awkward float64 values: not representable in few digits, tiny, huge, negative zero
    df.iloc[0, 2] = 0.1 + 0.2
    df.iloc[1, 2] = 5e-324
    df.iloc[2, 2] = -0.0
    df.iloc[3, 2] = 1.7976931348623157e308
    df.iloc[4, 3] = np.nextafter(1.0, 2.0)
    return df


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def test_round_trip_is_bit_exact(tmp_path):
    df = make_trajectory()
    path = tmp_path / "traj.csv"
    write_trajectory(df, path)
    back = read_trajectory(path)
    assert list(back.columns) == STATE + QUAT
    assert back.index.name == "t"
    assert np.array_equal(bits(back.index.to_numpy()), bits(df.index.to_numpy()))
    for c in STATE + QUAT:
        assert np.array_equal(bits(back[c].to_numpy()), bits(df[c].to_numpy())), c


def test_file_layout_and_precision(tmp_path):
    df = make_trajectory(3)
    df.iloc[0, 0] = 0.1
    path = tmp_path / "traj.csv"
    write_trajectory(df, path, comments=["strapdown navigate", "second line"])
    lines = path.read_text().splitlines()
    assert lines[0] == "# strapdown navigate" and lines[1] == "# second line"
    assert lines[2] == ",".join(TRAJECTORY_COLUMNS)
    assert lines[3].split(",")[1] == "0.10000000000000001"       # %.17g
    assert len(lines) == 6


def test_extra_columns_round_trip_and_t_column(tmp_path):
    df = make_trajectory(5).reset_index()                # t as a column
    df["sigma_n"] = np.linspace(0.5, 1.5, 5)
    df["mode"] = ["ins", "ins", "gnss, aided", "ins", 'q"x']
    df["count"] = np.arange(5)
    path = tmp_path / "traj.csv"
    write_trajectory(df, path)
    header = path.read_text().splitlines()[0]
    assert header.endswith(",q_z,sigma_n,mode,count")
    back = read_trajectory(path)
    assert np.array_equal(back.index.to_numpy(), df["t"].to_numpy())
    assert np.array_equal(back["sigma_n"].to_numpy(), df["sigma_n"].to_numpy())
    assert list(back["mode"]) == list(df["mode"])
    assert list(back["count"]) == [0, 1, 2, 3, 4]
    assert list(read_trajectory(path, extra=False).columns) == STATE + QUAT


def test_write_missing_column_names_it_and_leaves_no_file(tmp_path):
    df = make_trajectory(3).drop(columns="VE")
    path = tmp_path / "traj.csv"
    with pytest.raises(InputError) as info:
        write_trajectory(df, path)
    assert "column 'VE'" in str(info.value) and str(path) in str(info.value)
    assert not path.exists()


def failing_comments():
    yield "first comment"
    raise RuntimeError("disk on fire")


def test_exception_during_write_leaves_no_file(tmp_path):
    path = tmp_path / "traj.csv"
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_trajectory(make_trajectory(3), path, comments=failing_comments())
    assert os.listdir(tmp_path) == []                      # neither final nor temporary


def test_exception_keeps_old_file_untouched(tmp_path, monkeypatch):
    path = tmp_path / "traj.csv"
    path.write_text("old content\n")

    def boom(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(_csv_write.os, "fsync", boom)
    with pytest.raises(KeyboardInterrupt):
        write_trajectory(make_trajectory(3), path)
    monkeypatch.undo()
    assert path.read_text() == "old content\n"
    assert os.listdir(tmp_path) == ["traj.csv"]


def test_failed_rename_removes_temp(tmp_path, monkeypatch):
    path = tmp_path / "traj.csv"

    def fail(src, dst):
        raise OSError("rename failed")

    monkeypatch.setattr(_csv_write.os, "replace", fail)
    # the failure names the target the user asked for, never the temporary file
    with pytest.raises(InputError, match=r"traj\.csv: cannot write the file: rename failed"):
        write_trajectory(make_trajectory(3), path)
    monkeypatch.undo()
    assert os.listdir(tmp_path) == []


def test_write_into_missing_directory(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        write_trajectory(make_trajectory(2), tmp_path / "nodir" / "x.csv")


def test_write_csv_atomic_generic(tmp_path):
    df = pd.DataFrame({"a": [1.0 / 3, np.nan], "b": [1, 2], "flag": [True, False]})
    path = tmp_path / "g.csv"
    write_csv_atomic(df, path, None)                       # shortest repr
    assert path.read_text() == "a,b,flag\n0.3333333333333333,1,True\nnan,2,False\n"
    write_csv_atomic(df, path, "%.3f")
    assert path.read_text().splitlines()[1] == "0.333,1,True"


def write_lines(tmp_path, lines):
    path = tmp_path / "ref.csv"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def good_lines(n=4):
    header = ",".join(TRAJECTORY_COLUMNS)
    rows = [f"{k},45,7,100,1,0,0,0,1,90,1,0,0,0" for k in range(n)]
    return [header] + rows


def read_error(path):
    with pytest.raises(InputError) as info:
        read_trajectory(path)
    return str(info.value)


def test_read_without_quaternion(tmp_path):
    lines = [",".join(["t"] + STATE)] + ["0,45,7,100,1,0,0,0,1,90", "1,45,7,100,1,0,0,0,1,90"]
    back = read_trajectory(write_lines(tmp_path, lines))
    assert list(back.columns) == STATE


def test_read_missing_column_suggests(tmp_path):
    lines = good_lines()
    lines[0] = lines[0].replace("heading", "Heading")
    lines.insert(0, "# reference from SPAN")
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 2, column 'heading'" in msg
    assert "'Heading' found: did you mean 'heading'?" in msg


def test_read_partial_quaternion(tmp_path):
    lines = good_lines()
    lines[0] = lines[0].replace("q_z", "qz")
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 1, column 'q_z'" in msg and "all of q_w, q_x, q_y, q_z or none" in msg


def test_read_non_numeric_and_nan(tmp_path):
    lines = good_lines()
    lines[3] = lines[3].replace(",100,", ",hundred,")
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 4, column 'alt'" in msg and "not a number: 'hundred'" in msg
    lines = good_lines()
    lines[2] = lines[2].replace(",100,", ",nan,")
    assert "line 3, column 'alt'" in read_error(write_lines(tmp_path, lines))


def test_read_monotonic_time(tmp_path):
    lines = good_lines()
    lines[3] = lines[3].replace("2,", "1,", 1)
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 4, column 't'" in msg and "duplicated t = 1.0 (same as line 3)" in msg


def test_read_latitude_pitch_quaternion_ranges(tmp_path):
    lines = good_lines()
    lines[2] = lines[2].replace(",45,", ",95,")
    assert "line 3, column 'lat'" in read_error(write_lines(tmp_path, lines))
    lines = good_lines()
    lines[4] = lines[4].replace(",1,90,", ",91,90,")
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 5, column 'pitch'" in msg and "outside [-90, 90] deg" in msg
    lines = good_lines()
    lines[1] = lines[1][: -len("1,0,0,0")] + "1,1,0,0"
    msg = read_error(write_lines(tmp_path, lines))
    assert "line 2" in msg and "quaternion norm" in msg


def test_read_empty_trajectory(tmp_path):
    msg = read_error(write_lines(tmp_path, good_lines(0)))
    assert "no data rows after the header (line 1)" in msg


def test_read_csv_columns_generic(tmp_path):
    path = write_lines(tmp_path, ["t,lat,lon,alt,sigma_n", "# fix", "0,1,2,3,0.5", "1,1,2,3,0.5"])
    data, table = read_csv_columns(path, ["t", "lat", "lon", "alt"], ["sigma_n", "sigma_e"])
    assert set(data) == {"t", "lat", "lon", "alt", "sigma_n"}
    assert table.line(1) == 4 and table.header_line == 1
    err = table.error("stale fix", row=1, column="lat")
    assert str(err) == f"{path}, line 4, column 'lat': stale fix"


# --------------------------------------------------------------- --init
def test_parse_init():
    init = parse_init("45.5, -73.25,100,1,2,-0.5, 1,2,270")
    assert init == {"lat": 45.5, "lon": -73.25, "alt": 100.0, "VN": 1.0, "VE": 2.0,
                    "VD": -0.5, "roll": 1.0, "pitch": 2.0, "heading": 270.0}


@pytest.mark.parametrize("text, words", [
    ("45,7,100,0,0,0,0,0", ["--init", "expected 9 comma-separated numbers", "got 8"]),
    ("45,7,abc,0,0,0,0,0,0", ["--init field 3 (alt)", "'abc' is not a number", "m"]),
    ("45,7,100,0,,0,0,0,0", ["--init field 5 (VE)", "empty"]),
    ("95,7,100,0,0,0,0,0,0", ["--init field 1 (lat)", "outside [-90, 90] deg"]),
    ("45,7,100,0,0,0,0,-90.5,0", ["--init field 8 (pitch)", "outside [-90, 90] deg"]),
    ("45,7,100,0,0,0,nan,0,0", ["--init field 7 (roll)", "not finite"]),
])
def test_parse_init_errors(text, words):
    with pytest.raises(InputError) as info:
        parse_init(text)
    for w in words:
        assert w in str(info.value)


def test_parse_init_partial_forms():
    from strapdown.io.trajectory_csv import INIT_FIELDS, parse_init, parse_init_partial
    assert parse_init_partial("auto") == {k: None for k in INIT_FIELDS}
    assert parse_init_partial(" AUTO ") == {k: None for k in INIT_FIELDS}
    p = parse_init_partial("44.23,-76.49,90,,,,,,")
    assert (p["lat"], p["lon"], p["alt"]) == (44.23, -76.49, 90.0)
    assert all(p[k] is None for k in INIT_FIELDS[3:])
    p = parse_init_partial(",,,,,,0, 0 ,")
    assert p["roll"] == 0.0 and p["pitch"] == 0.0 and p["heading"] is None and p["lat"] is None
    full = "45,7,300,1,2,3,4,5,6"
    assert parse_init_partial(full) == parse_init(full)


def test_parse_init_partial_errors():
    import pytest as _pt

    from strapdown.errors import InputError
    from strapdown.io.trajectory_csv import parse_init, parse_init_partial
    with _pt.raises(InputError, match="expected 'auto' or 9 comma-separated fields; *|got 2"):
        parse_init_partial("1,2")
    with _pt.raises(InputError, match=r"field 8 \(pitch\): 95 deg is outside"):
        parse_init_partial(",,,,,,0,95,")
    with _pt.raises(InputError, match=r"field 1 \(lat\): 'x' is not a number"):
        parse_init_partial("x,,,,,,,,")
    with _pt.raises(InputError, match="not finite"):
        parse_init_partial(",,,inf,,,,,")
    with _pt.raises(InputError, match="field 4 \\(VN\\): empty"):     # strict form unchanged
        parse_init("1,2,3,,5,6,7,8,9")


def test_time_scale_survives_a_write_read_cycle(tmp_path):
    """The '# time_origin:' line records the time scale of t (so that a later conversion to
    GPS week/second or UTC is right); without attrs no line is written."""
    from strapdown.io.gnss_csv import read_gnss, write_gnss
    from strapdown.io.trajectory_csv import read_trajectory, write_trajectory
    from strapdown.mechanization.navigator import initial_row
    traj = initial_row({"lat": 45.0, "lon": 7.0, "alt": 100.0, "VN": 0.0, "VE": 0.0,
                        "VD": 0.0, "roll": 0.0, "pitch": 0.0, "heading": 10.0}, 408639.749)
    traj.attrs.update(time_origin="week", gps_week=2381)
    write_trajectory(traj, tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_text().startswith("# time_origin: week, gps_week: 2381\n")
    back = read_trajectory(tmp_path / "t.csv")
    assert back.attrs["time_origin"] == "week" and back.attrs["gps_week"] == 2381
    fixes = traj[["lat", "lon", "alt"]].copy()
    fixes.attrs.update(time_origin="unix")
    write_gnss(fixes, tmp_path / "g.csv")
    assert read_gnss(tmp_path / "g.csv").attrs["time_origin"] == "unix"
    traj.attrs.clear()
    write_trajectory(traj, tmp_path / "u.csv")
    assert "time_origin" not in read_trajectory(tmp_path / "u.csv").attrs
