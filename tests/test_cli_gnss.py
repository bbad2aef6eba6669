"""``strapdown navigate --gnss``: INS/GNSS integration from the command line.

Data: a short simulated car drive (:class:`strapdown.motion.profile.Profile`),
the HG1700 IMU preset and simulated GNSS fixes; the truth is the analytic
profile trajectory.
"""
import json
import math
from dataclasses import fields

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.estimation.integration import IntegrationConfig
from strapdown.imu import ImuModel
from strapdown.io.gnss_csv import write_gnss
from strapdown.io.imu_csv import write_imu
from strapdown.io.trajectory_csv import write_trajectory
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

runner = CliRunner()
D = math.radians
RATE = 100.0
INIT_COLS = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]
# initial errors: 1 deg heading, 0.2 m/s north velocity, 3 m north position
INIT_ERR = dict(lat=3.0 / 111e3, heading=1.0, VN=0.2)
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
gate_probability = 0.9999
dt_cov = "0.1 s"
"""


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("gnss")
    segs = [Hold(duration=10.0), Accelerate(speed=15.0, duration=10.0), Cruise(duration=20.0),
            Turn(angle=D(90), radius=80.0), Cruise(duration=20.0),
            Turn(angle=D(-90), radius=80.0), Cruise(duration=30.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    cols_g, cols_a = ["dtheta_x", "dtheta_y", "dtheta_z"], ["dv_x", "dv_y", "dv_z"]
    model = ImuModel.from_preset("hg1700", rate=RATE)
    g, a = model.apply(t, inc[cols_g].to_numpy(), inc[cols_a].to_numpy(),
                       rng=np.random.default_rng(7))
    imu = pd.DataFrame(np.hstack([g, a]), columns=cols_g + cols_a, index=pd.Index(t, name="t"))
    write_imu(imu, d / "imu.csv")
    truth = prof.trajectory(t[::10])
    write_trajectory(truth, d / "truth.csv")
    gnss = simulate_gnss(truth, {"rate": 1.0, "sigma_horizontal": 1.0, "sigma_vertical": 2.0,
                                 "velocity": False}, np.random.default_rng(11))
    gnss = gnss[(gnss.index > t[0]) & (gnss.index <= t[-1])]
    write_gnss(gnss[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"]], d / "gnss.csv")
    pva = dict(prof.pva(t[0]))
    for k, v in INIT_ERR.items():
        pva[k] += v
    (d / "nav.toml").write_text(CONFIG)
    return dict(dir=d, t=t, imu=d / "imu.csv", gnss=d / "gnss.csv", truth=d / "truth.csv",
                config=d / "nav.toml", init=",".join(repr(float(pva[c])) for c in INIT_COLS),
                gnss_frame=gnss)


def _run(data, out, *extra):
    args = ["navigate", "--imu", str(data["imu"]), "--init", data["init"], "--out", str(out),
            *extra]
    return runner.invoke(app, args)


@pytest.fixture(scope="module")
def aided(data):
    out = data["dir"] / "aided.csv"
    res = _run(data, out, "--gnss", str(data["gnss"]), "--config", str(data["config"]),
               "--truth", str(data["truth"]), "--json")
    assert res.exit_code == 0, res.output
    return out, json.loads(res.stdout)


def test_aided_beats_free_inertial(data, aided):
    out, s = aided
    res = _run(data, data["dir"] / "free.csv", "--truth", str(data["truth"]), "--json")
    assert res.exit_code == 0, res.output
    free = json.loads(res.stdout)["metrics"]
    m = s["metrics"]
    # free inertial with a 1 deg heading error and 0.2 m/s velocity error drifts by tens of m
    assert free["pos_horizontal_m"]["max"] > 20.0
    assert m["pos_horizontal_m"]["rms"] < 3.0
    assert m["pos_horizontal_m"]["rms"] < free["pos_horizontal_m"]["rms"] / 5
    assert m["vel_horizontal_mps"]["rms"] < free["vel_horizontal_mps"]["rms"]
    # the heading error is observable in the turns: well below the initial 1 deg at the end
    traj = pd.read_csv(out, comment="#")
    assert traj["t"].is_monotonic_increasing and traj["t"].iloc[0] == data["t"][0]


def test_json_summary_and_sidecars(data, aided):
    out, s = aided
    m = s["metrics"]
    for key in ("pos_horizontal_m", "pos_vertical_m", "vel_horizontal_mps", "vel_vertical_mps",
                "heading_deg", "attitude_deg"):
        assert set(m[key]) == {"rms", "max"} and m[key]["max"] >= m[key]["rms"] >= 0
    n_epochs = len(data["gnss_frame"])
    meas = s["measurements"]
    assert meas["accepted"] + meas["rejected"] == n_epochs
    assert meas["accepted"] >= n_epochs - 2
    assert s["filter"] == "kf" and s["states"] == 15 and s["mode"] == "aided"
    # config in catalogue units reached the filter in SI
    assert s["config"]["arw"] == pytest.approx(D(0.15) / 60, rel=1e-12)
    assert s["config"]["vrw"] == pytest.approx(0.07 / 60, rel=1e-12)
    assert s["config"]["sigma_accel_bias"] == pytest.approx(2e-3 * 9.80665, rel=1e-12)
    stem = out.with_suffix("")
    sigma = pd.read_csv(f"{stem}_sigma.csv", comment="#")
    assert len(sigma) == n_epochs and "pos_n" in sigma.columns
    # posterior position sigma below the 1 m GNSS sigma... and above zero
    assert 0 < sigma["pos_n"].iloc[-1] < 1.0
    inn = pd.read_csv(f"{stem}_innovations.csv", comment="#")
    assert len(inn) == n_epochs and set(inn["type"]) == {"gnss_pos"}
    rej = pd.read_csv(f"{stem}_rejected.csv", comment="#")
    assert len(rej) == meas["rejected"]
    # full precision output
    first = open(out).read().splitlines()
    assert any(len(x.split(",")[1]) > 15 for x in first[2:5])


def test_sequential_matches_kf(data, aided):
    out_kf, s_kf = aided
    out = data["dir"] / "seq.csv"
    res = _run(data, out, "--gnss", str(data["gnss"]), "--config", str(data["config"]),
               "--filter", "sequential", "--json")
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["filter"] == "sequential"
    a, b = pd.read_csv(out_kf, comment="#"), pd.read_csv(out, comment="#")
    assert np.array_equal(a["t"], b["t"])
    # same linear update processed scalar by scalar: same estimate to round-off level
    dn = np.radians(a["lat"] - b["lat"]) * 6.37e6
    assert np.max(np.abs(dn)) < 1e-3
    assert np.max(np.abs(a["VN"] - b["VN"])) < 1e-4
    assert s["measurements"]["accepted"] == s_kf["measurements"]["accepted"]


@pytest.mark.parametrize("line, key", [
    ('arw_typo = "0.15 deg/sqrt(h)"', "integration.arw_typo"),
    ("arw = 0.15", "integration.arw"),
    ('vrw = "0.15 deg/sqrt(h)"', "integration.vrw"),
    ('gyro_bias_instability = "0.5 mg"', "integration.gyro_bias_instability"),
    ('lever_arm = ["0 m", "0 m"]', "integration.lever_arm"),
    ('filter = "ukf"', "integration.filter"),
])
def test_config_errors_name_the_key(data, tmp_path, line, key):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(f"[integration]\n{line}\n")
    out = tmp_path / "o.csv"
    res = _run(data, out, "--gnss", str(data["gnss"]), "--config", str(cfg))
    assert res.exit_code != 0
    msg = res.output.strip()
    assert len(msg.splitlines()) == 1, msg
    assert "bad.toml" in msg and key in msg
    assert not out.exists()


def test_gnss_outside_imu_span_dropped_with_note(data, tmp_path):
    """An epoch after the last IMU sample is dropped and counted, not fatal."""
    def edit(lines, h, cols):
        return _set(lines, len(lines) - 1, cols, "t", repr(float(data["t"][-1]) + 5.0))
    late = _bad_gnss(data, tmp_path / "late_gnss.csv", edit)
    out = tmp_path / "o.csv"
    res = _run(data, out, "--gnss", str(late), "--allow-degraded")
    assert res.exit_code == 0, res.output
    assert "1 GNSS epoch(s) outside the IMU time span were dropped" in res.output
    res = _run(data, tmp_path / "j.csv", "--gnss", str(late), "--allow-degraded", "--json")
    assert json.loads(res.stdout)["gnss_outside_imu_span"] == 1


def _bad_gnss(data, path, edit):
    lines = open(data["gnss"]).read().splitlines()
    header = [i for i, x in enumerate(lines) if not x.startswith("#")][0]
    cols = lines[header].split(",")
    lines = edit(lines, header, cols)
    path.write_text("\n".join(lines) + "\n")
    return path


def _set(lines, i, cols, col, value):
    f = lines[i].split(",")
    f[cols.index(col)] = value
    lines[i] = ",".join(f)
    return lines


@pytest.mark.parametrize("case, column", [
    ("order", "t"), ("sigma", "sigma_e"), ("nan", "lat")])
def test_bad_gnss_rows(data, tmp_path, case, column):
    def edit(lines, h, cols):
        r = h + 4          # 4th data row -> file line r + 1
        if case == "order":
            lines[r], lines[r + 1] = lines[r + 1], lines[r]
        elif case == "sigma":
            lines = _set(lines, r, cols, "sigma_e", "0")
        else:
            lines = _set(lines, r, cols, "lat", "nan")
        edit.line = r + 1 + (1 if case == "order" else 0)
        return lines
    bad = _bad_gnss(data, tmp_path / "bad_gnss.csv", edit)
    out = tmp_path / "o.csv"
    res = _run(data, out, "--gnss", str(bad))
    assert res.exit_code != 0
    msg = res.output.strip()
    assert len(msg.splitlines()) == 1, msg
    assert "bad_gnss.csv" in msg and f"line {edit.line}" in msg and column in msg, msg
    assert not out.exists()
    assert not list(tmp_path.glob("o_*.csv"))


def test_smooth_option(data, aided, tmp_path):
    out = tmp_path / "s.csv"
    res = _run(data, out, "--gnss", str(data["gnss"]), "--config", str(data["config"]),
               "--smooth", "--truth", str(data["truth"]), "--json")
    if "smooth" not in {f.name for f in fields(IntegrationConfig)}:
        assert res.exit_code != 0
        assert "not available yet" in res.output
        assert not out.exists()
    else:
        assert res.exit_code == 0, res.output
        s = json.loads(res.stdout)
        assert s["smooth"] is True and s["output"] == "smoothed"
        traj = pd.read_csv(out, comment="#")
        # one row per output row of the forward run (not only the GNSS epochs)
        assert len(traj) == aided[1]["rows"] > 2 * len(data["gnss_frame"])
        sig = pd.read_csv(tmp_path / "s_sigma.csv", comment="#")
        assert len(sig) == len(data["gnss_frame"]) and "pos_n" in sig.columns
        # the smoother uses the later turns: heading well below the initial 1 deg error and
        # below the filtered solution's
        m, mf = s["metrics"], aided[1]["metrics"]
        assert m["heading_deg"]["rms"] < 0.5 < mf["heading_deg"]["rms"]
        assert m["pos_horizontal_m"]["rms"] < mf["pos_horizontal_m"]["rms"]


def test_aided_options_need_gnss(data, tmp_path):
    res = _run(data, tmp_path / "o.csv", "--filter", "kf")
    assert res.exit_code != 0 and "--gnss" in res.output


def test_rates_file_is_converted(data, tmp_path):
    """A rates IMU file (here: the increments / dt, i.e. mean rates) gives an aided solution
    as good as the increments file (trapezoid conversion, second order)."""
    imu = pd.read_csv(data["imu"], comment="#")
    t = imu["t"].to_numpy()
    dt = np.r_[np.nan, np.diff(t)]
    rates = pd.DataFrame({"t": t}).set_index("t")
    for src, dst in zip(["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"],
                        ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]):
        v = imu[src].to_numpy() / dt
        v[0] = v[1]
        rates[dst] = v
    write_imu(rates, tmp_path / "rates.csv")
    res = runner.invoke(app, ["navigate", "--imu", str(tmp_path / "rates.csv"), "--init",
                              data["init"], "--out", str(tmp_path / "r.csv"), "--gnss",
                              str(data["gnss"]), "--config", str(data["config"]), "--truth",
                              str(data["truth"]), "--json"])
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["kind"] == "rates"
    assert s["metrics"]["pos_horizontal_m"]["rms"] < 3.0


def test_gnss_without_sigma_columns(data, tmp_path):
    g = data["gnss_frame"][["lat", "lon", "alt"]]
    write_gnss(g, tmp_path / "nosig.csv")
    out = tmp_path / "o.csv"
    res = _run(data, out, "--gnss", str(tmp_path / "nosig.csv"))
    assert res.exit_code != 0 and "sigma_n" in res.output and not out.exists()
    cfg = tmp_path / "c.toml"
    cfg.write_text('[integration]\ngnss_sigma_horizontal = "1 m"\n'
                   'gnss_sigma_vertical = "200 cm"\n')
    res = _run(data, out, "--gnss", str(tmp_path / "nosig.csv"), "--config", str(cfg), "--json")
    assert res.exit_code == 0, res.output
    sig = pd.read_csv(tmp_path / "o_innovations.csv", comment="#")
    assert len(sig) == len(g)


def test_truth_metrics_known_offset(data, tmp_path):
    """A trajectory equal to the truth shifted 10 m north, 0.5 m/s east, 2 deg in heading,
    on times between the truth samples: the errors are those offsets."""
    from strapdown import rotation as rot
    from strapdown.io.trajectory_csv import read_trajectory
    from strapdown.workflows.truth_metrics import truth_metrics
    truth = read_trajectory(data["truth"])
    ti = truth.index.to_numpy()
    # the truth is sampled at 10 Hz: compare on its own epochs (interpolation exact there)
    est = truth.iloc[5:-5].copy()
    lat = np.radians(est["lat"].to_numpy())
    from strapdown.earth import radii_of_curvature
    r_m, _ = radii_of_curvature(lat)
    est["lat"] += np.degrees(10.0 / (r_m + est["alt"].to_numpy()))
    est["VE"] += 0.5
    dq = rot.quat_from_rotvec(np.array([0.0, 0.0, D(2.0)]))
    q = rot.quat_mult(dq, est[["q_w", "q_x", "q_y", "q_z"]].to_numpy())
    est[["q_w", "q_x", "q_y", "q_z"]] = q
    m = truth_metrics(est, data["truth"])
    assert m["compared_rows"] == len(est)
    assert m["pos_horizontal_m"]["rms"] == pytest.approx(10.0, abs=1e-6)
    assert m["pos_vertical_m"]["max"] < 1e-6
    assert m["vel_horizontal_mps"]["rms"] == pytest.approx(0.5, abs=1e-9)
    assert m["heading_deg"]["rms"] == pytest.approx(2.0, abs=1e-9)
    # between the truth samples (midpoints): the truth is interpolated to the output times
    # (linear; slerp midpoint = normalized mean quaternion), so the offsets are recovered
    a, b = est.iloc[:-1], est.iloc[1:]
    mid = pd.DataFrame((a.to_numpy() + b.to_numpy()) / 2, columns=est.columns,
                       index=pd.Index((ti[5:-6] + ti[6:-5]) / 2, name="t"))
    qm = mid[["q_w", "q_x", "q_y", "q_z"]].to_numpy()
    mid[["q_w", "q_x", "q_y", "q_z"]] = qm / np.linalg.norm(qm, axis=1)[:, None]
    m2 = truth_metrics(mid, data["truth"])
    assert m2["compared_rows"] == len(mid)
    assert m2["pos_horizontal_m"]["rms"] == pytest.approx(10.0, abs=1e-4)
    assert m2["vel_horizontal_mps"]["rms"] == pytest.approx(0.5, abs=1e-6)
    assert m2["heading_deg"]["rms"] == pytest.approx(2.0, abs=1e-6)


# ----------------------------------------------------------------------------- vehicle aids
def test_odometer_nhc_zupt_from_the_command_line(data, tmp_path):
    """Odometer file, NHC and detected ZUPTs (the drive starts with a 10 s stop): each is
    applied and counted, and they bridge a 40 s GNSS outage better than the INS alone."""
    from strapdown.motion.aiding import simulate_odometer
    truth = pd.read_csv(data["truth"]).set_index("t")
    odo = simulate_odometer(truth, {"rate": 10.0, "sigma": 0.05}, np.random.default_rng(2))
    odo.reset_index().to_csv(tmp_path / "odo.csv", index=False)
    g = data["gnss_frame"]
    g = g[(g.index < 40.0) | (g.index > 80.0)]
    write_gnss(g[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"]], tmp_path / "g.csv")
    cfg = tmp_path / "aids.toml"
    cfg.write_text(CONFIG + 'nhc = true\nzupt = "detect"\nwheel_lever_arm = ["0 m", "0 m", '
                   '"0 m"]\nvehicle_mounting = ["0 deg", "0 deg", "0 deg"]\n')
    drift = {}
    for name, extra in (("ins", ["--config", str(data["config"])]),
                        ("aids", ["--config", str(cfg), "--odometer", str(tmp_path / "odo.csv")])):
        res = _run(data, tmp_path / f"{name}.csv", "--gnss", str(tmp_path / "g.csv"),
                   "--truth", str(data["truth"]), "--json", *extra)
        assert res.exit_code == 0, res.output
        s = json.loads(res.stdout)
        out = pd.read_csv(tmp_path / f"{name}.csv").set_index("t")
        tr = truth.reindex(out.index, method="nearest", tolerance=1e-6)
        sel = (out.index > 79.0) & (out.index < 80.0) & tr["lat"].notna().to_numpy()
        dn = np.radians(out["lat"][sel] - tr["lat"][sel]) * 6.37e6
        de = np.radians(out["lon"][sel] - tr["lon"][sel]) * 6.37e6 * math.cos(D(45.0))
        drift[name] = float(np.hypot(dn, de).max())
        if name == "aids":
            by = s["measurements"]["by_type"]
            assert {"odometer", "nhc", "zupt"} <= set(by)
            assert by["odometer"]["accepted"] > 900 and s["odometer_epochs_used"] > 900
            assert s["zupt_standstills"] >= 1 and s["zupt_epochs"] > 50
    assert drift["aids"] < 0.5 * drift["ins"]


@pytest.mark.parametrize("line, key", [('nhc_sigma = "0.1 m"', "nhc_sigma"),
                                       ('zupt = "always"', "zupt"),
                                       ('wheel_lever_arm = ["1 m", "0 m"]', "wheel_lever_arm")])
def test_vehicle_aid_config_errors(data, tmp_path, line, key):
    cfg = tmp_path / "bad.toml"
    cfg.write_text(CONFIG + line + "\n")
    res = _run(data, tmp_path / "o.csv", "--gnss", str(data["gnss"]), "--config", str(cfg))
    assert res.exit_code != 0 and key in res.output


def test_bad_odometer_file(data, tmp_path):
    p = tmp_path / "odo.csv"
    p.write_text("t,speed,sigma_speed\n1.0,2.0,0.1\n1.1,2.1,0.0\n")
    res = _run(data, tmp_path / "o.csv", "--gnss", str(data["gnss"]), "--odometer", str(p))
    assert res.exit_code != 0
    assert "odo.csv" in res.output and "line 3" in res.output and "sigma_speed" in res.output
    assert not (tmp_path / "o.csv").exists()
    res = _run(data, tmp_path / "o.csv", "--odometer", str(p))
    assert res.exit_code != 0 and "--odometer needs --gnss" in res.output


def test_optional_states_from_config(data, tmp_path, aided):
    cfg = tmp_path / "opt.toml"
    cfg.write_text(CONFIG + 'misalignment = true\nsigma_misalignment = "0.5 mrad"\n'
                   'estimate_lever_arm = true\nestimate_latency = true\nlatency = "20 ms"\n')
    res = _run(data, tmp_path / "o.csv", "--gnss", str(data["gnss"]), "--config", str(cfg),
               "--json")
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    fs = s["final_sigma"]
    assert {"mg_xy", "ma_zy", "dl_x", "dl_z", "dtau"} <= set(fs)
    assert s["config"]["latency"] == pytest.approx(0.02)
    assert fs["mg_xy"] <= 0.5e-3 * (1 + 1e-9) and fs["dtau"] < 0.05
    sig = pd.read_csv(tmp_path / "o_sigma.csv")
    assert "dtau" in sig.columns and len(sig) == s["gnss_epochs_used"]


def test_a_failed_run_warns_and_exits_3_unless_allowed(data, tmp_path):
    """GNSS 2 km off from 30 s on and the recovery switched off: the gate rejects every later
    fix, the verdict is 'failed', the command warns and exits 3 (outputs written for
    inspection); --allow-degraded exits 0 with the same warning; with the recovery on (the
    default) the run follows the fixes after the reset and is not failed."""
    g = data["gnss_frame"].copy()
    g.loc[g.index > 30.0, "lat"] += 2000.0 / 111e3
    write_gnss(g[["lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d"]], tmp_path / "g.csv")
    cfg = tmp_path / "off.toml"
    cfg.write_text(CONFIG + "recovery = false\n")
    args = ("--gnss", str(tmp_path / "g.csv"), "--config", str(cfg), "--json")
    res = _run(data, tmp_path / "off.csv", *args)
    assert res.exit_code == 3, res.output
    s = json.loads(res.stdout)
    assert s["health"]["status"] == "failed" and "warning: run failed" in res.stderr
    assert (tmp_path / "off.csv").is_file()
    res = _run(data, tmp_path / "off2.csv", *args, "--allow-degraded")
    assert res.exit_code == 0 and "warning: run failed" in res.stderr
    res = _run(data, tmp_path / "on.csv", "--gnss", str(tmp_path / "g.csv"), "--config",
               str(data["config"]), "--json")
    assert res.exit_code == 0, res.output
    s = json.loads(res.stdout)
    assert s["health"]["status"] != "failed" and s["health"]["resets"] >= 1


def test_progress_reports_the_filter_run(data, tmp_path):
    """The progress callback of the aided run goes through the IMU samples in order."""
    from strapdown.workflows.navigate import run_navigate_aided
    from strapdown.workflows.navigate_config import load_navigate_config
    nav, integ = load_navigate_config(data["config"])
    calls = []
    run_navigate_aided(data["imu"], data["init"], data["gnss"], tmp_path / "p.csv", nav, integ,
                       {}, progress=lambda done, total: calls.append((done, total)))
    done = [c[0] for c in calls]
    assert len(calls) >= len(data["gnss_frame"]) - 2
    assert done == sorted(done) and calls[-1][1] == len(data["t"]) and done[-1] > 0.9 * len(
        data["t"])


@pytest.mark.parametrize("window, expected", [(None, 20), (0, 0), (5, 5)])
def test_adaptive_window_from_the_config(tmp_path, window, expected):
    """``[integration] adaptive_window``: the sliding window of the adaptive filter, or
    with 0 the growing mean (thesis eq. 3.28); a negative window names the key."""
    from strapdown.config import ConfigError
    from strapdown.workflows.navigate_config import integration_config, load_navigate_config
    cfg = tmp_path / "c.toml"
    cfg.write_text('[integration]\nfilter = "adaptive"\n'
                   + ("" if window is None else f"adaptive_window = {window}\n"))
    _, integ = load_navigate_config(cfg)
    assert integration_config(integ, {}).adaptive_window == expected
    cfg.write_text('[integration]\nadaptive_window = -1\n')
    with pytest.raises(ConfigError, match="adaptive_window"):
        load_navigate_config(cfg)
