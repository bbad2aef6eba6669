"""Bad-input round 2: non-UTF-8 CSV cells, non-UTF-8 TOML/JSON files, output paths.

The expected line and column of every decode error is where the test itself put the
byte (not what the reader reports); the expected files and messages follow from the
command-line contract (``/work/shared/ARCHITECTURE.md``): the file, ``line N`` and the
column, or the option, and nothing left behind.
"""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from strapdown.config import ConfigError
from strapdown.errors import InputError, OptionError

HEADER = "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z"


def _rows(n: int) -> list[str]:
    return [f"{0.01 * k:.2f},0.001,0.002,0.003,0.1,0.2,-9.8" for k in range(n)]


def _with_byte(lines: list[str], line: int, field: int, byte: bytes) -> bytes:
    """``lines`` (1-based ``line``) with ``byte`` appended to field ``field`` (0-based)."""
    out = [ln.encode("ascii") for ln in lines]
    parts = out[line - 1].split(b",")
    parts[field] += byte
    out[line - 1] = b",".join(parts)
    return b"\n".join(out) + b"\n"


# ------------------------------------------------------------------ CSV decode errors
@pytest.mark.parametrize("line,field", [(2, 0), (9, 3), (40, 6)])
def test_latin1_cell_names_its_line_and_column(tmp_path, line, field):
    from strapdown.io._csv import read_csv_columns
    lines = [HEADER, *_rows(60)]
    path = tmp_path / "imu.csv"
    path.write_bytes(_with_byte(lines, line, field, b"\xb0"))       # Latin-1 degree sign
    with pytest.raises(InputError) as info:
        read_csv_columns(path, HEADER.split(","))
    err = info.value
    assert (err.file, err.row, err.column) == (str(path), line, HEADER.split(",")[field])
    assert "0xB0" in str(err) and "UTF-8" in str(err)


def test_decode_error_skips_comment_lines_and_counts_them(tmp_path):
    """A non-UTF-8 comment is read leniently; the bad data cell after it is found at its
    own line, comment and blank lines counted."""
    from strapdown.io._csv import read_csv_columns
    rows = _rows(10)
    lines = ["# caf? written on a Latin-1 system", HEADER, *rows[:5], "", "# note", *rows[5:]]
    lines[10] = lines[10].replace(",0.001,", ",0.001\xb5,", 1)    # line 11, gyro_x
    raw = "\n".join(lines).encode("latin-1").replace(b"caf?", b"caf\xe9")   # Latin-1 bytes
    path = tmp_path / "imu.csv"
    path.write_bytes(raw)
    with pytest.raises(InputError) as info:
        read_csv_columns(path, HEADER.split(","))
    assert (info.value.row, info.value.column) == (11, "gyro_x")


def test_decode_error_in_a_quoted_file(tmp_path):
    from strapdown.io._csv import read_csv_columns
    lines = ['"t","gyro_x","note"', *[f'{k},0.5,"a,b"' for k in range(6)]]
    path = tmp_path / "q.csv"
    path.write_bytes(_with_byte(lines, 5, 3, b"\xff"))   # field 3 of 'k,0.5,"a,b"' = note
    with pytest.raises(InputError) as info:
        read_csv_columns(path, ["t", "gyro_x"], ["note"])
    assert (info.value.row, info.value.column) == (5, "note")


# ------------------------------------------------------------------ TOML / JSON reads
def test_calibration_toml_not_utf8_names_the_file(tmp_path):
    from strapdown.calibration.model import load_calibration
    path = tmp_path / "cal.toml"
    path.write_bytes(b"[gyro]\n# r\xe9sum\xe9\nbias = [0, 0, 0]\n")
    with pytest.raises(ConfigError) as info:
        load_calibration(path)
    assert info.value.file == str(path) and "UTF-8" in str(info.value)


