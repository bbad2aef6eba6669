"""Tests of the detector comparison (Pd, false alarms, delay, isolation, ROC)."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("sklearn")

from strapdown.diagnostics.block import RedundantBlock
from strapdown.diagnostics.evaluate import evaluate, plot_evaluation, plot_roc, roc
from strapdown.diagnostics.learned import LearnedDetector
from strapdown.diagnostics.parity import ParityDetector

SIGMA = 0.01


@pytest.fixture(scope="module")
def block() -> RedundantBlock:
    return RedundantBlock.from_preset("cone6")


@pytest.fixture(scope="module")
def learned(block: RedundantBlock) -> LearnedDetector:
    return LearnedDetector.train(block, SIGMA, np.random.default_rng(10), n_windows=3000,
                                 n_validation=3000, pfa=1e-3)


@pytest.fixture(scope="module")
def table(block: RedundantBlock, learned: LearnedDetector):
    dets = {"parity": ParityDetector(block, SIGMA, pfa=1e-3, window=10), "learned": learned}
    return evaluate(dets, block, SIGMA, 100.0,
                    faults={"bias": [1 * SIGMA, 3 * SIGMA, 6 * SIGMA], "stuck": [0.0]},
                    n_runs=40, rng=np.random.default_rng(11), fault_free_runs=2,
                    fault_free_samples=6000)


def test_table_has_both_detectors(table) -> None:
    cols = {"detector", "kind", "magnitude", "n_runs", "pd", "isolation_rate",
            "isolation_rate_all", "delay_samples", "delay_s", "far_per_hour",
            "false_alarm_prob"}
    assert cols <= set(table.columns)
    assert set(table["detector"]) == {"parity", "learned"}
    assert len(table) == 2 * 4
    assert np.all(np.isfinite(table["far_per_hour"]))
    # Delay in seconds is the delay in samples at 100 Hz.
    d = table.dropna(subset=["delay_s"])
    np.testing.assert_allclose(d["delay_s"], d["delay_samples"] / 100.0)


def test_pd_monotonic_in_magnitude(table) -> None:
    for name, g in table[table["kind"] == "bias"].groupby("detector"):
        pd_ = g.sort_values("magnitude")["pd"].to_numpy()
        assert np.all(np.diff(pd_) >= -0.05), (name, pd_)
        assert pd_[-1] > 0.9 and pd_[0] < pd_[-1]
        delay = g.sort_values("magnitude")["delay_samples"].to_numpy()
        assert delay[-1] <= delay[1]


def _monotone(df) -> bool:
    d = df.sort_values("false_alarm_prob")
    return bool(np.all(np.diff(d["pd"].to_numpy()) >= 0))


def test_roc_parity_factory_monotonic(block: RedundantBlock) -> None:
    df = roc(lambda p: ParityDetector(block, SIGMA, pfa=p, window=10),
             [1e-6, 1e-4, 1e-3, 1e-2], block, SIGMA, kind="bias", magnitude=2 * SIGMA,
             n_runs=40, rng=np.random.default_rng(12), fault_free_runs=2)
    assert list(df["param"]) == [1e-6, 1e-4, 1e-3, 1e-2]
    assert np.all(np.diff(df["pd"]) >= 0)
    assert np.all(np.diff(df["false_alarm_prob"]) >= 0)
    assert _monotone(df)


def test_roc_learned_thresholds_monotonic(block: RedundantBlock,
                                          learned: LearnedDetector) -> None:
    df = roc(learned, [0.99, 0.9, 0.7, 0.5, 0.2], block, SIGMA, kind="bias",
             magnitude=2 * SIGMA, n_runs=40, rng=np.random.default_rng(13),
             fault_free_runs=2)
    assert np.all(np.diff(df["pd"]) >= 0)
    assert np.all(np.diff(df["false_alarm_prob"]) >= 0)
    df2 = roc(learned.with_pfa, [1e-4, 1e-3, 1e-2], block, SIGMA, magnitude=2 * SIGMA,
              n_runs=30, rng=np.random.default_rng(14), fault_free_runs=2)
    assert _monotone(df2)


def test_plots(table, block: RedundantBlock) -> None:
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    df = roc(lambda p: ParityDetector(block, SIGMA, pfa=p), [1e-4, 1e-2], block, SIGMA,
             n_runs=10, rng=np.random.default_rng(15), fault_free_runs=1,
             fault_free_samples=2000)
    assert isinstance(plot_roc(df), Figure)
    assert isinstance(plot_roc({"parity": df}, x="far_per_hour"), Figure)
    assert isinstance(plot_evaluation(table), Figure)
    import matplotlib.pyplot as plt
    plt.close("all")
