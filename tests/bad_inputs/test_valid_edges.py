"""Valid edge inputs that must work: exit 0 and the output written.

The supported variants are the documented ones (``/work/shared/ARCHITECTURE.md``: header
row, extra columns ignored, ``#`` comment lines; ``strapdown navigate --help``: CSV or
Parquet, KF-GINS text, PSINS, headerless with ``--columns``, ``--time-unit``; output format
by extension). Known defects: ``known.py`` (``valid/...`` ids).
"""
from __future__ import annotations

import io

import pandas as pd
import pytest

from . import corrupt as C
from .harness import invoke, write_files, Case
from .known import KNOWN_FAILURES

INIT = "50.45,30.52,180,0,0,0,0,0,30"
NAV = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out", "{d}/out.csv"]
AIDED = NAV + ["--gnss", "{d}/gnss.csv"]


def _imu(b):
    return b.imu_inc


def _crlf(text):
    return text.replace("\n", "\r\n")


def _bom(text):
    return "\ufeff" + text


def _comments(text):
    lines = text.splitlines()
    return "\n".join(["# IMU record", "# written by hand"] + lines[:5] + ["# a comment"]
                     + lines[5:]) + "\n"


def _extra_col(text):
    lines = text.splitlines()
    return "\n".join([lines[0] + ",temperature"] + [ln + ",21.5" for ln in lines[1:]]) + "\n"


def _time_scale(text, k):
    return C.map_column(text, "t", lambda v: round(v * k, 6))


def _single_fix(text):
    return C.keep_lines(text, 2)


def _gnss_no_sigma(text):
    df = pd.read_csv(io.StringIO(text))
    return df[["t", "lat", "lon", "alt"]].to_csv(index=False, float_format="%.17g")


def _renamed(text):
    return C.rename(text, {"t": "time", "dtheta_x": "ax_x"})


def _quoted_header(text):
    lines = text.splitlines()
    lines[0] = ",".join(f'"{c}"' for c in lines[0].split(","))
    return "\n".join(lines) + "\n"


def _trailing_blank(text):
    return text + "\n\n"