def test_sensor_model_and_profile_not_utf8_name_the_file(tmp_path):
    from strapdown.estimation.sensor_noise import noise_from_file
    from strapdown.motion.profile import load_profile
    path = tmp_path / "model.toml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    for read in (noise_from_file, load_profile):
        with pytest.raises(ConfigError) as info:
            read(path)
        assert info.value.file == str(path)


def test_learned_model_header_errors_name_the_file(tmp_path):
    from strapdown.diagnostics.learned import _read_header
    path = tmp_path / "m.pkl.json"
    path.write_bytes(b'{"axes": "\xe9"}')
    with pytest.raises(ConfigError) as info:
        _read_header(path)
    assert info.value.file == str(path)
    path.write_text('{"axes": [1,\n 2,,]}')
    with pytest.raises(ConfigError) as info:
        _read_header(path)
    assert (info.value.file, info.value.row) == (str(path), 2)
    path.write_text(json.dumps([1, 2]))
    with pytest.raises(ConfigError, match="JSON object"):
        _read_header(path)


# ------------------------------------------------------------------ output paths
def test_check_output_path(tmp_path):
    from strapdown.io.atomic import PLOT_SUFFIXES, check_output_path
    (tmp_path / "dir").mkdir()
    src = tmp_path / "imu.csv"
    src.write_text("t\n0\n")
    ok = tmp_path / "fig.PNG"
    check_output_path(ok, "--plot", suffixes=PLOT_SUFFIXES)          # case-insensitive
    check_output_path(None, "--plot")
    cases = [(tmp_path / "dir", "is a folder"),
             (tmp_path / "nope" / "f.png", "does not exist"),
             (tmp_path / "f.jpg", "unsupported extension '.jpg'"),
             (tmp_path / "f", "no extension"),
             (src.with_suffix(".png").parent / "imu.csv", "unsupported extension")]
    for path, why in cases:
        with pytest.raises(OptionError, match=why) as info:
            check_output_path(path, "--plot", suffixes=PLOT_SUFFIXES, inputs=[src])
        assert info.value.column == "--plot"
    with pytest.raises(OptionError, match="is an input file") as info:
        check_output_path(src, "--out", inputs=[None, src])
    assert info.value.column == "--out"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir", "imu.csv"]


def test_save_figure_is_atomic_and_of_its_format(tmp_path):
    from matplotlib.figure import Figure

    from strapdown.io.atomic import save_figure
    fig = Figure()
    fig.add_subplot(1, 1, 1).plot([0, 1], [1, 0])
    magic = {".png": b"\x89PNG\r\n\x1a\n", ".pdf": b"%PDF-", ".svg": b"<?xml"}
    for ext, head in magic.items():
        target = tmp_path / f"f{ext}"
        assert save_figure(fig, target) == str(target)
        assert target.read_bytes().startswith(head)
    (tmp_path / "d.png").mkdir()
    with pytest.raises(OptionError, match="is a folder"):
        save_figure(fig, tmp_path / "d.png")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.png", "f.pdf", "f.png", "f.svg"]


def test_atomic_text_on_a_folder_names_the_target(tmp_path):
    from strapdown.io._csv_write import atomic_text
    target = tmp_path / "out.csv"
    target.mkdir()
    with pytest.raises(InputError) as info:
        with atomic_text(target) as fh:
            fh.write("t\n0\n")
    assert info.value.file == str(target) and ".tmp" not in str(info.value)
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]        # no temporary left


def test_resume_refuses_a_foreign_folder(tmp_path):
    from strapdown.workflows.montecarlo import check_resume_folder
    check_resume_folder(tmp_path / "new")                 # a new ensemble
    (tmp_path / "empty").mkdir()
    check_resume_folder(tmp_path / "empty")
    mc = tmp_path / "mc"
    (mc / "runs").mkdir(parents=True)
    (mc / "montecarlo.json").write_text("{}")
    check_resume_folder(mc)                               # run_montecarlo checks the rest
    foreign = tmp_path / "photos"
    foreign.mkdir()
    (foreign / "a.jpg").write_bytes(b"x")
    with pytest.raises(InputError, match="not a strapdown Monte Carlo folder") as info:
        check_resume_folder(foreign)
    assert info.value.file == str(foreign) and "a.jpg" in str(info.value)


