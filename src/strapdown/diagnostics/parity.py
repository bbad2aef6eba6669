"""Parity-space fault detection, isolation and exclusion (FDI) for a redundant block.

Model (whitened)
----------------
With per-sensor white noise σ_i, divide every measurement by its σ:
``m_w = W m`` with ``W = diag(1/σ)``, ``H_w = W H``, so that
``m_w = H_w x + e_w``, ``e_w ~ N(0, I_n)``. Let ``V`` ((n-3) × n) be an
orthonormal basis of the left null space of ``H_w`` (``V H_w = 0``,
``V V^T = I``). The parity vector

.. math::

    p_k = V m_{w,k} = V e_{w,k} + V W f_k \\sim N(0, I_{n-3}) \\quad (f = 0)

is independent of the motion ``x`` (Potter & Suman [1]; Gustafsson [3], ch. 11).

Detection
---------
Over a sliding window of ``N = window`` samples ending at sample k,

.. math::

    T_k = \\sum_{j=k-N+1}^{k} |p_j|^2 \\sim \\chi^2((n-3) N) \\quad\\text{(no fault)},

and the alarm is ``T_k > h`` with ``h = F^{-1}_{\\chi^2((n-3)N)}(1 - P_{fa})``,
so that each test has false-alarm probability ``P_fa`` (Sturza [2]).

*False-alarm rate.* A test is made at every sample, so at a sample rate
``f_s`` the expected number of alarmed samples per hour is
``P_fa · f_s · 3600`` (e.g. ``1e-6 · 100 Hz · 3600 s = 0.36 /h``). Consecutive
windows share ``N - 1`` samples, so the tests are strongly correlated: false
alarms come in bursts, and the number of distinct false-alarm *events* per
hour lies between ``P_fa f_s 3600 / N`` and ``P_fa f_s 3600``. Only tests on
non-overlapping windows are independent Bernoulli(``P_fa``) trials.

Isolation
---------
For a bias ``b`` on sensor j during the window, ``p = v_j b / σ_j + noise``
with ``v_j`` the j-th column of ``V``. The generalized likelihood ratio (GLR)
for "bias on sensor j" maximizes over ``b``; with ``s = Σ_window p_j`` it is

.. math::

    g_j = \\frac{(v_j^T s)^2}{N\\,|v_j|^2},

and the isolated sensor is ``argmax_j g_j`` (evaluated only at alarms).
Isolation needs ``n - 3 >= 2`` and no two columns of ``V`` parallel (with
``n = 4`` every column is parallel: detection only). Sensors whose column is
parallel to another's are reported as ``-1`` (ambiguous).

Exclusion
---------
:meth:`ParityDetector.exclude_and_reconfigure` excludes a sensor once it is
isolated *persistently*: in at least ``confirm`` (default: a majority,
``window // 2 + 1``) of the last ``window`` samples. From that sample on the
vector is re-estimated by weighted least squares from the remaining sensors
and, while ``n_remaining >= 5`` (isolation still possible), a new detector on
the reduced block continues monitoring and may exclude further sensors (any
number of levels; with 4 sensors left monitoring stops, as a further fault
could be detected but not isolated).

References
----------
.. [1] J. E. Potter and M. C. Suman, "Thresholdless redundancy management with
   arrays of skewed instruments", AGARDograph AG-224, 1977, pp. 15-1 to 15-25.
.. [2] M. A. Sturza, "Navigation system integrity monitoring using redundant
   measurements", Navigation (J. Inst. Navigation) 35(4), 1988, pp. 483-501.
.. [3] F. Gustafsson, *Adaptive Filtering and Change Detection*, Wiley 2000,
   ch. 11 (parity space).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

from .block import COLLINEAR_TOL, RedundantBlock, _left_null_space, _sigma_vector

__all__ = ["ParityDetector", "DetectionResult", "TESTS"]

#: Detection statistics: ``"energy"`` Σ|p|² over the window ~ χ²((n-3) N) (any fault:
#: bias, noise increase, spikes); ``"mean"`` |Σ p|²/N ~ χ²(n-3), the GLR of a constant
#: bias over the window (√N more sensitive to a bias: a bias b on sensor j shifts it by
#: N b² |v_j|² / σ², the energy test's mean by the same amount against a spread √N
#: times larger); ``"both"``: either, each at pfa / 2.
TESTS = ("energy", "mean", "both")


@dataclass
class DetectionResult:
    """Output of :meth:`ParityDetector.run` (k = number of samples).

    Attributes
    ----------
    alarm : ndarray of bool, shape (k,)
        ``statistic > threshold``.
    statistic : ndarray, shape (k,)
        Window statistic ``T_k``; NaN for the first ``window - 1`` samples
        (window not yet full; no alarm there).
    threshold : float
        ``h`` (χ² quantile).
    isolated : ndarray of int, shape (k,)
        Isolated sensor at each alarm (0-based), ``-1`` without alarm or when
        isolation is impossible/ambiguous.
    first_alarm_time : float or None
        ``t`` of the first alarm.
    first_isolated_sensor : int or None
        The first sensor isolated (at the first alarm that isolates one).
    glr : ndarray, shape (k, n)
        The per-sensor GLR ``g_j`` (χ²(1) under no fault), NaN before the
        window is full.
    """

    alarm: np.ndarray
    statistic: np.ndarray
    threshold: float
    isolated: np.ndarray
    first_alarm_time: float | None
    first_isolated_sensor: int | None
    glr: np.ndarray | None = None


def _window_sum(x: np.ndarray, window: int) -> np.ndarray:
    """Sum over the trailing ``window`` rows (axis 0) by cumulative sums; NaN where not full."""
    c = np.cumsum(x, axis=0)
    out = np.full(x.shape, np.nan)
    if x.shape[0] >= window:
        out[window - 1] = c[window - 1]
        out[window:] = c[window:] - c[:-window]
    return out


class ParityDetector:
    """χ² parity-space fault detector with GLR isolation (module docstring).

    Parameters
    ----------
    block
        The redundant block.
    sigma
        White-noise σ per sample of each sensor, scalar or ``(n,)``, in the
        measurement unit.
    pfa
        False-alarm probability of one test (one window).
    window
        Window length N in samples (>= 1).
    confirm
        Number of samples within the last ``window`` that must isolate the
        same sensor before :meth:`exclude_and_reconfigure` excludes it;
        default the majority ``window // 2 + 1``.

    Attributes
    ----------
    V : ndarray, shape (n-3, n)
        Parity matrix of the whitened block (acts on ``m / σ``).
    threshold : float
        ``chi2.isf(pfa, (n-3) window)`` (= ``ppf(1 - pfa)``, computed without
        the cancellation of ``1 - pfa``).
    dof : int
        ``(n - 3) · window``.
    isolable : ndarray of bool, shape (n,)
        Sensors that the GLR can single out.
    """

    def __init__(self, block: RedundantBlock, sigma: float | ArrayLike, pfa: float = 1e-6,
                 window: int = 10, *, confirm: int | None = None, test: str = "energy") -> None:
        if test not in TESTS:
            raise ValueError(f"test must be one of {', '.join(TESTS)}, got {test!r}")
        self.test = test
        if not 0.0 < pfa < 1.0:
            raise ValueError(f"pfa must be in (0, 1), got {pfa!r}")
        if int(window) != window or window < 1:
            raise ValueError(f"window must be a positive integer, got {window!r}")
        self.block = block
        self.sigma = _sigma_vector(sigma, block.n)
        self.pfa = float(pfa)
        self.window = int(window)
        self.confirm = self.window // 2 + 1 if confirm is None else int(confirm)
        if not 1 <= self.confirm <= self.window:
            raise ValueError(f"confirm must be in 1..window, got {confirm!r}")
        # V of the whitened H: then p ~ N(0, I) whatever the σ_i (a plain V of H would
        # give a non-white p for unequal σ and a wrong χ² threshold).
        self.V = _left_null_space(block.H / self.sigma[:, None])
        self.dof = (block.n - 3) * self.window
        # "both": each test at pfa / 2 (Bonferroni), so the union keeps the design pfa
        p_each = self.pfa / 2.0 if test == "both" else self.pfa
        self.threshold_energy = float(stats.chi2.isf(p_each, self.dof))
        self.threshold_mean = float(stats.chi2.isf(p_each, block.n - 3))
        self.threshold = {"energy": self.threshold_energy, "mean": self.threshold_mean,
                          "both": 1.0}[test]
        colnorm = np.linalg.norm(self.V, axis=0)
        self._vn = self.V / np.where(colnorm > 0.0, colnorm, 1.0)
        cos = np.abs(self._vn.T @ self._vn)
        np.fill_diagonal(cos, 0.0)
        # A sensor whose parity column is (anti)parallel to another's gives the same GLR
        # for both: its fault cannot be told apart, so it is never isolated.
        self.isolable = (block.n - 3 >= 2) & (colnorm > 1e-12) & \
            ~np.any(cos > 1.0 - COLLINEAR_TOL, axis=1)

    def parity(self, m: ArrayLike) -> np.ndarray:
        """Whitened parity vectors ``(k, n-3)``, ~N(0, I) without fault."""
        mm = self.block._check_m(m)
        return (mm / self.sigma) @ self.V.T

    def run(self, t: ArrayLike, m: ArrayLike) -> DetectionResult:
        """Run the windowed χ² test and the GLR isolation on a record.

        Parameters
        ----------
        t
            ``(k,)`` times [s].
        m
            ``(k, n)`` measurements.

        Returns
        -------
        DetectionResult
        """
        tt = np.asarray(t, dtype=float)
        mm = self.block._check_m(m)
        if tt.shape != (mm.shape[0],):
            raise ValueError(f"t must have shape ({mm.shape[0]},), got {tt.shape}")
        p = self.parity(mm)
        s = _window_sum(p, self.window)                      # (k, n-3) Σ p over window
        energy = _window_sum(np.einsum("ij,ij->i", p, p), self.window)
        mean = np.einsum("ij,ij->i", s, s) / self.window     # |Σ p|² / N ~ χ²(n-3)
        if self.test == "energy":
            stat = energy
        elif self.test == "mean":
            stat = mean
        else:   # normalised: alarm when either test exceeds its own threshold
            stat = np.fmax(energy / self.threshold_energy, mean / self.threshold_mean)
        with np.errstate(invalid="ignore"):
            alarm = stat > self.threshold  # NaN (window not full) compares False
        glr = (s @ self._vn) ** 2 / self.window              # (k, n): (v_j^T s)^2/(N |v_j|^2)
        iso = np.full(mm.shape[0], -1, dtype=np.int64)
        if np.any(self.isolable) and alarm.any():
            best = np.argmax(np.where(np.isnan(glr[alarm]), -np.inf, glr[alarm]), axis=1)
            best = np.where(self.isolable[best], best, -1)
            iso[alarm] = best
        first_alarm = float(tt[np.argmax(alarm)]) if alarm.any() else None
        has_iso = iso >= 0
        first_iso = int(iso[np.argmax(has_iso)]) if has_iso.any() else None
        return DetectionResult(alarm=alarm, statistic=stat, threshold=self.threshold,
                               isolated=iso, first_alarm_time=first_alarm,
                               first_isolated_sensor=first_iso, glr=glr)

    def exclusion(self, result: DetectionResult) -> tuple[int | None, int | None]:
        """First persistent isolation: ``(sample index, sensor)`` or ``(None, None)``.

        A sensor is confirmed at the first sample where it was isolated in at
        least ``confirm`` of the last ``window`` samples.
        """
        iso = np.asarray(result.isolated)
        n = self.block.n
        if not np.any(iso >= 0):
            return None, None
        onehot = (iso[:, None] == np.arange(n)[None, :]).astype(np.int64)
        c = np.cumsum(onehot, axis=0)
        count = c.copy()
        count[self.window:] -= c[:-self.window]
        hit = count >= self.confirm
        if not hit.any():
            return None, None
        rows = np.nonzero(hit.any(axis=1))[0]
        k = int(rows[0])
        # Ties (two sensors confirmed at the same sample) go to the larger count.
        return k, int(np.argmax(count[k]))

    def exclude_and_reconfigure(self, t: ArrayLike, m: ArrayLike,
                                result: DetectionResult | None = None
                                ) -> tuple[np.ndarray, np.ndarray]:
        """Exclude persistently isolated sensors and re-estimate from the rest.

        Parameters
        ----------
        t, m
            The record given to :meth:`run`.
        result
            Its :meth:`run` result (computed if None).

        Returns
        -------
        x_est : ndarray, shape (k, 3)
            Weighted least squares ``(H_s^T W_s^2 H_s)^{-1} H_s^T W_s^2 m_s``
            on the healthy sensors of each sample (``H_s^+ m_s`` for equal σ).
        healthy : ndarray of bool, shape (k, n)
            Healthy mask over time: a sensor is False from its exclusion sample
            on (exclusion is permanent).

        Notes
        -----
        After each exclusion a new detector on the reduced block (same
        ``pfa``, ``window``, ``confirm``) runs from the exclusion sample on
        (its window refills first), as long as the reduced block can still
        isolate (``n_remaining >= 5``); the loop is over exclusion levels, never
        over samples.
        """
        tt = np.asarray(t, dtype=float)
        mm = self.block._check_m(m)
        k, n = mm.shape
        healthy = np.ones((k, n), dtype=bool)
        active = np.arange(n)
        det, res, start = self, (result if result is not None else self.run(tt, mm)), 0
        while True:
            k_ex, j = det.exclusion(res)
            if k_ex is None:
                break
            kg = start + k_ex
            healthy[kg:, active[j]] = False
            active = np.delete(active, j)
            if active.size < 5 or kg >= k:
                break  # 4 sensors left: a further fault is detectable, not isolable
            det = ParityDetector(self.block.subset(np.isin(np.arange(n), active)),
                                 self.sigma[active], self.pfa, self.window,
                                 confirm=self.confirm, test=self.test)
            start = kg
            res = det.run(tt[start:], mm[start:, active])
        return self._wls(mm, healthy), healthy

    def _wls(self, mm: np.ndarray, healthy: np.ndarray) -> np.ndarray:
        """Weighted LS per run of samples with the same healthy mask (few segments)."""
        k = mm.shape[0]
        x = np.empty((k, 3))
        change = np.nonzero(np.any(healthy[1:] != healthy[:-1], axis=1))[0] + 1
        bounds = np.concatenate([[0], change, [k]])
        for a, b in zip(bounds[:-1], bounds[1:]):
            mask = healthy[a]
            hw = self.block.H[mask] / self.sigma[mask, None]
            x[a:b] = (mm[a:b][:, mask] / self.sigma[mask]) @ np.linalg.pinv(hw).T
        return x
