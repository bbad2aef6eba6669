"""simulate prints the navigate command that matches the scenario, and it runs ok."""
from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from strapdown.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]


def test_simulate_then_navigate(tmp_path):
    text = (ROOT / "examples" / "scenarios" / "car_drive.toml").read_text()
    text = re.sub(r'duration = "(60|90|120) s"', 'duration = "15 s"', text)
    text = text.replace('outages = [["200 s", "230 s"]]', 'outages = [["60 s", "70 s"]]')
    scen = tmp_path / "car.toml"
    scen.write_text(text)
    res = runner.invoke(app, ["simulate", str(scen), "--out", str(tmp_path / "sim")])
    assert res.exit_code == 0, res.output
    line = res.stdout.strip().splitlines()[-1]
    argv = shlex.split(line)
    assert argv[:2] == ["strapdown", "navigate"] and "--init" in argv and "--baro" in argv
    assert "--odometer" not in argv          # its scale-factor error has no filter state
    cfg = (tmp_path / "sim" / "navigate.toml").read_text()
    assert 'imu_model = "scenario.toml"' in cfg and 'lever_arm = ["0.5 m", "0 m", "-1.2 m"]' in cfg
    res = runner.invoke(app, argv[1:] + ["--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["health"]["status"] == "ok", s["health"]["reasons"]
    assert s["metrics"]["pos_horizontal_m"]["rms"] < 1.5 and s["baro_epochs_used"] > 0
    assert (tmp_path / "sim" / "report" / "index.html").is_file()
    assert (tmp_path / "sim" / "navigate_sensor_errors.csv").is_file()


def test_simulate_takes_a_gnss_ins_sim_motion_definition(tmp_path):
    """gnss-ins-sim's CSV, detected by content: 10 s still, 1 m/s^2 for 10 s, 9 deg/s yaw
    for 10 s ends at 10 m/s heading east after 30 s."""
    import pandas as pd
    md = tmp_path / "motion_def.csv"
    md.write_text(
        "ini lat (deg),ini lon (deg),ini alt (m),ini vx_body (m/s),ini vy_body (m/s),"
        "ini vz_body (m/s),ini yaw (deg),ini pitch (deg),ini roll (deg)\n"
        "32,120,0,0,0,0,0,0,0\n"
        "command type,yaw (deg),pitch (deg),roll (deg),vx_body (m/s),vy_body (m/s),"
        "vz_body (m/s),command duration (s),GPS visibility\n"
        "1,0,0,0,0,0,0,10,1\n1,0,0,0,1,0,0,10,1\n1,9,0,0,0,0,0,10,1\n")
    res = runner.invoke(app, ["simulate", str(md), "--out", str(tmp_path / "sim")])
    assert res.exit_code == 0, res.output
    end = pd.read_csv(tmp_path / "sim" / "truth.csv", comment="#").iloc[-1]
    assert end["t"] == 30.0 and abs(end["heading"] - 90.0) < 1e-6
    assert abs(end["VE"] - 10.0) < 1e-9 and abs(end["VN"]) < 1e-9
