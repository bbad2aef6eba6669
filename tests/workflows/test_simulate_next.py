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