# ------------------------------------------------------------------ aiding σ of zero
def _gnss(**keys):
    from strapdown.motion.aiding_config import validate_aiding
    return validate_aiding({"gnss": {"rate": "1 Hz", **keys}}, "sc.toml")


@pytest.mark.parametrize("keys,key", [
    ({"sigma_horizontal": "0 m"}, "gnss.sigma_horizontal"),
    ({"sigma_vertical": "0 m"}, "gnss.sigma_vertical"),
    ({"sigma_velocity": "0 m/s"}, "gnss.sigma_velocity"),
    ({"sigma_velocity_vertical": "0 m/s"}, "gnss.sigma_velocity_vertical")])
def test_zero_sigma_is_refused_where_it_is_written(keys, key):
    from strapdown.workflows.simulate import check_aiding_sigma
    with pytest.raises(ConfigError) as info:
        check_aiding_sigma(_gnss(**keys), "sc.toml")
    assert (info.value.file, info.value.key) == ("sc.toml", key)


def test_zero_white_sigma_is_legal_with_a_gauss_markov_part_or_without_sigma_columns():
    from strapdown.workflows.simulate import check_aiding_sigma
    # total sigma = sqrt(0^2 + 1^2) = 1 m > 0: the columns carry 1 m
    check_aiding_sigma(_gnss(sigma_horizontal="0 m",
                             gauss_markov={"sigma_horizontal": "1 m"}), "sc.toml")
    exact = _gnss(sigma_horizontal="0 m", sigma_vertical="0 m", report_sigma=False)
    check_aiding_sigma(exact, "sc.toml")                  # simulate: exact fixes, no σ column
    with pytest.raises(ConfigError, match="Monte Carlo filter"):
        check_aiding_sigma(exact, "sc.toml", filtering=True)


# ------------------------------------------------------------------ one GNSS fix
def test_one_fix_with_velocity_is_a_track_of_one_epoch():
    from strapdown.alignment.inmotion import gnss_track
    one = pd.DataFrame({"t": [3.0], "lat": [50.0], "lon": [30.0], "alt": [100.0],
                        "VN": [3.0], "VE": [4.0], "VD": [0.0]})
    track = gnss_track(one)
    assert track.t.tolist() == [3.0] and track.source == "velocity"
    assert track.speed[0] == pytest.approx(5.0, rel=0, abs=1e-15)     # hypot(3, 4)
    assert track.course[0] == pytest.approx(np.arctan2(4.0, 3.0), abs=1e-15)
    no_vel = one[["t", "lat", "lon", "alt"]].copy()
    no_vel.attrs["source"] = "fixes.csv"
    with pytest.raises(InputError) as info:
        gnss_track(no_vel)
    assert info.value.file == "fixes.csv" and "VN, VE, VD" in str(info.value)


# ------------------------------------------------------------------ datasheet white noise
@pytest.mark.parametrize("key", ["arw", "vrw"])
def test_datasheet_white_noise_of_zero_is_refused(key):
    from strapdown.estimation.sensor_noise_datasheet import noise_from_datasheet
    table = {"arw": "0.15 deg/sqrt(h)", "vrw": "0.07 m/s/sqrt(h)", key: "0 " + (
        "deg/sqrt(h)" if key == "arw" else "m/s/sqrt(h)")}
    with pytest.raises(ConfigError) as info:
        noise_from_datasheet(table, source="ds.toml")
    assert (info.value.file, info.value.key) == ("ds.toml", key)
    # a bias term of 0 stays legal: the sensor has no such error
    noise_from_datasheet({"arw": "0.15 deg/sqrt(h)", "vrw": "0.07 m/s/sqrt(h)",
                          "gyro_bias_instability": "0 deg/h"}, source="ds.toml")
