"""strapdown convert: formats in and out, round trips, refusals."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.io.load import load_gnss, load_trajectory

runner = CliRunner()
WALK = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "rtklib-walk"


def _traj(tmp_path):
    from strapdown.io.trajectory_csv import write_trajectory
    from strapdown.rotation import quat_from_rph
    t = np.arange(0, 20, 0.5) + 63000.0
    h = np.mod(30 + 5 * t, 360)
    q = quat_from_rph(np.radians(2 + 0 * t), np.radians(-1 + 0 * t), np.radians(h))
    import pandas as pd
    df = pd.DataFrame({"lat": 30.5 + 1e-6 * t, "lon": 114.3 + 2e-6 * t, "alt": 20 + 0.01 * t,
                       "VN": 1 + 0 * t, "VE": 2 + 0 * t, "VD": 0 * t, "roll": 2 + 0 * t,
                       "pitch": -1 + 0 * t, "heading": h, "q_w": q[:, 0], "q_x": q[:, 1],
                       "q_y": q[:, 2], "q_z": q[:, 3]}, index=pd.Index(t, name="t"))
    write_trajectory(df, tmp_path / "traj.csv")
    return df


@pytest.mark.parametrize("ext", [".nav", ".parquet", ".pos"])
def test_trajectory_round_trip(tmp_path, ext):
    df = _traj(tmp_path)
    out = tmp_path / f"o{ext}"
    res = runner.invoke(app, ["convert", str(tmp_path / "traj.csv"), str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["rows"] == len(df)
    back = load_gnss(out) if ext == ".pos" else load_trajectory(out)
    assert np.allclose(back["lat"], df["lat"], atol=1e-9)
    assert np.allclose(back["alt"], df["alt"], atol=1e-4)
    if ext != ".pos":
        assert np.allclose(back["heading"], df["heading"], atol=1e-8)


def test_refusals(tmp_path):
    _traj(tmp_path)
    src = tmp_path / "traj.csv"
    res = runner.invoke(app, ["convert", str(src), str(src)])
    assert res.exit_code == 2 and "never overwritten" in res.output
    res = runner.invoke(app, ["convert", str(src), str(tmp_path / "x.docx")])
    assert res.exit_code == 2 and "unknown output format" in res.output
    assert len(res.output.strip().splitlines()) == 1


@pytest.mark.skipif(not (WALK / "gnss_1730.ubx").is_file(), reason="rtklib-walk not found")
@pytest.mark.parametrize("ext", [".kml", ".gpx", ".geojson", ".csv"])
def test_ubx_fixes_to_map_formats(tmp_path, ext):
    out = tmp_path / f"walk{ext}"
    res = runner.invoke(app, ["convert", str(WALK / "gnss_1730.ubx"), str(out), "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["rows"] == 536 and out.stat().st_size > 10_000


def test_kfgins_imu_and_gnss_text_round_trip(tmp_path):
    """Our IMU increments and GNSS fixes to KF-GINS text and back (printed precision)."""
    import pandas as pd
    from strapdown.io.imu_csv import ImuData, write_imu
    from strapdown.io.gnss_csv import write_gnss
    from strapdown.io.load import load_imu
    rng = np.random.default_rng(3)
    t = 300000.0 + np.arange(400) * 0.005
    imu = ImuData(t=t, kind="increments", gyro=1e-4 * rng.standard_normal((400, 3)),
                  accel=np.array([0.0, 0.0, -0.049]) + 1e-4 * rng.standard_normal((400, 3)))
    write_imu(imu, tmp_path / "imu.csv")
    res = runner.invoke(app, ["convert", str(tmp_path / "imu.csv"), str(tmp_path / "imu.txt")])
    assert res.exit_code == 0, res.output
    back = load_imu(tmp_path / "imu.txt")            # detected: KF-GINS IMU text
    assert np.allclose(back.t, t, atol=1e-9)
    assert np.allclose(back.gyro[1:], imu.gyro[1:], rtol=1e-11, atol=1e-20)
    assert np.allclose(back.accel[1:], imu.accel[1:], rtol=1e-11)
    fixes = pd.DataFrame({"lat": 30.5 + 1e-5 * np.arange(10), "lon": 114.3, "alt": 20.0,
                          "sigma_n": 0.5, "sigma_e": 0.5, "sigma_d": 1.0},
                         index=pd.Index(t[:10] * 0 + 300000.0 + np.arange(10), name="t"))
    write_gnss(fixes, tmp_path / "g.csv")
    res = runner.invoke(app, ["convert", str(tmp_path / "g.csv"), str(tmp_path / "g.txt")])
    assert res.exit_code == 0, res.output
    g = load_gnss(tmp_path / "g.txt")                # detected: KF-GINS GNSS text
    assert np.allclose(g["lat"], fixes["lat"], atol=1e-11) and len(g) == 10


def test_kfgins_yaml_to_navigate_settings(tmp_path):
    """A KF-GINS configuration becomes a TOML that navigate loads, and the --init line."""
    from strapdown.workflows.navigate_config import load_navigate_config
    src = tmp_path / "kf-gins.yaml"
    src.write_text("imupath: imu.txt\ngnsspath: gnss.txt\noutputpath: .\nimudatalen: 7\n"
                   "imudatarate: 200\nstarttime: 456300\nendtime: -1\n"
                   "initpos: [30.4447873701, 114.4718632047, 20.899]\n"
                   "initvel: [0.0, 0.0, 0.0]\ninitatt: [0.854, -2.035, 185.702]\n"
                   "imunoise:\n  arw: [0.003, 0.003, 0.003]\n  vrw: [0.03, 0.03, 0.03]\n"
                   "  gbstd: [0.027, 0.027, 0.027]\n  abstd: [15.0, 15.0, 15.0]\n"
                   "  gsstd: [300.0, 300.0, 300.0]\n  asstd: [300.0, 300.0, 300.0]\n"
                   "  corrtime: 4.0\nantlever: [0.136, -0.301, -0.184]\n")
    res = runner.invoke(app, ["convert", str(src), str(tmp_path / "nav.toml"), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["init"].startswith("30.4447873701,114.4718632047,20.899")
    _, integ = load_navigate_config(tmp_path / "nav.toml")
    assert np.allclose(integ["lever_arm"], [0.136, -0.301, -0.184])
    assert integ["arw"] == pytest.approx(np.radians(0.003) / 60.0)      # deg/sqrt(h) -> SI
    res = runner.invoke(app, ["convert", str(src), str(tmp_path / "nav.csv")])
    assert res.exit_code == 2 and ".toml" in res.output
