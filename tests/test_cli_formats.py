"""A newcomer's own files through the command line: the walk's raw IMU log with its time
tags and the three GNSS forms of the same receiver, and Parquet from simulate."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from strapdown.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]
WALK = ROOT.parent / "shared" / "data" / "rtklib-walk"
IMU_DECL = ["--columns", "accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z,counter",
            "--gyro-unit", "deg/s", "--accel-unit", "g", "--mounting", "180,0,-90"]


@pytest.mark.skipif(not (WALK / "imu_1730.csv.tag").is_file(), reason="rtklib-walk not found")
@pytest.mark.parametrize("gnss", [["gnss_1730.ubx"], ["gnss_1730.ubx", "--gnss-format", "nmea"],
                                  ["gnss_1730_sf.pos"]])
def test_walk_end_to_end(tmp_path, gnss):
    from lxml import etree
    out = tmp_path / "walk.kml"
    args = ["navigate", "--imu", str(WALK / "imu_1730.csv"), *IMU_DECL,
            "--gnss", str(WALK / gnss[0]), *gnss[1:], "--out", str(out),
            "--report", str(tmp_path / "walk"), "--json"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["gnss_epochs"] == 536 and s["gnss_epochs_used"] >= 500
    assert s["health"]["status"] in ("ok", "degraded") and s["init"]["method"] != "given"
    root = etree.parse(str(out)).getroot()
    coords = root.find(".//{http://www.opengis.net/kml/2.2}LineString/"
                       "{http://www.opengis.net/kml/2.2}coordinates").text.split()
    assert len(coords) == s["rows"]
    lon, lat, _ = map(float, coords[-1].split(","))
    assert abs(lat - 40.0967) < 1e-3 and abs(lon + 105.1472) < 1e-3
    assert (tmp_path / "walk" / "index.html").is_file()
    assert (tmp_path / "walk_sensor_errors.csv").is_file()


@pytest.mark.skipif(not (WALK / "imu_1730.csv.tag").is_file(), reason="rtklib-walk not found")
def test_raw_log_without_declarations_says_what_is_missing(tmp_path):
    res = runner.invoke(app, ["navigate", "--imu", str(WALK / "imu_1730.csv"), "--gnss",
                              str(WALK / "gnss_1730_sf.pos"), "--out", str(tmp_path / "o.csv")])
    assert res.exit_code == 2 and "--columns" in res.output
    assert len(res.output.strip().splitlines()) == 1
    res = runner.invoke(app, ["navigate", "--imu", str(WALK / "gnss_1730.ubx"), "--gnss",
                              str(WALK / "gnss_1730_sf.pos"), "--out", str(tmp_path / "o.csv")])
    assert res.exit_code == 2 and len(res.output) < 300, res.output
    assert not (tmp_path / "o.csv").exists()


def test_parquet_from_simulate_everywhere(tmp_path):
    pytest.importorskip("pyarrow")
    text = (ROOT / "examples" / "scenarios" / "static.toml").read_text()
    text = re.sub(r"(\[run\][^\[]*)", lambda m: m.group(1).rstrip() + '\nformat = "parquet"\n\n',
                  text, count=1)
    scen = tmp_path / "s.toml"
    scen.write_text(text)
    res = runner.invoke(app, ["simulate", str(scen), "--out", str(tmp_path / "sim")])
    assert res.exit_code == 0, res.output
    imu = tmp_path / "sim" / "imu.parquet"
    assert imu.is_file()
    res = runner.invoke(app, ["allan", str(imu), "--json"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["align", "--imu", str(imu), "--lat", "45", "--json"])
    assert res.exit_code in (0, 3), res.output
    assert "Traceback" not in res.output


@pytest.mark.skipif(not (WALK / "imu_1730.csv.tag").is_file(), reason="rtklib-walk not found")
def test_nmea_without_date_needs_gnss_date(tmp_path):
    """GGA carries no date: the error names --gnss-date, which is then used."""
    body = "GPGGA,173021.75,4005.80150,N,10508.83000,W,4,12,0.6,1601.4,M,-21.4,M,,"
    check = 0
    for ch in body.encode():
        check ^= ch
    nmea = tmp_path / "gga.nmea"
    nmea.write_text(f"${body}*{check:02X}\r\n")
    base = ["navigate", "--imu", str(WALK / "imu_1730.csv"), *IMU_DECL, "--gnss", str(nmea),
            "--out", str(tmp_path / "o.csv")]
    res = runner.invoke(app, base)
    assert res.exit_code == 2 and "--gnss-date" in res.output, res.output
    res = runner.invoke(app, base + ["--gnss-date", "2025-08-28"])
    assert res.exit_code == 2 and "no date" not in res.output, res.output
