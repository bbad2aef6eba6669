"""Thesis Fig. 2.14: analytic-alignment errors versus sensor errors, latitude and heading.

:func:`fig_2_14_data` evaluates the first-order error model of
:mod:`strapdown.alignment.error_model`
(:func:`~strapdown.alignment.error_model.alignment_errors`) for the four panels of the
thesis figure; :func:`plot_fig_2_14` draws them.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from .error_model import alignment_errors

__all__ = ["fig_2_14_data", "plot_fig_2_14"]


def fig_2_14_data(lat_deg: float = 50.0, gyro_error_deg_h: float = 0.01,
                  accel_error_g: float = 1e-4, heading_deg: float = 0.0,
                  n: int = 73) -> dict[str, pd.DataFrame]:
    """Data of thesis Fig. 2.14: alignment errors (Δψ0 1, Δϑ0 2, Δγ0 3) [arcmin].

    Four panels, as in the thesis caption (eq. 2.38): (a) versus the
    accelerometer error (φ, Δω, ψ0 fixed), (b) versus the gyro error (φ, Δg,
    ψ0 fixed), (c) versus latitude (Δg, Δω, ψ0 fixed), (d) versus the initial
    heading (Δg, Δω, φ fixed). The same error is put on all three axes of a
    triad (as the thesis's ``Δg_i``, ``Δω_i``), the body is level; values are
    the signed first-order errors of :func:`alignment_errors`. Panel (d) has
    its heading-error zeros at ψ0 = -45° and 135° (gyro term) shifted by the
    small accelerometer term.
    """
    g0 = 9.80665
    deg_h = math.radians(1.0) / 3600
    am = 60 * 180 / math.pi
    lat0, psi0 = math.radians(lat_deg), math.radians(heading_deg)

    def frame(x, name, lat, psi, acc, gyro):
        out = {name: x, "heading": [], "pitch": [], "roll": []}
        for la, ps, a, w in zip(lat, psi, acc, gyro):
            e = alignment_errors(la, ps, a, w, g=g0)
            for k in ("heading", "pitch", "roll"):
                out[k].append(float(e[k]) * am)
        return pd.DataFrame(out)

    acc = np.linspace(0.0, 2 * accel_error_g, n)
    gyr = np.linspace(0.0, 2 * gyro_error_deg_h, n)
    lats = np.linspace(0.0, 80.0, n)
    psis = np.linspace(-180.0, 180.0, n)
    one = np.ones(n)
    return {
        "a": frame(acc, "accel_error_g", lat0 * one, psi0 * one, acc * g0,
                   gyro_error_deg_h * deg_h * one),
        "b": frame(gyr, "gyro_error_deg_h", lat0 * one, psi0 * one, accel_error_g * g0 * one,
                   gyr * deg_h),
        "c": frame(lats, "lat_deg", np.radians(lats), psi0 * one, accel_error_g * g0 * one,
                   gyro_error_deg_h * deg_h * one),
        "d": frame(psis, "heading_deg", lat0 * one, np.radians(psis), accel_error_g * g0 * one,
                   gyro_error_deg_h * deg_h * one),
    }


def plot_fig_2_14(data: dict[str, pd.DataFrame] | None = None, path: Any = None):
    """Matplotlib figure of :func:`fig_2_14_data` (2x2 panels); saved to ``path`` if given."""
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    data = fig_2_14_data() if data is None else data
    fig, axes = plt.subplots(2, 2, figsize=(10, 7))
    titles = {"a": "a) φ=50°, Δω=0.01°/h, ψ0=0°", "b": "b) φ=50°, Δg=1e-4 g, ψ0=0°",
              "c": "c) Δg=1e-4 g, Δω=0.01°/h, ψ0=0°", "d": "d) Δg=1e-4 g, Δω=0.01°/h, φ=50°"}
    for ax, (key, df) in zip(axes.ravel(), data.items()):
        x = df.columns[0]
        # the accelerometer error in units of 1e-4 g, the gyro error in 0.001 deg/h
        # (readable ticks); the other axes are named with their units
        labels = {"accel_error_g": (1e4, "accelerometer error [1e-4 g]"),
                  "gyro_error_deg_h": (1e3, "gyro error [0.001 deg/h]"),
                  "lat_deg": (1.0, "latitude [deg]"), "heading_deg": (1.0, "initial heading [deg]")}
        k, xlabel = labels.get(x, (1.0, x))
        xs = df[x] * k
        for i, (col, lab) in enumerate((("heading", "Δψ0"), ("pitch", "Δϑ0"),
                                        ("roll", "Δγ0")), 1):
            ax.plot(xs, df[col], label=f"{i}: {lab}")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("error [arcmin]")
        ax.set_title(titles.get(key, key), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Analytic alignment errors (thesis Fig. 2.14, eq. 2.38)")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=110)
    return fig
