"""The log-log Allan deviation plot, with confidence error bars and the fitted terms.

:func:`plot_allan` draws the output of
:func:`strapdown.analysis.allan_variance.allan_deviation` and, optionally, the fit of
:func:`strapdown.analysis.allan_fit.fit_noise_terms`, in the catalogue unit of
:func:`adev_display_unit` (``deg/h`` for gyros, ``ug`` for accelerometers).
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from strapdown.analysis.allan_fit import _DATA_UNIT, _UNITS, _df_axes, _model
from strapdown.analysis.allan_variance import _sfx

__all__ = ["plot_allan", "adev_display_unit"]


def adev_display_unit(sensor: str | None) -> tuple[str, float]:
    """``(unit, factor SI -> unit)`` of the ADEV axis: the catalogue unit of a rate.

    ``deg/h`` for gyros, ``ug`` for accelerometers (the units of the bias
    instability in the text output), the data unit otherwise.
    """
    units = _UNITS.get(sensor or "")
    if units is None:
        return _DATA_UNIT.get(sensor, "u"), 1.0
    _, cat, factor = units["bias_instability"]
    return cat, factor


def plot_allan(adev_df: pd.DataFrame, fit: Mapping[str, Any] | None = None, *,
               ax=None, title: str | None = None, unit: str | None = None,
               catalogue: bool = True):
    """Log-log Allan deviation plot with confidence error bars and fitted lines.

    Parameters
    ----------
    adev_df
        Output of :func:`allan_deviation`.
    fit
        Output of :func:`fit_noise_terms` (one axis or a dict by axis): the
        fitted total is drawn dashed, each term that reaches 5 % of the fitted
        variance somewhere in the data range dotted.
    ax
        Matplotlib axes to draw into (default: a new figure).
    title, unit
        Title and ADEV unit label (default from ``attrs["sensor"]``).
    catalogue
        Plot the ADEV in the catalogue unit of the text output
        (:func:`adev_display_unit`: ``deg/h`` for gyros, ``ug`` for
        accelerometers; default) instead of the SI data unit.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    if ax is None:
        fig = Figure(figsize=(7.0, 5.0), layout="constrained")
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    axes = _df_axes(adev_df)
    tau = adev_df["tau"].to_numpy(dtype=np.float64)
    fits: dict[str, Any] = {}
    if fit is not None:
        fits = {axes[0]: fit} if "terms" in fit else dict(fit)
    dense = np.logspace(np.log10(tau[0]), np.log10(tau[-1]), 200) if tau.size else tau
    sensor = adev_df.attrs.get("sensor")
    if sensor is None and fits:
        sensor = next(iter(fits.values())).get("sensor")
    shown, k = adev_display_unit(sensor) if catalogue else (_DATA_UNIT.get(sensor, "u"), 1.0)
    for i, name in enumerate(axes):
        s = _sfx(name)
        adev = adev_df[f"adev{s}"].to_numpy(dtype=np.float64)
        color = f"C{i}"
        yerr = None
        if f"lower{s}" in adev_df.columns:
            yerr = k * np.vstack([adev - adev_df[f"lower{s}"].to_numpy(),
                                  adev_df[f"upper{s}"].to_numpy() - adev])
        ax.errorbar(tau, k * adev, yerr=yerr, fmt="o", ms=3, color=color, capsize=2, lw=1,
                    label=name or "ADEV")
        if name in fits:
            ax.plot(dense, k * _model(fits[name], dense), "--", color=color, lw=1.2,
                    label=f"fit {name}".strip())
            for term, entry in fits[name]["terms"].items():
                if entry["coefficient"] > 0 and entry["share"] >= 0.05:   # terms that matter
                    ax.plot(dense, k * _model(fits[name], dense, term), ":", color=color,
                            lw=0.9, alpha=0.8)
                    if len(axes) == 1:
                        j = len(dense) // 2
                        ax.annotate(term.replace("_", " "), (dense[j], k * _model(
                                    fits[name], dense[j:j + 1], term)[0]), fontsize=7,
                                    color=color)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cluster time τ [s]")
    ax.set_ylabel(f"Allan deviation [{unit or shown}]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return fig
