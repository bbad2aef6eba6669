"""Aided budget (covariance of the Monte Carlo filter) against a Monte Carlo ensemble.

Truth used: the chi-square laws of a consistent filter -- the sum over N independent runs
of the NEES of 9 Gaussian states is chi2(9 N), and (N - 1) s^2 / sigma^2 is chi2(N - 1)
for the sample σ of N runs -- on examples/scenarios/mc_car_short.toml, whose IMU and
aiding errors are exactly of the kinds the filter models.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.stats import chi2

from strapdown.analysis import montecarlo as mc
from strapdown.analysis.aided_budget import chi2_sigma_bounds, noise_free_aiding
from strapdown.workflows.montecarlo import (MC_STATE_COLUMNS, load_doc, prepare_scenario,
                                            run_scenario_montecarlo, scenario_budget)

pytest.importorskip("pyarrow")

SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "mc_car_short.toml"
N = 16


@pytest.fixture(scope="module")
def ensemble(tmp_path_factory):
    out = tmp_path_factory.mktemp("mc_car")
    run_scenario_montecarlo(str(SCENARIO), N, out, executor="processes", workers=2,
                            progress=False)
    return [mc.read_run(out, i)[1] for i in range(N)]


def test_nees_within_chi2_bounds(ensemble):
    """Mean NEES over N runs at the last epoch (independent runs: N * mean ~ chi2(9N))
    and over all epochs inside the 99.9 % bounds; with the attitude sign of the old code
    the mean was 2.5 times too large."""
    nees = np.stack([r["nees"].to_numpy() for r in ensemble])
    lo, hi = chi2.ppf([0.0005, 0.9995], 9 * N) / N
    assert lo <= nees[:, -1].mean() <= hi
    assert lo <= nees.mean() <= hi
    per_epoch = nees.mean(axis=0)
    assert np.mean((per_epoch >= lo) & (per_epoch <= hi)) > 0.95


def test_budget_predicts_montecarlo_spread(ensemble):
    """Final σ of every navigation state of `budget` inside the 99 % chi-square interval
    of the sample σ of the N runs at the same epoch (baro and odometer aiding included)."""
    b = scenario_budget(str(SCENARIO))
    assert b["mode"] == "aided" and b["aids"] == ["gnss", "baro", "odometer"]
    assert b["t_final"] == pytest.approx(float(ensemble[0]["t"].iloc[-1]), abs=1e-9)
    for col, state in MC_STATE_COLUMNS.items():
        x = np.array([r[col].iloc[-1] for r in ensemble])
        if col.startswith("att"):
            x = np.radians(x)
        lo, hi = chi2_sigma_bounds(x.std(ddof=1), N, 0.99)
        assert lo <= b["final_sigma"][state] <= hi, (state, lo, b["final_sigma"][state], hi)


def test_chi2_sigma_bounds_coverage():
    """The interval covers the true σ at its nominal rate (2000 samples of 5)."""
    rng = np.random.default_rng(1)
    s = rng.normal(0.0, 2.0, (2000, 5)).std(axis=1, ddof=1)
    lo, hi = chi2_sigma_bounds(s, 5, 0.9)
    assert np.mean((lo <= 2.0) & (2.0 <= hi)) == pytest.approx(0.9, abs=0.025)


def test_noise_free_aiding_is_truth_with_reported_sigma():
    sc, _ = prepare_scenario(load_doc(str(SCENARIO)))
    t = np.arange(0.0, 20.0, 0.5)
    truth = sc.profile.trajectory(t)
    frames = noise_free_aiding(truth, sc.aiding, 3)
    baro = frames["baro"]
    np.testing.assert_allclose(baro["alt"].to_numpy(),
                               truth["alt"].reindex(baro.index).to_numpy(), atol=1e-9)
    assert np.all(baro["sigma_alt"] == 0.5)
    assert np.all(frames["gnss"]["sigma_n"] == 1.5)
    np.testing.assert_allclose(frames["odometer"]["sigma_speed"].to_numpy(), 0.05, rtol=1e-12)
