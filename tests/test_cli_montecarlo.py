"""``strapdown montecarlo`` through the command line, on a real Dask LocalCluster."""
from __future__ import annotations

import json

import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app


TOML = """
seed = 5
[run]
rate = "100 Hz"
[trajectory]
vehicle = "car"
start = {lat = "50 deg", lon = "30 deg", alt = "150 m", heading = "0 deg"}
[[trajectory.segments]]
type = "hold"
duration = "10 s"
[[trajectory.segments]]
type = "accelerate"
speed = "10 m/s"
duration = "15 s"
[imu]
preset = "stim300"
gyro = {bandwidth = false}
accel = {bandwidth = false}
[gnss]
rate = "1 Hz"
sigma_horizontal = "1.5 m"
sigma_vertical = "3 m"
sigma_velocity = "0.05 m/s"
[integration]
filter = "kf"
states = 15
"""


@pytest.fixture()
def scenario(tmp_path):
    p = tmp_path / "sc.toml"
    p.write_text(TOML)
    return p


def test_cli_serial_and_dask_scheduler(scenario, tmp_path):
    distributed = pytest.importorskip("distributed")
    r = CliRunner().invoke(app, ["montecarlo", str(scenario), "-n", "3", "--executor",
                                 "serial", "--out", str(tmp_path / "a"), "--json"])
    assert r.exit_code == 0, r.output
    res = json.loads(r.stdout)
    assert res["n"] == 3 and res["seed"] == 5 and res["executed"] == 3
    assert "horizontal_rms_m" in res["ensemble"]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        r = CliRunner().invoke(app, ["montecarlo", str(scenario), "-n", "3", "--scheduler",
                                     cluster.scheduler_address, "--out", str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    assert "Monte Carlo: 3 runs" in r.stdout
    for name in ("summary.parquet", "ensemble.parquet"):
        pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "a" / name),
                                      pd.read_parquet(tmp_path / "b" / name), check_exact=True)
    # resume: nothing left to do
    r = CliRunner().invoke(app, ["montecarlo", str(scenario), "-n", "3", "--executor", "serial",
                                 "--out", str(tmp_path / "a"), "--resume", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["executed"] == 0


def test_cli_bad_integration_key(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(TOML + "bogus = 1\n")
    r = CliRunner().invoke(app, ["montecarlo", str(p), "-n", "1", "--executor", "serial",
                                 "--out", str(tmp_path / "o")])
    assert r.exit_code == 2 and "integration.bogus" in r.output


def test_cli_bad_workers_leaves_nothing(scenario, tmp_path):
    out = tmp_path / "w"
    r = CliRunner().invoke(app, ["montecarlo", str(scenario), "-n", "2", "--workers", "-1",
                                 "--out", str(out)])
    assert r.exit_code == 2
    assert r.output.strip() == ("error: option '--workers': expected a number of worker "
                                "processes >= 1, got -1")
    assert not out.exists()


def test_cli_baro_odometer_scenario_and_corrupt_resume(scenario, tmp_path):
    """A scenario with [baro] and [odometer] runs (each sensor its own stream); --resume on
    a corrupt folder is one line naming the file, and leaves the folder unchanged."""
    p = tmp_path / "aided.toml"
    p.write_text(TOML.replace("[integration]", '[baro]\nrate = "1 Hz"\n[odometer]\n'
                              'rate = "1 Hz"\nsigma = "0.05 m/s"\n[integration]'))
    out = tmp_path / "a"
    r = CliRunner().invoke(app, ["montecarlo", str(p), "-n", "2", "--executor", "serial",
                                 "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["executed"] == 2
    (out / "runs" / "run_000001.parquet").write_bytes(b"PAR1 x")
    names = sorted(q.name for q in out.rglob("*"))
    r = CliRunner().invoke(app, ["montecarlo", str(p), "-n", "3", "--executor", "serial",
                                 "--out", str(out), "--resume"])
    assert r.exit_code == 2
    assert r.output.strip() == (f"error: {out / 'runs' / 'run_000001.parquet'}: corrupt run "
                                "file; delete it or run without --resume")
    assert sorted(q.name for q in out.rglob("*")) == names