EDGES = [
    # (id, argv, files, output that must exist)
    ("imu_crlf", NAV, {"imu.csv": lambda b: _crlf(b.imu_inc)}, "out.csv"),
    ("imu_utf8_bom", NAV, {"imu.csv": lambda b: _bom(b.imu_inc)}, "out.csv"),
    ("imu_bom_and_crlf", NAV, {"imu.csv": lambda b: _bom(_crlf(b.imu_inc))}, "out.csv"),
    ("imu_comment_lines", NAV, {"imu.csv": lambda b: _comments(b.imu_inc)}, "out.csv"),
    ("imu_extra_unused_column", NAV, {"imu.csv": lambda b: _extra_col(b.imu_inc)}, "out.csv"),
    ("imu_rates", NAV, {"imu.csv": lambda b: b.imu_rates}, "out.csv"),
    ("imu_trailing_blank_lines", NAV, {"imu.csv": lambda b: _trailing_blank(b.imu_inc)},
     "out.csv"),
    ("imu_quoted_header", NAV, {"imu.csv": lambda b: _quoted_header(b.imu_inc)}, "out.csv"),
    ("imu_time_ms", NAV + ["--time-unit", "ms"],
     {"imu.csv": lambda b: _time_scale(b.imu_inc, 1e3)}, "out.csv"),
    ("imu_time_us", NAV + ["--time-unit", "us"],
     {"imu.csv": lambda b: _time_scale(b.imu_inc, 1e6)}, "out.csv"),
    ("imu_columns_rename", NAV + ["--columns", "t=time,dtheta_x=ax_x"],
     {"imu.csv": lambda b: _renamed(b.imu_inc)}, "out.csv"),
    ("imu_parquet", ["navigate", "--imu", "{d}/imu.parquet", "--init", INIT, "--out",
                     "{d}/out.csv"], {"imu.parquet": lambda b: b.imu_parquet}, "out.csv"),
    ("imu_kfgins_text", ["navigate", "--imu", "{d}/imu.txt", "--init", INIT, "--out",
                         "{d}/out.csv"], {"imu.txt": lambda b: b.imu_kfgins}, "out.csv"),
    ("imu_headerless_columns", ["navigate", "--imu", "{d}/imu.txt", "--init", INIT, "--out",
                                "{d}/out.csv", "--columns",
                                "t,accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z"],
     {"imu.txt": lambda b: b.imu_headerless}, "out.csv"),
    ("imu_psins_convert", ["convert", "{d}/log.imu", "{d}/out.csv", "--what", "imu"],
     {"log.imu": lambda b: b.imu_psins}, "out.csv"),
    ("imu_mounting_identity", NAV + ["--mounting", "0,0,0"], {"imu.csv": _imu}, "out.csv"),
    ("imu_axes_frd_explicit", NAV + ["--imu-axes", "FRD"], {"imu.csv": _imu}, "out.csv"),
    ("out_parquet", NAV[:-1] + ["{d}/out.parquet"], {"imu.csv": _imu}, "out.parquet"),
    ("out_kml", NAV[:-1] + ["{d}/out.kml"], {"imu.csv": _imu}, "out.kml"),
    ("out_gpx", NAV[:-1] + ["{d}/out.gpx"], {"imu.csv": _imu}, "out.gpx"),
    ("out_geojson", NAV[:-1] + ["{d}/out.geojson"], {"imu.csv": _imu}, "out.geojson"),
    ("out_pos", NAV[:-1] + ["{d}/out.pos"], {"imu.csv": _imu}, "out.pos"),
    ("out_nav", NAV[:-1] + ["{d}/out.nav"], {"imu.csv": _imu}, "out.nav"),
    ("gnss_single_row", AIDED, {"imu.csv": _imu, "gnss.csv": lambda b: _single_fix(b.gnss)},
     "out.csv"),
    ("gnss_crlf_bom", AIDED, {"imu.csv": _imu, "gnss.csv": lambda b: _bom(_crlf(b.gnss))},
     "out.csv"),
    ("gnss_without_sigma_columns", AIDED + ["--config", "{d}/nav.toml"],
     {"imu.csv": _imu, "gnss.csv": lambda b: _gnss_no_sigma(b.gnss),
      "nav.toml": '[integration]\ngnss_sigma_horizontal = "2 m"\ngnss_sigma_vertical = "4 m"\n'},
     "out.csv"),
    ("gnss_single_row_convert", ["convert", "{d}/gnss.csv", "{d}/out.pos", "--what", "gnss"],
     {"gnss.csv": lambda b: _single_fix(b.gnss)}, "out.pos"),
    ("gnss_extra_column", AIDED, {"imu.csv": _imu, "gnss.csv": lambda b: _extra_col(b.gnss)},
     "out.csv"),
    ("gnss_comment_lines", AIDED, {"imu.csv": _imu, "gnss.csv": lambda b: _comments(b.gnss)},
     "out.csv"),
    ("gnss_parquet", NAV + ["--gnss", "{d}/gnss.parquet"],
     {"imu.csv": _imu, "gnss.parquet": lambda b: b.parquet_of(b.gnss)}, "out.csv"),
    ("gnss_rtklib_pos", NAV + ["--gnss", "{d}/gnss.pos"],
     {"imu.csv": _imu, "gnss.pos": lambda b: b.gnss_pos}, "out.csv"),
    ("gnss_nmea_convert", ["convert", "{d}/gnss.nmea", "{d}/out.csv", "--what", "gnss"],
     {"gnss.nmea": lambda b: b.gnss_nmea}, "out.csv"),
    ("gnss_to_kml", ["convert", "{d}/gnss.csv", "{d}/out.kml", "--what", "gnss"],
     {"gnss.csv": lambda b: b.gnss}, "out.kml"),
    ("scenario_crlf_budget", ["budget", "{d}/sc.toml", "--json"],
     {"sc.toml": lambda b: _crlf(b.scenario)}, None),
    ("config_crlf_navigate", NAV + ["--config", "{d}/nav.toml"],
     {"imu.csv": _imu, "nav.toml": lambda b: _crlf(b.nav_toml)}, "out.csv"),
]


def _param(e):
    cid = f"valid/{e[0]}"
    marks = ()
    if cid in KNOWN_FAILURES:
        marks = (pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[cid]),)
    return pytest.param(*e, id=cid, marks=marks)


def run_edge(name, argv, files, output, tmp_path, bases):
    folder = tmp_path / "case"
    folder.mkdir()
    write_files(Case(name, argv, files), folder, bases)
    result, _ = invoke(argv, folder)
    exc = result.exception
    assert exc is None or isinstance(exc, SystemExit), repr(exc)
    assert result.exit_code == 0, f"exit {result.exit_code}: {result.stderr[-800:]}"
    if output is not None:
        out = folder / output
        assert out.is_file() and out.stat().st_size > 0, f"{output} not written"
    return result


@pytest.mark.parametrize("name,argv,files,output", [_param(e) for e in EDGES])
def test_valid_edge(name, argv, files, output, tmp_path, bases):
    run_edge(name, argv, files, output, tmp_path, bases)
