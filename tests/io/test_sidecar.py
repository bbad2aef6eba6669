"""The innovations sidecar of ``strapdown navigate --gnss`` reads back with the package."""
import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.errors import InputError
from strapdown.io._csv import read_csv_columns
from strapdown.io.gnss_csv import read_gnss, write_gnss
from strapdown.io.imu_csv import write_imu
from strapdown.io.sidecar import INNOVATION_COLUMNS, read_innovations
from strapdown.motion.aiding import simulate_baro, simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start

CONFIG = """
[integration]
filter = "kf"
arw = "0.15 deg/sqrt(h)"
vrw = "0.07 m/s/sqrt(h)"
gyro_bias_instability = "1 deg/h"
accel_bias_instability = "0.1 mg"
sigma_pos = "5 m"
sigma_vel = "0.5 m/s"
sigma_att = ["0.5 deg", "0.5 deg", "2 deg"]
sigma_gyro_bias = "3 deg/h"
sigma_accel_bias = "2 mg"
lever_arm = ["0 m", "0 m", "0 m"]
"""
COLS = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]


@pytest.fixture(scope="module")
def sidecar(tmp_path_factory):
    d = tmp_path_factory.mktemp("sidecar")
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0),
                   [Hold(duration=3.0), Accelerate(speed=5.0, duration=3.0),
                    Cruise(duration=4.0)], vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * 100)) / 100.0
    write_imu(prof.imu_increments(t), d / "imu.csv")
    truth = prof.trajectory(t[::10])
    gnss = simulate_gnss(truth, {"rate": 1.0, "sigma_horizontal": 1.0, "sigma_vertical": 2.0,
                                 "velocity": False}, np.random.default_rng(1))
    write_gnss(gnss[(gnss.index > t[0]) & (gnss.index <= t[-1])], d / "gnss.csv")
    baro = simulate_baro(truth, {"rate": 2.0}, np.random.default_rng(2))
    baro[(baro.index > t[0]) & (baro.index <= t[-1])].reset_index().to_csv(
        d / "baro.csv", index=False)
    (d / "nav.toml").write_text(CONFIG)
    pva = prof.pva(t[0])
    out = d / "nav.csv"
    res = CliRunner().invoke(app, ["navigate", "--imu", str(d / "imu.csv"), "--gnss",
                                   str(d / "gnss.csv"), "--baro", str(d / "baro.csv"),
                                   "--config", str(d / "nav.toml"), "--out", str(out),
                                   "--init", ",".join(repr(float(pva[c])) for c in COLS)])
    assert res.exit_code == 0, res.output
    return d / "nav_innovations.csv"


def test_innovations_sidecar_reads_back(sidecar):
    inn = read_innovations(sidecar)
    assert list(inn.columns) == INNOVATION_COLUMNS
    # an independent parse of the same text (pandas) gives the same numbers and NaN
    raw = pd.read_csv(sidecar, comment="#")
    assert len(inn) == len(raw) and set(inn["type"]) >= {"gnss_pos", "baro"}
    for c in INNOVATION_COLUMNS[4:]:
        np.testing.assert_array_equal(inn[c].to_numpy(), raw[c].to_numpy(float))
    assert inn["accepted"].dtype == bool and inn["row"].dtype == np.int64
    # 1-D barometric height: only the first component applies; 3-D fixes: all three
    baro = inn[inn["type"] == "baro"]
    assert np.isfinite(baro[["nu_1", "s_1", "nnu_1"]].to_numpy()).all()
    assert np.isnan(baro[["nu_2", "nu_3", "s_2", "s_3", "nnu_2", "nnu_3"]].to_numpy()).all()
    pos = inn[inn["type"] == "gnss_pos"]
    assert np.isfinite(pos[INNOVATION_COLUMNS[6:]].to_numpy()).all()
    np.testing.assert_allclose(baro["nnu_1"], baro["nu_1"] / baro["s_1"], rtol=1e-12)


def test_generic_reader_declares_not_applicable_columns(sidecar):
    cols = ["nu_1", "nu_2", "nu_3"]
    with pytest.raises(InputError, match="column 'nu_2'.*nan"):
        read_csv_columns(sidecar, ["t"], cols)           # NaN stays an error by default
    data, _ = read_csv_columns(sidecar, ["t"], cols, not_applicable=cols)
    assert np.isnan(data["nu_2"]).any() and np.isfinite(data["nu_1"]).all()


def test_nan_still_rejected_in_inputs_and_inf_in_sidecar(sidecar, tmp_path):
    # GNSS input: a nan sigma is an error naming file, line and column
    bad = tmp_path / "gnss.csv"
    bad.write_text("t,lat,lon,alt,sigma_n,sigma_e,sigma_d\n1,45,7,300,nan,1,2\n")
    with pytest.raises(InputError, match="line 2, column 'sigma_n'"):
        read_gnss(bad)
    # an infinite component of the sidecar is not "not applicable"
    text = sidecar.read_text().splitlines()
    head = text[0].split(",")
    k = head.index("nu_2")
    row = next(i for i, ln in enumerate(text) if ",baro," in ln)
    cells = text[row].split(",")
    cells[k] = "inf"
    text[row] = ",".join(cells)
    broken = tmp_path / "inn.csv"
    broken.write_text("\n".join(text) + "\n")
    with pytest.raises(InputError, match=f"line {row + 1}, column 'nu_2': infinite"):
        read_innovations(broken)
