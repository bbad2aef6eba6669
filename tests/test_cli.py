"""The command line: navigate, demo, bench, study, and bad input."""
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.motion.analytic import ConstantTurn

runner = CliRunner()
INIT_COLS = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]


@pytest.fixture(scope="module")
def turn():
    motion = ConstantTurn.from_radius(np.radians(50.0), np.radians(30.0), 100.0, 10.0, 200.0)
    t = np.arange(2001) / 100.0
    return motion, t


def _init(motion):
    p = motion.pva(0.0)
    return ",".join(repr(float(p[c])) for c in INIT_COLS)


def _write_imu(path, df):
    df = df.reset_index()
    df.to_csv(path, index=False, float_format="%.17g")
    return path


@pytest.mark.parametrize("kind", ["increments", "rates"])
def test_navigate_command(tmp_path, turn, kind):
    motion, t = turn
    imu = motion.imu_increments(t) if kind == "increments" else motion.imu_rates(t)
    src = _write_imu(tmp_path / "imu.csv", imu)
    out = tmp_path / "traj.csv"
    res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", _init(motion),
                              "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    assert summary["kind"] == kind
    import pandas as pd
    traj = pd.read_csv(out)
    assert list(traj.columns[:14]) == ["t"] + INIT_COLS + ["q_w", "q_x", "q_y", "q_z"]
    assert len(traj) == 1001  # initial row + one per 2-sample attitude update
    truth = motion.trajectory(traj["t"].to_numpy())
    tol = 1e-9 if kind == "increments" else 1e-6
    assert np.allclose(traj["lat"], truth["lat"], rtol=0, atol=tol)
    assert np.allclose(traj["VN"], truth["VN"], rtol=0, atol=1e-3)


@pytest.mark.parametrize("opts", [["--attitude", "quaternion", "--integrator", "rk38"],
                                  ["--attitude", "euler", "--integrator", "abm3"],
                                  ["--attitude", "dcm", "--coning-samples", "1"],
                                  ["--nav-frame", "eci", "--altitude", "fixed"]])
def test_navigate_options(tmp_path, turn, opts):
    motion, t = turn
    src = _write_imu(tmp_path / "imu.csv", motion.imu_increments(t[:201]))
    out = tmp_path / "traj.csv"
    res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", _init(motion),
                              "--out", str(out)] + opts)
    assert res.exit_code == 0, res.output
    assert out.exists()


def _bad(tmp_path, turn, mutate, expect, extra=()):
    motion, t = turn
    imu = motion.imu_rates(t[:50]).reset_index()
    text = mutate(imu.to_csv(index=False, float_format="%.17g"))
    src = tmp_path / "bad.csv"
    src.write_text(text)
    out = tmp_path / "traj.csv"
    res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", _init(motion),
                              "--out", str(out), *extra])
    assert res.exit_code != 0
    msg = res.stderr.strip()
    assert len(msg.splitlines()) == 1, msg
    assert "bad.csv" in msg
    for word in expect:
        assert word in msg, msg
    assert not out.exists()


def _replace_line(k, fn):
    def mutate(text):
        lines = text.splitlines()
        lines[k - 1] = fn(lines[k - 1])
        return "\n".join(lines) + "\n"
    return mutate


def test_bad_input_missing_column(tmp_path, turn):
    _bad(tmp_path, turn, lambda s: s.replace("gyro_y", "gyr_y", 1), ["gyro_y"])


def test_bad_input_duplicated_time(tmp_path, turn):
    def mutate(text):
        lines = text.splitlines()
        lines[10] = lines[9]
        return "\n".join(lines) + "\n"
    _bad(tmp_path, turn, mutate, ["line 11", "duplicated"])


def test_bad_input_decreasing_time(tmp_path, turn):
    def mutate(text):
        lines = text.splitlines()
        lines[10], lines[11] = lines[11], lines[10]
        return "\n".join(lines) + "\n"
    _bad(tmp_path, turn, mutate, ["line 12"])


