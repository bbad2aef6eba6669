"""Error budget, permissible errors and the ``strapdown budget`` command."""
import json

import numpy as np
import pytest
from typer.testing import CliRunner

from strapdown.analysis.budget import error_budget, permissible_errors, plot_budget
from strapdown.analysis.covariance import ErrorSources, covariance_analysis
from strapdown.cli import app
from strapdown.motion.profile import Profile

SRC = ErrorSources(gyro_bias=1e-5, accel_bias=1e-3, gyro_rw=1e-6, arw=1e-4, vrw=1e-3,
                   gyro_scale=1e-3, accel_scale=1e-3)


@pytest.fixture(scope="module")
def profile():
    return Profile.from_config({
        "start": {"lat": "45 deg", "lon": "10 deg", "alt": "100 m"},
        "segments": [{"type": "hold", "duration": "10 s"},
                     {"type": "accelerate", "speed": "10 m/s", "duration": "10 s"},
                     {"type": "turn", "angle": "90 deg", "radius": "50 m"},
                     {"type": "cruise", "duration": "40 s"}]})


def test_shares_sum_to_one_and_match_source_only(profile, tmp_path):
    table, resp = error_budget(profile, SRC, 1.0, return_responses=True)
    parts = table.drop("total")
    assert parts.share_pos.sum() == pytest.approx(1.0, rel=1e-9)
    assert parts.share_att.sum() == pytest.approx(1.0, rel=1e-9)
    for name in ("gyro_bias", "arw", "accel_scale"):
        alone = covariance_analysis(profile, SRC.only(name), 1.0)
        assert table.loc[name, "sigma_pos_h"] == pytest.approx(alone.sigma_pos_h.iloc[-1],
                                                               rel=1e-9)
    # switching one source off removes exactly its variance
    off = covariance_analysis(profile, SRC.without("gyro_bias"), 1.0).sigma_pos_h.iloc[-1]
    tot = table.loc["total", "sigma_pos_h"]
    assert off ** 2 == pytest.approx(tot ** 2 - table.loc["gyro_bias", "sigma_pos_h"] ** 2,
                                     rel=1e-9)
    plot_budget(resp, str(tmp_path / "b.png"))
    assert (tmp_path / "b.png").stat().st_size > 0


def test_permissible_values_meet_criterion(profile):
    X = 20.0
    perm = permissible_errors(profile, SRC, X, 1.0)
    back = covariance_analysis(profile, perm["permissible"].to_dict(), 1.0)
    assert back.sigma_pos_h.iloc[-1] == pytest.approx(X, rel=1e-9)
    for name in perm.index:  # each source alone takes its equal share
        one = covariance_analysis(profile, {name: perm.loc[name, "permissible"]}, 1.0)
        assert one.sigma_pos_h.iloc[-1] == pytest.approx(X / np.sqrt(len(perm)), rel=1e-9)


SCENARIO = """
seed = 1
[run]
rate = "100 Hz"
[trajectory]
vehicle = "car"
[trajectory.start]
lat = "45 deg"
lon = "10 deg"
alt = "100 m"
[[trajectory.segments]]
type = "hold"
duration = "5 s"
[[trajectory.segments]]
type = "accelerate"
speed = "10 m/s"
duration = "5 s"
[[trajectory.segments]]
type = "cruise"
duration = "20 s"
[imu]
preset = "stim300"
rate = "100 Hz"
"""


