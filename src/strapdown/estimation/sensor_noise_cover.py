r"""The Allan-variance cover: the filter noise pair whose Allan variance covers a sensor's.

The error-state filter's model of one sensor triad -- white noise ``N_f`` plus a bias
random walk ``K_f`` -- has the Allan variance (IEEE Std 952-1997 Annex C)::

    A_f(T) = N_f² / T + K_f² T / 3                                   (1)

(:func:`filter_allan_variance`). For a sensor of Allan variance ``A_s(T)``,
:func:`cover_allan` takes, among the pairs ``(N_f², K_f²) >= 0`` with

    A_f(T) >= A_s(T)   for every T in [dt, 1e5 s]                    (2)

(``dt`` the sample interval, :data:`COVER_MAX` the upper end), the one that exceeds
the sensor least on average over the averaging times that matter for an aided INS,
``T ∈ [T_a, T_b] =`` :data:`BAND` ``= [1 s, 1000 s]``, i.e. the linear programme

    minimize  Σ_{T_j ∈ [T_a, T_b]} A_f(T_j) / A_s(T_j)   subject to (2)   (3)

on log-spaced grids (20 points per decade). Because (1) is linear in ``N_f²`` and
``K_f²``, (3) is a 2-variable LP, solved exactly by a walk along the vertices of its
feasible region (:func:`_solve_cover_lp`; no LP solver needed), with a split cover as
the fallback where the coefficients are beyond a solver's range (:func:`_split_cover`).
Why this criterion, how the sensor's curve is built from its error model and what it
gives for flicker, Gauss–Markov and random-walk biases is in
:mod:`strapdown.estimation.sensor_noise`.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["BAND", "COVER_MAX", "cover_allan", "filter_allan_variance"]

#: Averaging times [s] over which the mapped noise should exceed the sensor least (3).
BAND = (1.0, 1000.0)
#: Averaging times [s] over which the mapped noise covers the sensor, above ``dt`` (2).
COVER_MAX = 1.0e5
_PER_DECADE = 20
#: Relative margin on the covering Allan variance (tangency between grid points).
_MARGIN = 1e-4


def filter_allan_variance(T: Any, white: float, random_walk: float) -> np.ndarray:
    """Allan variance (1) of white noise ``white`` plus a random walk ``random_walk``.

    ``A_f(T) = white² / T + random_walk² T / 3`` [unit²] at averaging times ``T`` [s].
    """
    T = np.asarray(T, dtype=float)
    return white ** 2 / T + random_walk ** 2 * T / 3.0


def _grid(lo: float, hi: float) -> np.ndarray:
    n = max(2, int(math.ceil(_PER_DECADE * math.log10(hi / lo))) + 1)
    return np.logspace(math.log10(lo), math.log10(hi), n)


def cover_allan(avar, dt: float, band: tuple[float, float] = BAND,
                cover_max: float = COVER_MAX) -> tuple[float, float]:
    """White noise and random-walk density whose Allan variance covers ``avar``.

    Solves the linear programme (3) of the module docstring: the pair
    ``(N_f, K_f)`` with ``A_f(T) = N_f²/T + K_f² T/3 >= avar(T)`` for
    ``dt <= T <= cover_max`` that minimizes ``Σ A_f / avar`` over ``band``.

    Parameters
    ----------
    avar
        Callable: averaging times [s] (1-D array) -> sensor Allan variance (same shape).
    dt
        Sample interval [s] (shortest averaging time).
    band, cover_max
        Averaging times of the objective and upper end of the coverage [s].

    Returns
    -------
    (white, random_walk)
        ``N_f`` [unit·√s] and ``K_f`` [unit/√s].
    """
    lo = float(dt)
    if not (math.isfinite(lo) and lo > 0):
        raise ValueError(f"dt must be finite and > 0, got {dt!r}")
    T_c = _grid(lo, max(cover_max, 10 * lo))
    a_c = np.asarray(avar(T_c), dtype=float)
    b_lo, b_hi = max(band[0], lo), max(band[1], 10 * max(band[0], lo))
    T_o = _grid(b_lo, b_hi)
    a_o = np.asarray(avar(T_o), dtype=float)
    if not (np.all(np.isfinite(a_c)) and np.all(a_c >= 0) and np.all(np.isfinite(a_o))):
        raise ValueError("sensor Allan variance must be finite and >= 0")
    pos = a_c > 0
    if not pos.any():
        return 0.0, 0.0
    # scale the unknowns: x1 = s1 y1, x2 = s2 y2 with the constraints of order one
    s1 = float(np.max(a_c * T_c))
    s2 = float(np.max(3.0 * a_c / T_c))
    ref = np.maximum(a_o, np.max(a_o) * 1e-30)
    c = np.array([np.sum(s1 / T_o / ref), np.sum(s2 * T_o / 3.0 / ref)])
    c = c / np.max(c)
    # a point whose variance is negligible against both terms' scales cannot bind; dropping
    # it keeps the coefficients within the solver's range (HiGHS "model error" otherwise,
    # e.g. the grade_esg preset: flicker of 1e-5 deg/h next to its white noise)
    pos &= (a_c * T_c > 1e-12 * s1) | (3.0 * a_c / T_c > 1e-12 * s2)
    # (s1/T y1 + s2 T/3 y2) / a >= 1 where a > 0
    y = _solve_cover_lp(c, np.column_stack([s1 / T_c[pos] / a_c[pos],
                                            s2 * T_c[pos] / 3.0 / a_c[pos]]))
    if y is not None:
        x1, x2 = y[0] * s1, y[1] * s2
    else:
        # coefficients beyond the solver's range (quantization ~1e-6 next to a 1e-17
        # flicker floor, e.g. grade_ring_laser): the split cover -- white noise covering
        # every T <= T*, random walk every T >= T*, each with margin 2 -- at the best T*
        x1, x2 = _split_cover(T_c, a_c, T_o, ref)
    # guard the solver's tolerance and the grid: scale up to coverage on a 10x denser grid
    T_d = np.logspace(math.log10(T_c[0]), math.log10(T_c[-1]), 10 * T_c.size)
    a_d = np.asarray(avar(T_d), dtype=float)
    ok = a_d > 0
    ratio = float(np.min(filter_allan_variance(T_d[ok], math.sqrt(x1), math.sqrt(x2))
                         / a_d[ok]))
    scale = max(1.0, 1.0 / ratio) * (1.0 + _MARGIN)   # margin for between the grid points
    x1, x2 = x1 * scale, x2 * scale
    return math.sqrt(x1), math.sqrt(x2)


#: largest constraint coefficient of the LP of :func:`cover_allan` that is solved (the
#: limit of the HiGHS solver the cover was first computed with, ``large_matrix_value``)
_LP_MAX_COEF = 1e15


def _solve_cover_lp(c: np.ndarray, a: np.ndarray) -> tuple[float, float] | None:
    """Exact minimum of the two-variable linear programme of :func:`cover_allan`.

    ``minimize c1 y1 + c2 y2  subject to  a_i1 y1 + a_i2 y2 >= 1,  y >= 0``
    with ``c > 0`` and ``a_i1, a_i2 > 0``. The feasible region is convex and
    unbounded up and right; its lower boundary ``y2 = max(0, max_i (1 - a_i1 y1) / a_i2)``
    is a convex, piecewise-linear, decreasing function of ``y1`` and the optimum of
    a bounded LP is one of its vertices (Chvátal 1983, *Linear Programming*, ch. 3;
    Megiddo 1983 for the two-variable case). The walk starts at the vertex on the
    ``y2`` axis, ``(0, max_i 1/a_i2)``, and follows the boundary to the right while
    the objective decreases along the current edge, ``c1 - c2 a_j1/a_j2 < 0``; the
    next vertex is the first crossing of a flatter constraint line,
    ``y1 = (a_i2 - a_j2) / (a_j1 a_i2 - a_i1 a_j2)``, or the ``y1`` axis at
    ``1 / a_j1``. Each edge is flatter than the last: at most ``m + 1`` steps,
    ``O(m)`` each (``m`` constraints, ~150).

    Parameters
    ----------
    c
        Objective coefficients (2,), both > 0.
    a
        Constraint rows (m, 2), all > 0.

    Returns
    -------
    (y1, y2) or None
        The minimizer; None (not solved, the caller falls back) when a coefficient
        is beyond :data:`_LP_MAX_COEF` or not finite and > 0.
    """
    c = np.asarray(c, dtype=float)
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return 0.0, 0.0
    if not (np.all(np.isfinite(a)) and np.all(a > 0) and np.all(c > 0)
            and float(np.max(a)) <= _LP_MAX_COEF):
        return None
    a1, a2 = a[:, 0], a[:, 1]
    slope = a1 / a2                        # the boundary line i falls by slope_i per unit y1
    # start: the highest line at y1 = 0 (smallest a_i2), the flattest of those
    top = np.flatnonzero(a2 == np.min(a2))
    j = int(top[np.argmin(slope[top])])
    y1, y2 = 0.0, 1.0 / float(a2[j])
    while c[0] - c[1] * slope[j] < 0.0:    # the objective falls along edge j
        flat = np.flatnonzero(slope < slope[j])
        u_axis = 1.0 / float(a1[j])
        if flat.size:
            det = a1[j] * a2[flat] - a1[flat] * a2[j]
            u = (a2[flat] - a2[j]) / det
            u_min = float(np.min(u))
        if not flat.size or u_axis <= u_min:
            return u_axis, 0.0             # on the y1 axis: the objective rises beyond
        nxt = flat[u == u_min]
        i = int(nxt[np.argmin(slope[nxt])])
        det_i = float(a1[j] * a2[i] - a1[i] * a2[j])
        y1 = max(float(a2[i] - a2[j]) / det_i, 0.0)    # >= 0 but for rounding
        y2 = max(float(a1[j] - a1[i]) / det_i, 0.0)
        j = i
    return y1, y2


def _split_cover(T_c: np.ndarray, a_c: np.ndarray, T_o: np.ndarray, ref: np.ndarray
                 ) -> tuple[float, float]:
    """``(N², K²)`` with ``N²/T >= 2 a(T)`` for ``T <= T*`` and ``K² T/3 >= 2 a(T)`` for
    ``T >= T*`` (so ``A_f >= a`` everywhere), ``T*`` on the grid minimizing the objective
    ``Σ A_f / a`` over the band (the fallback of :func:`cover_allan`)."""
    best = (math.inf, 0.0, 0.0)
    for k in range(len(T_c) + 1):
        n2 = 2.0 * float(np.max(a_c[:k] * T_c[:k])) if k else 0.0
        k2 = 2.0 * float(np.max(3.0 * a_c[k:] / T_c[k:])) if k < len(T_c) else 0.0
        cost = float(np.sum((n2 / T_o + k2 * T_o / 3.0) / ref))
        if cost < best[0]:
            best = (cost, n2, k2)
    return best[1], best[2]
