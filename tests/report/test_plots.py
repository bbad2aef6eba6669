"""One DataFrame convention for every plot helper of :mod:`strapdown.report.plots`:
frames indexed by time ``t`` [s], the time axis of every plot is that index, and a
``t`` column is refused with the fix named."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

from strapdown.report import plots

T = 100.0 + 0.5 * np.arange(40)          # not 0..n-1: row numbers would not pass for time
SPAN = [(105.0, 110.0)]


@pytest.fixture
def frame():
    """One frame indexed by t with the columns every helper reads."""
    k = np.arange(len(T), dtype=float)
    return pd.DataFrame({
        "north": np.sin(k), "east": np.cos(k), "pos_n": 1.0 + 0.0 * k,
        "bg_x": 1e-6 * k, "lat": 45.0 + 1e-5 * k, "lon": 7.0 + 2e-5 * k,
        "type": np.where(k % 2 == 0, "gnss_pos", "gnss_vel"), "nis": 1.0 + k,
        "threshold": 16.0, "accepted": k != 7,
    }, index=pd.Index(T, name="t"))


def _calls(f):
    return {
        "errors_with_bounds": lambda: plots.errors_with_bounds(
            f, f, ["north"], ["pos_n"], ["north"], "m", "err", SPAN),
        "estimates_vs_truth": lambda: plots.estimates_vs_truth(
            f, f, f, ["bg_x"], ["x"], "deg/h", 1.0, "bias", SPAN),
        "path_map": lambda: plots.path_map(f, f, f, SPAN),
        "nis_plot": lambda: plots.nis_plot(f, SPAN),
    }


def test_every_helper_takes_the_time_indexed_frame(frame):
    calls = _calls(frame)
    assert set(calls) == set(plots.__all__)           # every public helper is called
    for name, call in calls.items():
        fig = call()
        lines = [ln for ax in fig.axes for ln in ax.get_lines() if len(ln.get_xdata()) > 1]
        assert lines, name
        if name == "path_map":
            # x is longitude; the orange outage segment is the rows of est inside the span
            inside = (T >= SPAN[0][0]) & (T <= SPAN[0][1])
            seg = [ln for ln in lines if ln.get_label() == "GNSS outage"]
            assert len(seg) == 1
            np.testing.assert_array_equal(seg[0].get_xdata(), frame["lon"].to_numpy()[inside])
        elif name == "nis_plot":
            xs = np.sort(np.concatenate([ln.get_xdata() for ln in lines
                                         if ln.get_label().endswith(" NIS")]))
            np.testing.assert_array_equal(xs, T)
            rej = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("rejected")]
            np.testing.assert_array_equal(rej[0].get_xdata(), [T[7]])
        else:
            for ln in lines:
                np.testing.assert_array_equal(np.asarray(ln.get_xdata(), float), T)
        plt.close(fig)


def test_sigma_on_other_times_is_interpolated(frame):
    sigma = frame[["bg_x"]].iloc[::4] * 0.0 + 2.0      # coarser times, constant σ = 2
    fig = plots.estimates_vs_truth(frame, sigma, frame, ["bg_x"], ["x"], "-", 1.0, "b")
    band = fig.axes[0].collections[0].get_paths()[0].vertices
    assert np.max(band[:, 1]) == pytest.approx(frame["bg_x"].max() + 6.0)
    plt.close(fig)


def test_t_column_is_refused_with_the_fix(frame):
    flat = frame.reset_index()
    for call in _calls(flat).values():
        with pytest.raises(ValueError, match=r"set_index\('t'\)"):
            call()
