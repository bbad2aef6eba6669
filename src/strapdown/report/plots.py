"""Navigation plots (matplotlib, Agg backend): errors with ±3σ, estimates versus truth, map.

Every function returns a new :class:`matplotlib.figure.Figure` (not shown;
close it with ``matplotlib.pyplot.close`` or let :func:`strapdown.report.figure_png`
render it). Intervals such as GNSS outages are shaded.

One DataFrame convention for every helper: the frames are **indexed by time**
``t`` [s], as everywhere in the package (:mod:`strapdown`), and the time axis of
every plot is that index. The index need not be unique (the innovations have one
row per measurement, several per epoch). A frame that carries ``t`` as a column
instead -- e.g. :attr:`strapdown.estimation.integration.IntegrationResult.innovations`
as it comes, or a CSV read without ``index_col="t"`` -- is refused with a
``ValueError`` that names the fix, ``frame.set_index("t")``, rather than silently
plotted against its row numbers; accepting both forms would leave a frame with a
``t`` column *and* a time index ambiguous.
"""
from __future__ import annotations

from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

__all__ = ["errors_with_bounds", "estimates_vs_truth", "path_map", "nis_plot"]

_SPAN = dict(color="tab:orange", alpha=0.18, lw=0)


def _time(frame: pd.DataFrame, name: str) -> np.ndarray:
    """The time index of ``frame`` [s] as float64; a ``t`` column is an error (see above)."""
    if "t" in frame.columns:
        raise ValueError(f"{name}: expected a frame indexed by time t [s], got a 't' column; "
                         f"pass {name}.set_index('t')")
    try:
        return frame.index.to_numpy(dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a frame indexed by time t [s], got an index of "
                         f"{frame.index.dtype}") from None


def _shade(ax, spans: Sequence[tuple[float, float]], label: str | None) -> None:
    for i, (a, b) in enumerate(spans):
        ax.axvspan(a, b, label=label if i == 0 else None, **_SPAN)


