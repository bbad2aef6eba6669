"""Thesis Fig. 2.14: the four panels of the alignment errors (:mod:`strapdown.alignment.fig_2_14`)."""
from __future__ import annotations

from strapdown.alignment.fig_2_14 import plot_fig_2_14


def test_fig_2_14_plot(tmp_path):
    fig = plot_fig_2_14(path=tmp_path / "fig.png")
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    assert len(fig.axes) == 4
