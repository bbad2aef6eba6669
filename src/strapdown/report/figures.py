"""Plotly building blocks of the run reports: decimation, stacked time panels, log-log axes.

Decimation rule (:func:`minmax_indices`): a series of more than
``max_points`` samples (default :data:`MAX_POINTS` = 5000) is cut into
``max_points // 2 - 1`` blocks of equal length of consecutive samples; of each
block the samples holding the minimum and the maximum are kept, plus the
first and the last sample of the series and the samples of the incomplete
last block, in time order. A display trace is thus at most about
``max_points`` points and every spike (a block extreme) survives; NaNs are
never chosen as extremes (a block of only NaNs keeps its first sample).

Figures are SVG scatter traces (never WebGL, which headless browsers
without a GPU may not offer), with the legend above the plot so that it does
not squeeze the axes at phone width.
"""
from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from .page import require_plotly

__all__ = ["MAX_POINTS", "minmax_indices", "decimate", "stacked", "COLOURS"]

#: Most points of one displayed trace.
MAX_POINTS = 5000

#: Trace colours: x/north, y/east, z/down, then extras.
COLOURS = ("#1f77b4", "#2ca02c", "#d62728", "#9467bd", "#ff7f0e", "#8c564b")

_LAYOUT = dict(template="plotly_white", margin=dict(l=62, r=12, t=36, b=44),
               legend=dict(orientation="h", yanchor="bottom", y=1.0, x=0.0, font=dict(size=11)),
               hovermode="closest", font=dict(size=12))


def minmax_indices(y: Any, max_points: int = MAX_POINTS) -> np.ndarray:
    """Indices of the samples of ``y`` to display (the module's decimation rule).

    Parameters
    ----------
    y
        One series (1-D).
    max_points
        Length at or below which every index is returned.

    Returns
    -------
    ndarray of int
        Sorted unique indices.
    """
    y = np.asarray(y, dtype=float).reshape(-1)
    n = y.size
    if n <= max_points:
        return np.arange(n)
    nb = max(1, max_points // 2 - 1)
    k = int(np.ceil(n / nb))
    m = n // k
    blocks = y[:m * k].reshape(m, k)
    nan = np.isnan(blocks)
    lo = np.argmin(np.where(nan, np.inf, blocks), axis=1)
    hi = np.argmax(np.where(nan, -np.inf, blocks), axis=1)
    base = np.arange(m) * k
    rest = np.arange(m * k, n)
    return np.unique(np.concatenate([[0, n - 1], base + lo, base + hi, rest]))


def decimate(x: Any, y: Any, max_points: int = MAX_POINTS) -> tuple[np.ndarray, np.ndarray]:
    """``(x, y)`` reduced by :func:`minmax_indices` of ``y``."""
    x = np.asarray(x).reshape(-1)
    y = np.asarray(y, dtype=float).reshape(-1)
    idx = minmax_indices(y, max_points)
    return x[idx], y[idx]


def _trace(go, spec: Mapping[str, Any], legend_seen: set[str]):
    """A Scatter trace from a spec: ``x, y, name`` and optional ``colour, dash, mode,
    width, group, size, symbol, fill_to`` (``hover`` text template)."""
    mode = spec.get("mode", "lines")
    x, y = spec["x"], spec["y"]
    if mode == "lines" and spec.get("decimate", True):
        x, y = decimate(x, y)
    else:
        x, y = np.asarray(x).reshape(-1), np.asarray(y, dtype=float).reshape(-1)
    group = spec.get("group", spec["name"])
    show = group not in legend_seen
    legend_seen.add(group)
    colour = spec.get("colour")
    kw: dict[str, Any] = dict(x=x, y=y, name=spec["name"], mode=mode, legendgroup=group,
                              showlegend=show)
    if "lines" in mode:
        kw["line"] = dict(color=colour, dash=spec.get("dash", "solid"),
                          width=spec.get("width", 1.4))
    if "markers" in mode:
        kw["marker"] = dict(color=colour, size=spec.get("size", 5),
                            symbol=spec.get("symbol", "circle"))
    if "hover" in spec:
        kw["hovertemplate"] = spec["hover"]
    return go.Scatter(**kw)


def stacked(panels: Sequence[tuple[str, Sequence[Mapping[str, Any]]]], *,
            xlabel: str = "t [s]", title: str | None = None, panel_height: int = 210,
            shared_x: bool = True, log_y: bool | Sequence[bool] = False,
            log_x: bool = False, spans: Sequence[tuple[float, float]] = ()):
    """A figure of panels stacked vertically.

    Parameters
    ----------
    panels
        ``(y-axis label with unit, [trace spec, ...])`` per panel (see
        :func:`_trace` for the spec keys; line traces are decimated).
    xlabel, title
        Label of the bottom x axis, figure title.
    panel_height
        Height [px] per panel.
    shared_x
        Zooming one panel in time zooms all.
    log_y, log_x
        Logarithmic axes (``log_y`` per panel or for all).
    spans
        ``(t0, t1)`` intervals shaded in every panel (e.g. GNSS outages).

    Returns
    -------
    plotly.graph_objects.Figure
    """
    go = require_plotly()
    from plotly.subplots import make_subplots

    n = max(1, len(panels))
    fig = make_subplots(rows=n, cols=1, shared_xaxes=shared_x, vertical_spacing=min(
        0.08, 0.25 / n))
    seen: set[str] = set()
    logs = [log_y] * n if isinstance(log_y, bool) else list(log_y)
    for i, (label, traces) in enumerate(panels, start=1):
        for spec in traces:
            fig.add_trace(_trace(go, spec, seen), row=i, col=1)
        fig.update_yaxes(title_text=label, row=i, col=1,
                         type="log" if logs[i - 1] else None)
        fig.update_xaxes(type="log" if log_x else None, row=i, col=1)
    fig.update_xaxes(title_text=xlabel, row=n, col=1)
    for a, b in spans:
        fig.add_vrect(x0=a, x1=b, fillcolor="orange", opacity=0.15, line_width=0)
    fig.update_layout(**_LAYOUT, height=int(panel_height * n + 90),
                      title=dict(text=title, font=dict(size=14)) if title else None)
    if title:
        fig.update_layout(margin=dict(t=70))
    return fig


def xyz(frame, columns: Sequence[str], scale: float = 1.0, names: Sequence[str] | None = None,
        dash: str = "solid", group_suffix: str = "") -> list[dict[str, Any]]:
    """Trace specs of ``columns`` of a time-indexed frame, times ``scale``."""
    t = frame.index.to_numpy(float)
    names = list(names or columns)
    return [dict(x=t, y=frame[c].to_numpy(float) * scale, name=nm, colour=COLOURS[i % 6],
                 dash=dash, group=nm + group_suffix)
            for i, (c, nm) in enumerate(zip(columns, names))]