def test_cli_budget(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    r = CliRunner().invoke(app, ["budget", str(path), "--criterion-position", "5",
                                 "--json", "--plot", str(tmp_path / "p.png")])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["t_final"] == pytest.approx(30.0)
    shares = [row["share_pos"] for row in doc["budget"] if row["source"] != "total"]
    assert sum(shares) == pytest.approx(1.0, rel=1e-9)
    assert (tmp_path / "p.png").exists()
    r = CliRunner().invoke(app, ["budget", str(path), "--duration", "10"])
    assert r.exit_code == 0, r.output
    assert "permissible" in r.output



def test_budget_monte_carlo_form_matches_covariance_form():
    """Switching sources off one at a time in Monte Carlo (120 free-inertial runs per row,
    60 s at rest) gives the covariance budget's per-source and total σ within 3 sampling
    errors of a standard deviation."""
    from strapdown.analysis.budget import error_budget, montecarlo_budget
    from strapdown.analysis.covariance import ErrorSources
    from strapdown.motion.profile import Profile
    prof = Profile.from_config({"start": {"lat": "45 deg", "lon": "10 deg", "alt": "100 m"},
                                "segments": [{"type": "hold", "duration": "60 s"}]})
    src = ErrorSources(gyro_bias=1e-5, accel_bias=1e-3, arw=1e-4)
    cov = error_budget(prof, src, dt=1.0)
    mc = montecarlo_budget(prof, src, 120, np.random.default_rng(5), rate=100.0).set_index("source")
    assert set(mc.index) == {"gyro_bias", "accel_bias", "arw", "total"}
    for name in mc.index:
        tol = 3 * mc.loc[name, "rel_sampling_error"]
        for q in ("sigma_pos_h", "sigma_att"):
            assert abs(mc.loc[name, q] / cov.loc[name, q] - 1) < tol, (name, q)


def test_from_imu_model_counts_the_fixed_bias():
    """The random constant of a budget is the bias unknown to the navigator: turn-on σ and
    fixed bias add in quadrature (RMS over the axes)."""
    from strapdown.imu import ImuModel
    m = ImuModel.from_config({"rate": "100 Hz",
                              "gyro": {"bias": "3 deg/h", "bias_turn_on": "4 deg/h"},
                              "accel": {"bias": ["1 mg", "2 mg", "2 mg"],
                                        "bias_turn_on": "1 mg"}})
    s = ErrorSources.from_imu_model(m)
    assert s.gyro_bias == pytest.approx(np.radians(5.0) / 3600, rel=1e-12)
    assert s.accel_bias == pytest.approx(9.80665e-3 * np.sqrt(3.0 + 1.0), rel=1e-12)


@pytest.mark.parametrize("args, option", [(["--dt", "0"], "--dt"), (["--dt", "-1"], "--dt"),
                                          (["--criterion-position", "0"],
                                           "--criterion-position")])
def test_cli_budget_bad_options_one_line(tmp_path, args, option):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO)
    r = CliRunner().invoke(app, ["budget", str(path), *args])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: option '{option}': expected")


def test_cli_budget_of_a_montecarlo_scenario_is_aided(tmp_path):
    """A Monte Carlo scenario ([integration], GNSS and baro): the aided budget, whose σ are
    far below the free-inertial ones and equal scenario_budget's."""
    from strapdown.workflows.montecarlo import scenario_budget
    path = tmp_path / "mc.toml"
    path.write_text(SCENARIO + """
[gnss]
rate = "1 Hz"
sigma_horizontal = "1.5 m"
sigma_vertical = "3 m"
[baro]
rate = "1 Hz"
sigma = "0.5 m"
[integration]
filter = "kf"
states = 15
""")
    r = CliRunner().invoke(app, ["budget", str(path), "--json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["mode"] == "aided" and doc["aids"] == ["gnss", "baro"]
    assert doc["t_final"] == pytest.approx(30.0)
    ref = scenario_budget(str(path))
    assert doc["final_sigma"] == pytest.approx(ref["final_sigma"], rel=1e-12)
    # GNSS σ 1.5 m per axis bounds the filtered horizontal σ (sqrt(2) 1.5 m)
    assert doc["sigma_pos_h"] < np.sqrt(2) * 1.5
    r = CliRunner().invoke(app, ["budget", str(path), "--free-inertial", "--json"])
    assert r.exit_code == 0, r.output
    free = json.loads(r.stdout)
    assert free["mode"] == "free_inertial"
    total = [row for row in free["budget"] if row["source"] == "total"][0]
    assert total["sigma_pos_h"] > 2 * doc["sigma_pos_h"]
    r = CliRunner().invoke(app, ["budget", str(path)])
    assert r.exit_code == 0 and "aided error budget" in r.output
