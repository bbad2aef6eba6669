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

GNSS gating (``gnss=`` of :func:`detect_standstill`): a standstill cannot
contain a GNSS epoch whose horizontal speed exceeds ``gnss_speed_threshold``
(the fix velocity, or a least-squares line through the positions of the 5 s
around the epoch, less 3 σ of that line's speed: about 2.4 m/s of allowance
at 1 Hz with 2 m position noise). The detected intervals are
cut around every such epoch (one GNSS interval on either side, since the
speed is a mean over it) and the pieces shorter than ``min_duration`` are
dropped. On the Kingston 2008 drive (10 Hz tactical IMU) with a too
permissive detector noise, ``3 sqrt(f) x (1 deg/sqrt(h), 0.5 m/s/sqrt(h))``,
1472 of 11353 ZUPT epochs (10 Hz) fall where the SPAN speed exceeds 0.5 m/s
(up to 13.9 m/s); with the 0.5 m/s gate none does (largest 0.47 m/s).
"""
from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike

from ..errors import InputError
from .filters import chi2_ppf

__all__ = ["shoe_statistic", "detect_standstill", "standstill_epochs", "gnss_moving_epochs"]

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
                      max_gap: float | None = None, gnss: pd.DataFrame | None = None,
                      gnss_speed_threshold: float = 0.5) -> pd.DataFrame:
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
    gnss
        Optional GNSS fixes (index or column ``t``; ``VN, VE`` or positions
        only): the intervals are cut around the epochs moving faster than
        ``gnss_speed_threshold`` [m/s] (module notes).

    Returns
    -------
    pandas.DataFrame
        One row per interval: ``t_start, t_end`` [s], ``mean_statistic``.
    """
    t = np.asarray(t, dtype=float)
    T = shoe_statistic(t, dtheta, dv, window, sigma_gyro, sigma_accel, gravity)
    W = max(3, int(round(window / np.median(np.diff(t)))))
    gamma = float(chi2_ppf(0.999, 6 * W) / W) if threshold is None else float(threshold)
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
    out = pd.DataFrame(rows, columns=["t_start", "t_end", "mean_statistic"])
    if gnss is not None and len(out):
        out = _gate_with_gnss(out, gnss, float(gnss_speed_threshold), float(min_duration))
    return out


def gnss_moving_epochs(gnss: pd.DataFrame, speed_threshold: float) -> tuple[np.ndarray,
                                                                            np.ndarray]:
    """GNSS epochs [s] and a mask of those moving faster than ``speed_threshold`` [m/s].

    The speed is the fix velocity, or without ``VN, VE`` a line through the
    positions of the 5 s around the epoch, counted as moving only if it
    exceeds the threshold by 3 σ of its noise.
    """
    from ..alignment.inmotion import gnss_track

    if not speed_threshold > 0:
        raise ValueError("gnss_speed_threshold must be > 0")
    tr = gnss_track(gnss, velocity_window=5.0)
    allow = speed_threshold + (3.0 * tr.sigma_vel if tr.source == "positions" else 0.0)
    return tr.t, tr.speed > allow


def _gate_with_gnss(intervals: pd.DataFrame, gnss: pd.DataFrame, threshold: float,
                    min_duration: float) -> pd.DataFrame:
    tg, moving = gnss_moving_epochs(gnss, threshold)
    dtg = np.diff(tg)
    before = np.r_[dtg[:1], dtg][moving]          # the speed is a mean over the intervals
    after = np.r_[dtg, dtg[-1:]][moving]
    cut_lo, cut_hi = tg[moving] - before, tg[moving] + after
    rows = []
    for a, b, m in intervals.itertuples(index=False):        # few intervals: plain loop
        pieces = [(a, b)]
        hit = np.flatnonzero((cut_hi > a) & (cut_lo < b))
        for lo, hi in zip(cut_lo[hit], cut_hi[hit]):
            pieces = [p for q in pieces for p in ((q[0], min(q[1], lo)), (max(q[0], hi), q[1]))
                      if p[1] > p[0]]
        rows += [(p0, p1, m) for p0, p1 in pieces if p1 - p0 >= min_duration]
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
