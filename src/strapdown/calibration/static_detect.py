"""Static-interval detector for turntable-free multi-position calibration (Tedaldi 2014).

Statistic (Tedaldi et al. 2014, sec. IV-A): the per-axis variance of the
accelerometer output over a centred sliding window of ``w`` samples,

.. math::

    \\varsigma(t) = \\sqrt{\\operatorname{var}_w(a_x)^2 + \\operatorname{var}_w(a_y)^2
                        + \\operatorname{var}_w(a_z)^2},

compared with ``k`` times the same statistic over the whole initial static
interval, :math:`\\varsigma_{init}`: a sample is static when
:math:`\\varsigma(t) < k\\,\\varsigma_{init}`. Runs of static samples are the
candidate intervals.

Initial static interval (``init_static=None``): found from the data as the first
stretch where the gyro is quiet: the sliding-window gyro standard deviation and the
sliding-window mean rate (relative to the first window) both stay below
``3 x`` the gyro standard deviation of the first window; it ends at the first sample
where either exceeds it. It must last at least ``3 window``.

Multiplier ``k`` (``threshold=None``): Tedaldi scans ``k`` and keeps the one that
minimises the calibration residual; that is available through ``score`` (a
callable of the accepted intervals returning the residual to minimise). Without
``score`` the grid :data:`K_GRID` is scanned and, for each ``k``, the number of
accepted intervals (at least ``min_duration`` long and passing the gyro checks) is
counted; the count that is stable over the widest range of ``k`` (in ``log k``;
ties: the larger count) is taken and ``k`` is the geometric centre of that range.
Low ``k`` fragments the poses by noise, high ``k`` merges them across slow moves;
the true count is the plateau between.

Gyro checks (hand-held poses show 1 deg/s of tremor, so no fixed limit): for each
candidate the gyro scatter (median over the candidate of the sliding-window
``|std(w)|``) and the mean rate (median of the sliding-window ``|mean(w) -
mean_init(w)|``; medians so that the slow ends of the moves do not count) are compared with ``median + 5 x 1.4826 MAD`` over the candidates (at least
``2 x median``); a candidate above either limit is rejected with the reason. A second
pass then also requires the sliding gyro mean rate of every sample to stay below twice
the rate limit, which trims turns about the vertical that the accelerometer cannot see.

References
----------
D. Tedaldi, A. Pretto, E. Menegatti, "A robust and easy to implement method for IMU
calibration without external equipments", ICRA 2014, 3042-3049.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from ..errors import InputError

__all__ = ["K_GRID", "StaticDetection", "detect_static_intervals"]

#: Multipliers ``k`` scanned when ``threshold=None``.
K_GRID = np.geomspace(1.5, 60.0, 33)
_AX = "xyz"


@dataclass
class StaticDetection:
    """Result of :func:`detect_static_intervals`.

    Attributes
    ----------
    intervals
        Accepted intervals ``(t0, t1, i0, i1)``: times of the first and last sample,
        slice indices (``i1`` exclusive). The initial interval is the first one.
    threshold
        Multiplier ``k`` used.
    init_static
        ``(t0, t1)`` of the initial static interval used for ``varsigma_init``.
    window
        Sliding window [s].
    table
        Per-candidate statistics (pandas DataFrame): start, end, duration, samples,
        mean_f (mean ``|f|``), accel_std_{x,y,z}, gyro_std_{x,y,z}, gyro_scatter,
        gyro_rate, accepted, reason (why a candidate was rejected, "" if accepted).
    scan
        DataFrame of the ``k`` scan (k, count, score) or None.
    limits
        The gyro limits derived from the data (``gyro_scatter``, ``gyro_rate``) [rad/s].
    """

    intervals: list
    threshold: float
    init_static: tuple
    window: float
    table: pd.DataFrame
    scan: pd.DataFrame | None = None
    limits: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return dict(intervals=[[float(a), float(b), int(c), int(d)]
                               for a, b, c, d in self.intervals],
                    threshold=float(self.threshold),
                    init_static=[float(x) for x in self.init_static],
                    window=float(self.window), limits={k: float(v) for k, v in
                                                       self.limits.items()},
                    table=self.table.to_dict(orient="records"))

    def report(self) -> pd.DataFrame:
        return self.table


def _moving(x: NDArray, w: int) -> tuple[NDArray, NDArray]:
    """Centred moving mean and variance over ``w`` samples (truncated at the ends)."""
    n = x.shape[0]
    x0 = x - x.mean(axis=0)
    c1 = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x0, axis=0)])
    c2 = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x0 ** 2, axis=0)])
    i = np.arange(n)
    lo = np.clip(i - w // 2, 0, n)
    hi = np.clip(i - w // 2 + w, 0, n)
    cnt = (hi - lo)[:, None]
    m = (c1[hi] - c1[lo]) / cnt
    v = np.clip((c2[hi] - c2[lo]) / cnt - m ** 2, 0.0, None)
    return m + x.mean(axis=0), v


def _runs(mask: NDArray) -> list[tuple[int, int]]:
    d = np.diff(np.r_[0, mask.astype(np.int8), 0])
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def _find_init(t: NDArray, gyro: NDArray, w: int) -> tuple[int, int]:
    """First quiet-gyro stretch (module notes); returns slice indices."""
    s0 = float(np.linalg.norm(gyro[:w].std(axis=0)))
    m0 = gyro[:w].mean(axis=0)
    gm, gv = _moving(gyro, w)
    quiet = (np.sqrt(gv.sum(axis=1)) < 3 * s0) & (np.linalg.norm(gm - m0, axis=1) < 3 * s0)
    bad = np.flatnonzero(~quiet[w // 2:])
    i1 = t.size if bad.size == 0 else int(bad[0]) + w // 2
    if i1 < 3 * w:
        raise InputError(f"no initial static interval found: the gyro is quiet for only "
                         f"{t[max(i1 - 1, 0)] - t[0]:.2f} s from the start (need "
                         f">= 3 windows); pass init_static (--init-static SECONDS on the "
                         "command line) or record a still start of about 30 s (Tedaldi's "
                         "protocol)")
    return 0, i1


def _limit(x: NDArray) -> float:
    med = float(np.median(x))
    mad = float(np.median(np.abs(x - med))) * 1.4826
    return max(med + 5 * mad, 2 * med)


def _candidates(t, gyro, accel, stat, level, k, nmin, g_init, gstat, fixed=None):
    """Candidates for multiplier ``k``: accel runs, then (second pass) trimmed where the
    sliding gyro mean rate exceeds twice the first pass's limit (turns about the
    vertical, invisible to the accelerometer)."""
    g_rt = gstat[1]
    tab, ivs, limits = _pass(t, gyro, accel, stat < k * level, nmin, g_init, gstat, fixed)
    if "gyro_rate" in limits:
        mask = (stat < k * level) & (g_rt < 2 * limits["gyro_rate"])
        tab1 = tab
        tab, ivs, _ = _pass(t, gyro, accel, mask, nmin, g_init, gstat, limits)
        # keep the first pass's rejections that the trimming removed altogether
        gone = [j for j in range(len(tab1)) if not tab1.loc[j, "accepted"] and not (
            len(tab) and np.any((tab["start"] <= tab1.loc[j, "end"])
                                & (tab["end"] >= tab1.loc[j, "start"])))]
        if gone:
            tab = pd.concat([tab, tab1.iloc[gone]], ignore_index=True)
            ivs = ivs + [None] * len(gone)
    return tab, ivs, limits


def _pass(t, gyro, accel, mask, nmin, g_init, gstat, fixed):
    rows, ivs = [], []
    g_sc, g_rt = gstat
    for i0, i1 in _runs(mask):
        a, g = accel[i0:i1], gyro[i0:i1]
        rows.append(dict(start=t[i0], end=t[i1 - 1], duration=t[i1 - 1] - t[i0],
                         samples=i1 - i0, mean_f=float(np.linalg.norm(a, axis=1).mean()),
                         **{f"accel_std_{c}": v for c, v in zip(_AX, a.std(axis=0))},
                         **{f"gyro_std_{c}": v for c, v in zip(_AX, g.std(axis=0))},
                         gyro_scatter=float(np.median(g_sc[i0:i1])),
                         gyro_rate=float(np.median(g_rt[i0:i1])),
                         accepted=True, reason=""))
        ivs.append((i0, i1))
    tab = pd.DataFrame(rows)
    limits = {}
    if len(rows) == 0:
        return tab, ivs, limits
    short = tab["samples"].to_numpy() < nmin
    tab.loc[short, "accepted"] = False
    tab.loc[short, "reason"] = "shorter than min_duration"
    ok = ~short
    if ok.sum() >= 3:
        for key, what in (("gyro_scatter", "gyro scatter"), ("gyro_rate", "gyro mean rate")):
            lim = _limit(tab.loc[ok, key].to_numpy()) if fixed is None else fixed[key]
            limits[key] = lim
            over = ok & (tab[key].to_numpy() > lim)
            for j in np.flatnonzero(over & tab["accepted"].to_numpy()):
                tab.loc[j, "reason"] = (f"{what} {np.rad2deg(tab.loc[j, key]):.3g} deg/s > "
                                        f"limit {np.rad2deg(lim):.3g} deg/s")
            tab.loc[over, "accepted"] = False
    return tab, ivs, limits


def detect_static_intervals(t: ArrayLike, gyro: ArrayLike, accel: ArrayLike, *,
                            init_static: float | tuple | None = None,
                            window: float | None = None, threshold: float | None = None,
                            min_duration: float | None = None,
                            score: Callable[[list], float] | None = None
                            ) -> StaticDetection:
    """Static intervals of a multi-position session (module notes, Tedaldi 2014).

    Parameters
    ----------
    t
        Sample times (n,) [s], increasing.
    gyro, accel
        Raw outputs (n, 3) [rad/s], [m/s^2].
    init_static
        Initial static interval: duration [s] from the start, ``(t0, t1)``, or None to
        find it from the quiet gyro (module notes).
    window
        Sliding window [s]; default 1 s (Tedaldi uses 2 s; 1 s keeps most of a 2-4 s
        hand-held pose).
    threshold
        The multiplier ``k``; None: chosen from the data (module notes).
    min_duration
        Shortest accepted interval [s]; default ``window``.
    score
        Optional ``score(intervals) -> float`` (e.g. the residual of a calibration on
        them) minimised over :data:`K_GRID` instead of the plateau rule.

    Returns
    -------
    StaticDetection
    """
    t = np.asarray(t, dtype=float)
    gyro = np.asarray(gyro, dtype=float)
    accel = np.asarray(accel, dtype=float)
    if t.ndim != 1 or gyro.shape != (t.size, 3) or accel.shape != (t.size, 3):
        raise InputError(f"t must be (n,), gyro and accel (n, 3); got {t.shape}, "
                         f"{gyro.shape}, {accel.shape}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(gyro))
            and np.all(np.isfinite(accel))):
        raise InputError("t, gyro and accel must be finite")
    if t.size < 10 or np.any(np.diff(t) <= 0):
        raise InputError("t must be increasing with at least 10 samples")
    dt = float(np.median(np.diff(t)))
    window = 1.0 if window is None else float(window)
    w = max(int(round(window / dt)), 3)
    min_duration = window if min_duration is None else float(min_duration)
    nmin = max(int(round(min_duration / dt)), 2)
    if init_static is None:
        j0, j1 = _find_init(t, gyro, w)
    else:
        a, b = ((t[0], t[0] + float(init_static)) if np.isscalar(init_static)
                else map(float, init_static))
        j0, j1 = int(np.searchsorted(t, a)), int(np.searchsorted(t, b, side="right"))
        if j1 - j0 < w:
            raise InputError(f"init_static {init_static!r} holds {j1 - j0} samples, fewer "
                             f"than one window ({w})")
    _, av = _moving(accel, w)
    stat = np.linalg.norm(av, axis=1)
    level = float(np.linalg.norm(accel[j0:j1].var(axis=0)))
    g_init = gyro[j0:j1].mean(axis=0)
    gm, gv = _moving(gyro, w)
    gstat = (np.sqrt(gv.sum(axis=1)), np.linalg.norm(gm - g_init, axis=1))
    if threshold is not None:
        k = float(threshold)
        scan = None
    else:
        counts, scores = [], []
        for kk in K_GRID:
            tab, ivs, _ = _candidates(t, gyro, accel, stat, level, kk, nmin, g_init, gstat)
            acc = tab["accepted"].to_numpy() if len(tab) else np.zeros(0, bool)
            counts.append(int(acc.sum()))
            if score is not None:
                sel = [(t[iv[0]], t[iv[1] - 1], iv[0], iv[1]) for iv, a in zip(ivs, acc) if a]
                scores.append(float(score(sel)) if sel else np.inf)
        counts = np.array(counts)
        if score is not None:
            k = float(K_GRID[int(np.argmin(scores))])
        else:
            best = (-1, -1, 0, 0)                  # (width, count, start, stop)
            j = 0
            while j < len(counts):
                e = j
                while e + 1 < len(counts) and counts[e + 1] == counts[j]:
                    e += 1
                if counts[j] > 0:
                    width = np.log(K_GRID[e] / K_GRID[j]) if e > j else 0.0
                    if (width, counts[j]) > best[:2]:
                        best = (width, counts[j], j, e)
                j = e + 1
            if best[1] <= 0:
                raise InputError("no static interval found for any threshold multiplier")
            k = float(np.sqrt(K_GRID[best[2]] * K_GRID[best[3]]))
        scan = pd.DataFrame(dict(k=K_GRID, count=counts,
                                 score=scores if score is not None else np.nan))
    tab, ivs, limits = _candidates(t, gyro, accel, stat, level, k, nmin, g_init, gstat)
    acc = tab["accepted"].to_numpy() if len(tab) else np.zeros(0, bool)
    intervals = [(float(t[iv[0]]), float(t[iv[1] - 1]), int(iv[0]), int(iv[1]))
                 for iv, a in zip(ivs, acc) if a]
    return StaticDetection(intervals, k, (float(t[j0]), float(t[j1 - 1])), window, tab,
                           scan, limits)