def test_bad_input_nan(tmp_path, turn):
    _bad(tmp_path, turn, _replace_line(6, lambda l: ",".join(l.split(",")[:3] + ["nan"] + l.split(",")[4:])),
         ["line 6", "gyro_z"])


def test_bad_input_deg_per_s(tmp_path, turn):
    _bad(tmp_path, turn, _replace_line(8, lambda l: ",".join(l.split(",")[:1] + ["120.0"] + l.split(",")[2:])),
         ["line 8", "deg/s"])


def test_bad_input_malformed_row(tmp_path, turn):
    _bad(tmp_path, turn, _replace_line(9, lambda l: l.replace(",", ",abc,", 1)), ["line 9"])


def test_bad_init(tmp_path, turn):
    motion, t = turn
    src = _write_imu(tmp_path / "imu.csv", motion.imu_increments(t[:11]))
    res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", "1,2,3",
                              "--out", str(tmp_path / "o.csv")])
    assert res.exit_code != 0
    assert not (tmp_path / "o.csv").exists()


def test_bad_config_key(tmp_path, turn):
    motion, t = turn
    src = _write_imu(tmp_path / "imu.csv", motion.imu_increments(t[:11]))
    cfg = tmp_path / "nav.toml"
    cfg.write_text('[navigator]\nattitud = "dcm"\n')
    res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", _init(motion),
                              "--out", str(tmp_path / "o.csv"), "--config", str(cfg)])
    assert res.exit_code != 0
    assert "attitud" in res.stderr and "nav.toml" in res.stderr


