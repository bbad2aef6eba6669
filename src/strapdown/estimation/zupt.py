"""Standstill detection from the IMU, for zero-velocity updates (ZUPT).

The detector is the stance-hypothesis optimal detector ("SHOE") of Skog,
Händel, Nilsson & Rantakokko, *Zero-velocity detection — an algorithm
evaluation*, IEEE Trans. Biomed. Eng. 57 (11), 2010, eq. (12): over a window of
``W`` samples with specific force ``f_j`` and angular rate ``w_j``,

.. math::

    T = \\frac{1}{W} \\sum_j \\left( \\frac{1}{\\sigma_a^2}
        \\left\\| f_j - g \\frac{\\bar f}{\\|\\bar f\\|} \\right\\|^2
        + \\frac{1}{\\sigma_g^2} \\|w_j\\|^2 \\right),

and the IMU stands still where ``T < gamma``. With ``sigma_a``, ``sigma_g`` the
per-sample noise of the sensors, ``W T`` is about χ² with ``6 W`` degrees of
freedom at rest (mean 6, variance ``12 / W``) (Earth rate and the gravity model error neglected), so the default
threshold is its 0.999 quantile divided by ``W``. Computed with cumulative sums
(``sum ||f - g u||^2 = sum ||f||^2 - 2 g W ||f̄|| + W g^2``), no Python loop
per sample.

A vehicle moving at constant velocity on a straight, smooth road is
indistinguishable from one at rest to any IMU-only detector; use it where stops
are expected (a car at traffic lights, a pedestrian's stance phase) and check
against the odometer when there is one.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy.stats import chi2

from ..errors import InputError

__all__ = ["shoe_statistic", "detect_standstill", "standstill_epochs"]

G0 = 9.80665


def _window_sum(x: np.ndarray, w: int) -> np.ndarray:
    """Centered moving sum over ``w`` samples (shorter windows at the ends are scaled up)."""
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)])
    n = len(x)
    lo = np.clip(np.arange(n) - w // 2, 0, n)
    hi = np.clip(lo + w, 0, n)
    lo = np.clip(hi - w, 0, n)
    return (c[hi] - c[lo]) * (w / (hi - lo)).reshape((-1,) + (1,) * (x.ndim - 1))


def shoe_statistic(t: ArrayLike, dtheta: ArrayLike, dv: ArrayLike, window: float,
                   sigma_gyro: float, sigma_accel: float, gravity: float = G0) -> np.ndarray:
    """SHOE test statistic ``T`` (module notes) at every IMU sample.

    Parameters
    ----------
    t, dtheta, dv
        Time [s] and increments [rad, m/s] (FRD); row 0 is the initial time.
    window
        Window length [s] (centered on each sample).
    sigma_gyro, sigma_accel
        Per-sample noise σ of the rate [rad/s] and specific force [m/s^2]
        (``ARW * sqrt(f_imu)``, ``VRW * sqrt(f_imu)``), plus whatever vibration
        a standing vehicle has (engine idling).
    gravity
        Local gravity magnitude [m/s^2].
    """
    t = np.asarray(t, dtype=float)
    dt = np.diff(t)
    if len(t) < 3 or np.any(dt <= 0):
        raise InputError("standstill detection needs >= 3 samples with increasing time stamps")
    if not (sigma_gyro > 0 and sigma_accel > 0 and window > 0):
        raise ValueError("sigma_gyro, sigma_accel and window must be > 0")
    w_b = np.asarray(dtheta, dtype=float)[1:] / dt[:, None]
    f_b = np.asarray(dv, dtype=float)[1:] / dt[:, None]
    w_b = np.vstack([w_b[:1], w_b])
    f_b = np.vstack([f_b[:1], f_b])
    W = max(3, int(round(window / np.median(dt))))
    if W > len(t):
        raise ValueError(f"window {window} s is longer than the record")
    f_sum = _window_sum(f_b, W)
    f2 = _window_sum(np.einsum("ij,ij->i", f_b, f_b), W)
    w2 = _window_sum(np.einsum("ij,ij->i", w_b, w_b), W)
    acc = f2 - 2.0 * gravity * np.linalg.norm(f_sum, axis=1) + W * gravity ** 2
    return (acc / sigma_accel ** 2 + w2 / sigma_gyro ** 2) / W


def detect_standstill(t: ArrayLike, dtheta: ArrayLike, dv: ArrayLike, *, window: float = 0.5,
                      sigma_gyro: float, sigma_accel: float, gravity: float = G0,
                      threshold: float | None = None, min_duration: float = 1.0,
                      max_gap: float | None = None) -> pd.DataFrame:
    """Standstill intervals of an IMU record (SHOE detector, module notes).

    Parameters
    ----------
    t, dtheta, dv, window, sigma_gyro, sigma_accel, gravity
        As :func:`shoe_statistic`.
    threshold
        ``gamma``; default ``chi2.ppf(0.999, 6 W) / W``.
    min_duration
        Shorter detections are dropped [s] (a vehicle passing smoothly
        through a low-dynamics instant).
    max_gap
        "Moving" gaps up to this long [s] between two detections are merged
        into one standstill (default: the window; at rest ``T`` exceeds the
        0.999 threshold now and then by chance, and a real start of motion
        lasts longer than a window).

    Returns
    -------
    pandas.DataFrame
        One row per interval: ``t_start, t_end`` [s], ``mean_statistic``.
    """
    t = np.asarray(t, dtype=float)
    T = shoe_statistic(t, dtheta, dv, window, sigma_gyro, sigma_accel, gravity)
    W = max(3, int(round(window / np.median(np.diff(t)))))
    gamma = float(chi2.ppf(0.999, 6 * W) / W) if threshold is None else float(threshold)
    still = T < gamma
    edges = np.flatnonzero(np.diff(np.r_[0, still.astype(np.int8), 0]))
    gap = window if max_gap is None else float(max_gap)
    runs: list[list[int]] = []
    for a, b in zip(edges[::2], edges[1::2]):
        if runs and t[a] - t[runs[-1][1] - 1] <= gap:
            runs[-1][1] = b
        else:
            runs.append([a, b])
    rows = [(t[a], t[b - 1], float(T[a:b].mean())) for a, b in runs
            if t[b - 1] - t[a] >= min_duration]
    return pd.DataFrame(rows, columns=["t_start", "t_end", "mean_statistic"])


def standstill_epochs(intervals: pd.DataFrame, rate: float, sigma_v: float | None = None,
                      margin: float = 0.0) -> pd.DataFrame:
    """ZUPT epochs at ``rate`` [Hz] inside standstill intervals (the ``zupt`` input of
    :func:`strapdown.estimation.integration.integrate`).

    ``margin`` [s] is trimmed from both ends of each interval (the detector's
    window smears the edges by half its length). With ``sigma_v`` [m/s] a
    ``sigma_v`` column is added.
    """
    if not rate > 0:
        raise ValueError("rate must be > 0")
    parts = []
    for a, b in zip(intervals["t_start"].to_numpy(float), intervals["t_end"].to_numpy(float)):
        a, b = a + margin, b - margin
        if b >= a:
            parts.append(a + np.arange(int(np.floor((b - a) * rate)) + 1) / rate)
    tz = np.concatenate(parts) if parts else np.empty(0)
    out = pd.DataFrame(index=pd.Index(tz, name="t"))
    if sigma_v is not None:
        out["sigma_v"] = float(sigma_v)
    return out