def errors_with_bounds(err: pd.DataFrame, sigma: pd.DataFrame, columns: Sequence[str],
                       sigma_columns: Sequence[str], labels: Sequence[str], unit: str,
                       title: str, spans: Sequence[tuple[float, float]] = (),
                       scale: float = 1.0, sigma_scale: float = 1.0,
                       extra: dict[str, tuple[float, float]] | None = None):
    """One panel per axis: error versus time with the filter's ±3σ.

    Parameters
    ----------
    err
        Errors indexed by time ``t`` [s] (``columns`` in the units ``1/scale`` of ``unit``).
    sigma
        Filter σ indexed by time ``t`` [s] (``sigma_columns``, multiplied by
        ``sigma_scale``); its times need not be those of ``err``.
    labels, unit, title
        Axis names, the unit shown, the figure title.
    spans
        Time intervals to shade (e.g. GNSS outages).
    extra
        Optional ``{column: (t, sigma)}``: a ±3σ bar drawn at ``t`` (e.g. the
        filter's a-priori σ at the end of an outage), in the plotted unit.
    """
    fig, axes = plt.subplots(len(columns), 1, figsize=(10, 2.3 * len(columns)), sharex=True)
    axes = np.atleast_1d(axes)
    t_e, t_s = _time(err, "err"), _time(sigma, "sigma")
    for k, (ax, c, sc, lab) in enumerate(zip(axes, columns, sigma_columns, labels)):
        ax.plot(t_e, err[c].to_numpy() * scale, lw=0.8, color="tab:blue", label="error")
        s3 = 3.0 * sigma[sc].to_numpy() * sigma_scale
        ax.plot(t_s, s3, lw=0.8, color="tab:red", label="±3σ (filter)")
        ax.plot(t_s, -s3, lw=0.8, color="tab:red")
        if extra and c in extra:
            te, se = extra[c]
            ax.errorbar([te], [0.0], yerr=[3.0 * se], fmt="none", ecolor="darkred", capsize=4,
                        label="±3σ a priori at the end of the outage")
        _shade(ax, spans, "GNSS outage" if k == 0 else None)
        ax.set_ylabel(f"{lab} [{unit}]")
        ax.grid(True, alpha=0.3)
        finite = s3[np.isfinite(s3)]
        if finite.size:
            # the first seconds (large initial σ) would hide the rest: clip the view
            lim = max(np.percentile(finite, 99), np.nanmax(np.abs(err[c].to_numpy() * scale)
                                                           [len(err) // 20:]) * 1.1)
            ax.set_ylim(-lim, lim)
    axes[0].legend(fontsize=8, loc="upper right", ncol=3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def estimates_vs_truth(est: pd.DataFrame, sigma: pd.DataFrame, truth: pd.DataFrame,
                       columns: Sequence[str], labels: Sequence[str], unit: str, scale: float,
                       title: str, spans: Sequence[tuple[float, float]] = ()):
    """One panel per column: estimate ±3σ and the truth, versus time (values times ``scale``).

    ``est``, ``sigma`` and ``truth`` are indexed by time ``t`` [s]; the σ band is drawn
    at the times of ``est`` (σ interpolated linearly when its times differ).
    """
    fig, axes = plt.subplots(len(columns), 1, figsize=(10, 2.3 * len(columns)), sharex=True)
    axes = np.atleast_1d(axes)
    t, t_s, t_true = _time(est, "est"), _time(sigma, "sigma"), _time(truth, "truth")
    same_times = len(t_s) == len(t) and np.array_equal(t_s, t)
    for k, (ax, c, lab) in enumerate(zip(axes, columns, labels)):
        e = est[c].to_numpy() * scale
        s_c = sigma[c].to_numpy() if same_times else np.interp(t, t_s, sigma[c].to_numpy())
        s3 = 3.0 * s_c * scale
        ax.fill_between(t, e - s3, e + s3, color="tab:blue", alpha=0.15, lw=0,
                        label="estimate ±3σ")
        ax.plot(t, e, lw=0.9, color="tab:blue", label="estimate")
        ax.plot(t_true, truth[c].to_numpy() * scale, lw=1.2, color="k", ls="--",
                label="truth (simulated)")
        _shade(ax, spans, "GNSS outage" if k == 0 else None)
        ax.set_ylabel(f"{lab} [{unit}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right", ncol=4)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def path_map(truth: pd.DataFrame, est: pd.DataFrame, gnss: pd.DataFrame | None = None,
             spans: Sequence[tuple[float, float]] = (), title: str = "Path"):
    """Longitude/latitude map of the true and estimated path, intervals in ``spans`` marked.

    ``truth``, ``est`` and ``gnss`` are indexed by time ``t`` [s] (the spans select the
    rows of ``est`` by that index).
    """
    _time(truth, "truth")
    t_est = _time(est, "est")
    if gnss is not None:
        _time(gnss, "gnss")
    fig, ax = plt.subplots(figsize=(8, 7))
    if gnss is not None and len(gnss):
        ax.plot(gnss["lon"], gnss["lat"], ".", ms=2, color="0.6", label="GNSS fixes")
    ax.plot(truth["lon"], truth["lat"], lw=1.5, color="k", label="truth")
    ax.plot(est["lon"], est["lat"], lw=0.9, color="tab:blue", ls="--", label="INS/GNSS")
    for i, (a, b) in enumerate(spans):
        seg = est.loc[(t_est >= a) & (t_est <= b)]
        ax.plot(seg["lon"], seg["lat"], lw=3.0, color="tab:orange",
                label="GNSS outage" if i == 0 else None)
    ax.plot(truth["lon"].iloc[:1], truth["lat"].iloc[:1], "g^", ms=9, label="start")
    ax.plot(truth["lon"].iloc[-1:], truth["lat"].iloc[-1:], "rs", ms=8, label="end")
    lat0 = np.radians(float(truth["lat"].mean()))
    ax.set_aspect(1.0 / np.cos(lat0))  # equal metres north and east
    ax.set_xlabel("longitude [deg]")
    ax.set_ylabel("latitude [deg]")
    ax.ticklabel_format(useOffset=False)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    return fig


def nis_plot(innovations: pd.DataFrame, spans: Sequence[tuple[float, float]] = (),
             title: str = "Normalized innovation squared"):
    """NIS of every measurement type versus time, with the χ² gate and rejected ones marked.

    ``innovations``: one row per measurement, indexed by its time ``t`` [s] (several
    rows per epoch), columns ``type, nis, threshold, accepted`` -- the innovations of
    :func:`strapdown.estimation.integration.integrate` after ``.set_index("t")``.
    """
    t = _time(innovations, "innovations")
    fig, ax = plt.subplots(figsize=(10, 3.5))
    for kind, g in innovations.groupby("type"):
        ax.semilogy(g.index.to_numpy(dtype=float), g["nis"], ".", ms=3, label=f"{kind} NIS")
        thr = g["threshold"].dropna()
        if len(thr):
            ax.axhline(float(thr.iloc[0]), ls=":", lw=1, color="0.3")
    rejected = ~innovations["accepted"].astype(bool).to_numpy()
    if rejected.any():
        ax.semilogy(t[rejected], innovations["nis"].to_numpy()[rejected], "rx", ms=7,
                    label="rejected (χ² gate)")
    _shade(ax, spans, "GNSS outage")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("NIS")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, ncol=4)
    ax.set_title(title)
    fig.tight_layout()
    return fig