def test_bench_json():
    res = runner.invoke(app, ["bench", "--samples", "20000", "--json", "--no-pyins", "--repeats", "1"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["navigator"]["samples_per_s"] > 0
    assert out["navigator"]["peak_bytes_per_sample"] > 0
    for name in ("synthesis", "errors"):
        assert out[name]["samples_per_s"] > 0 and out[name]["peak_bytes_per_sample"] > 0


def test_demo_json(tmp_path):
    res = runner.invoke(app, ["demo", "--json", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    s = out["summary"]
    assert s["filter"] == "adaptive" and s["states"] == 21
    for key in ("horizontal_rms_m", "horizontal_max_m", "vertical_rms_m", "vertical_max_m",
                "velocity_rms_mps", "tilt_rms_deg", "heading_rms_deg", "outage_drift_m",
                "rejected", "samples_per_s"):
        assert np.isfinite(s[key]), key
    # the drift at the end of the outage is the largest horizontal error of the flight
    assert s["outage_drift_m"] == pytest.approx(s["horizontal_max_m"], rel=0.05)
    assert [c["filter"] for c in out["comparison"]] == ["kf"]
    rows = {(r["scenario"], r["algorithm"]): r for r in out["closed_form"]}
    assert rows[("stationary", "rotvec 2-sample")]["pos_err_m"] < 1e-3
    # coning: the 1-sample algorithm drifts far more than the 2-sample one
    c1 = rows[("coning 1deg 1Hz", "rotvec 1-sample")]["att_err_arcsec"]
    c2 = rows[("coning 1deg 1Hz", "rotvec 2-sample")]["att_err_arcsec"]
    assert c1 > 100 * c2
    for name in ("report.html", "metrics.csv", "closed_form_errors.csv"):
        assert (tmp_path / name).exists()


def test_demo_text(tmp_path):
    res = runner.invoke(app, ["demo", "--no-closed-form"])
    assert res.exit_code == 0, res.output
    assert "horizontal RMS" in res.stdout and "adaptive" in res.stdout
    assert "Closed-form" not in res.stdout


def test_help_lists_commands():
    res = runner.invoke(app, ["--help"])
    assert res.exit_code == 0
    for cmd in ("navigate", "demo", "bench", "study"):
        assert cmd in res.stdout


def test_bad_input_inf(tmp_path, turn):
    _bad(tmp_path, turn, _replace_line(7, lambda l: ",".join(l.split(",")[:5] + ["inf"] + l.split(",")[6:])),
         ["line 7", "accel_y"])


def test_navigate_imu_axes(tmp_path, turn):
    # the same IMU written in RFU sensor axes (x right, y forward, z up)
    motion, t = turn
    imu = motion.imu_increments(t[:401])
    rfu = imu.copy()
    for kind in ("dtheta", "dv"):
        rfu[f"{kind}_x"] = imu[f"{kind}_y"]
        rfu[f"{kind}_y"] = imu[f"{kind}_x"]
        rfu[f"{kind}_z"] = -imu[f"{kind}_z"]
    outs = []
    for name, df, axes in (("frd", imu, "FRD"), ("rfu", rfu, "RFU")):
        src = _write_imu(tmp_path / f"{name}.csv", df)
        out = tmp_path / f"{name}_traj.csv"
        res = runner.invoke(app, ["navigate", "--imu", str(src), "--init", _init(motion),
                                  "--out", str(out), "--imu-axes", axes])
        assert res.exit_code == 0, res.output
        import pandas as pd
        outs.append(pd.read_csv(out))
    assert np.array_equal(outs[0].to_numpy(), outs[1].to_numpy())


def test_study_integration(tmp_path):
    res = runner.invoke(app, ["study", "integration", "--steps", "0.005,0.01,0.02",
                              "--duration", "4", "--json", "--plot", str(tmp_path / "f.png")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    # thesis 2.3: the quaternion and the rotation vector are the most accurate equations
    assert set(out["ranking"][:2]) == {"quaternion", "rotvec"}
    assert out["ranking"][-1] == "euler"
    assert {r["representation"] for r in out["fig_2_10"]} == {"euler", "dcm", "quaternion",
                                                             "rotvec"}
    assert len({r["method"] for r in out["fig_2_11"]}) == 10
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_allan_command(tmp_path):
    # 20 min of white gyro/accel noise of known density on a static IMU at 100 Hz
    rng = np.random.default_rng(5)
    n, dt = 120_000, 0.01
    arw, vrw = np.radians(0.15) / 60, 0.07 / 60  # 0.15 deg/sqrt(h), 0.07 m/s/sqrt(h)
    import pandas as pd
    df = pd.DataFrame(np.hstack([rng.normal(0, arw / np.sqrt(dt), (n, 3)),
                                 rng.normal(0, vrw / np.sqrt(dt), (n, 3)) + [0, 0, -9.8]]),
                      columns=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    df.insert(0, "t", np.arange(n) * dt)
    src = tmp_path / "static.csv"
    df.to_csv(src, index=False, float_format="%.17g")
    res = runner.invoke(app, ["allan", str(src), "--json", "--plot", str(tmp_path / "a.png")])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert (tmp_path / "a.png").exists()
    text = json.dumps(out["fit"])
    assert "white" in text
    for sensor, truth in (("gyro", arw), ("accel", vrw)):
        for axis, terms in out["fit"][sensor].items():
            assert terms["white"]["value"] == pytest.approx(truth, rel=0.1), (sensor, axis)


def test_help_keeps_units_in_brackets():
    """Help strings are plain text: '[s]' and '[deg, m, m/s, deg]' are shown, not eaten as markup."""
    res = runner.invoke(app, ["study", "damping", "--help"])
    assert res.exit_code == 0 and "[s]" in res.output
    res = runner.invoke(app, ["navigate", "--help"])
    assert "[deg, m, m/s, deg]" in " ".join(res.output.split())


def test_design_studies_are_registered():
    """The studies (defined in strapdown.cli.study) are commands of `strapdown study`."""
    res = runner.invoke(app, ["study", "--help"])
    for name in ("integration", "damping", "bandwidth", "quantization", "wordlength", "methods",
                 "requirements"):
        assert name in res.output
    res = runner.invoke(app, ["study", "requirements", "--no-verify", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["feasible"] in (True, 1.0)


def test_json_is_strict_nan_becomes_null():
    """A peak ratio undefined on a short run is null, not NaN (json.loads(strict) accepts it)."""
    res = runner.invoke(app, ["study", "damping", "--duration", "3000", "--json"])
    assert res.exit_code == 0, res.output
    assert "NaN" not in res.stdout
    json.loads(res.stdout, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
