"""Adaptive Kalman filters: the innovation-based filter and the Jazwinski filter (thesis sec. 3.3).

Both are :class:`~strapdown.estimation.filters.KalmanFilter` subclasses with the same
model and interface (``predict(Phi, Q, G=None)``, ``update(z, H, R, ...) ->
UpdateRecord``, covariance health and χ² gating of :mod:`strapdown.estimation.filters`)
that estimate what the plain filter takes as known:

* :class:`AdaptiveKalmanFilter` -- the innovation statistics over a sliding window,
  and from them an excess process noise (``mode="q"``, thesis eq. 3.27-3.28) or a
  fading factor on the predicted covariance (``mode="scale"``);
* :class:`JazwinskiFilter` -- a maximum-likelihood intensity ``q̂`` of the process
  noise from the innovations of a window that is narrowed in manoeuvres
  (thesis eq. 3.29-3.38), flagged by :func:`manoeuvre_detector`.

References
----------
Thesis ch. 3, sec. 3.3 (eq. 3.27-3.38).
A. H. Jazwinski, *Stochastic Processes and Filtering Theory*, Academic Press,
1970, sec. 8.x (adaptive noise estimation).
R. K. Mehra, "On the identification of variances and adaptive Kalman
filtering", IEEE TAC 15(2), 1970.
A. H. Mohamed, K. P. Schwarz, "Adaptive Kalman filtering for INS/GPS",
J. Geodesy 73, 1999.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np
from scipy.linalg import cho_solve

from .filters import KalmanFilter, UpdateRecord, _as_mat, _as_vec

__all__ = ["AdaptiveKalmanFilter", "JazwinskiFilter", "manoeuvre_detector"]


def manoeuvre_detector(acc_norm, threshold: float, hold: int = 0):
    """Flag manoeuvres / overloads from a (GNSS-derived) acceleration magnitude.

    ``flag_k = |a_k| > threshold``, optionally held true for ``hold`` further
    samples after each exceedance (thesis sec. 3.3: the Jazwinski window is
    narrowed when an overload is registered from GPS signals).

    Parameters
    ----------
    acc_norm : float or array_like (N,)
        Acceleration magnitude [m/s^2] (e.g. ``|dV_gnss/dt - g|`` or the
        horizontal component; the choice is the caller's).
    threshold : float
        Overload threshold [m/s^2].
    hold : int
        Number of samples the flag is extended after an exceedance.

    Returns
    -------
    bool or ndarray of bool
    """
    a = np.asarray(acc_norm, dtype=float)
    flag = np.abs(a) > threshold
    if a.ndim == 0:
        return bool(flag)
    if hold > 0 and flag.any():
        out = flag.copy()
        idx = np.flatnonzero(flag)
        for i in idx:
            out[i : i + hold + 1] = True
        flag = out
    return flag


class AdaptiveKalmanFilter(KalmanFilter):
    """Innovation-based adaptive Kalman filter (thesis eq. 3.27-3.28; Mehra 1970; Mohamed & Schwarz 1999).

    The innovation statistics ``M[ν νᵀ]`` are estimated from the innovation
    sequence (thesis eq. 3.28), over all past epochs (``window=None``, growing
    mean) or the last ``window`` of them (sliding window). Two corrections:

    ``mode="q"`` (default, thesis eq. 3.27; Mohamed & Schwarz 1999 eq. 26-28):
        the process noise is corrected by the innovation statistics mapped
        into the state by the gains actually used. Per epoch ``j`` (all
        accepted updates between two predictions, of any measurement type),
        ``Δx_j = Σ K ν`` is the total state correction and
        ``ΔP_j = Σ K S Kᵀ`` (= ``P⁻ - P⁺``) its covariance predicted by the
        filter; ``E[Δx Δxᵀ] = ΔP`` when the filter is consistent
        (``M[ν νᵀ] = S``). The excess ``Q̂ = (1/N) Σ_j (Δx_j Δx_jᵀ - ΔP_j)``
        is the thesis's ``K (Ĉ_ν - S) Kᵀ`` and the a-priori covariance is
        ``P⁻ = Φ P Φᵀ + Q + diag(max(0, diag Q̂))``. Each innovation is
        multiplied by its own gain, so position and velocity innovations (of
        different units) are never pooled; the comparison is state by state
        (unit-free); the result is PSD; and once the inflated ``P`` matches
        the actual innovations the excess vanishes (no ratchet: the plain
        ``K Ĉ_ν Kᵀ`` of Mohamed & Schwarz equals ``P⁻ - P⁺`` for *any*
        consistent ``Q``, so taking the larger of it and ``Q`` only grows).
        The nominal ``Q`` is used while fewer than ``min_samples`` epochs are
        stored.
    ``mode="scale"`` (covariance matching / fading factor):
        ``α = max(1, (tr Ĉ_ν - tr R) / tr(H P⁻ Hᵀ))`` and ``P⁻ ← α P⁻``
        before the gain is computed, with ``Ĉ_ν`` kept per measurement
        ``channel`` (default: the measurement dimension).

    Caveat (observed in development runs): ``Q̂`` lies in the span of the
    corrections, so states that no measurement corrects are not inflated. On a
    constant-velocity model with position-only fixes and Q 100x too small the
    ``"scale"`` mode held only ~80 % of the errors inside 3σ; with
    position+velocity fixes both modes stay consistent (see the tests).

    Innovations rejected by the gate are not added to the statistics.
    """

    def __init__(self, x0, P0, *, window: int | None = 20, mode: str = "q",
                 min_samples: int = 5, **kw):
        super().__init__(x0, P0, **kw)
        if mode not in ("q", "scale"):
            raise ValueError("mode must be 'q' or 'scale'")
        if window is not None and window < 1:
            raise ValueError("window must be >= 1 or None")
        self.window = window
        self.mode = mode
        self.min_samples = int(min_samples)
        self._stats: dict = {}           # channel -> [deque of outer products, sum, count]
        self._dx = None                  # correction accumulated since the last predict
        self._dP = None                  # its predicted covariance (sum of P⁻ - P⁺)
        self._q_add = None               # adapted addition to the diagonal of Q
        self.alpha = 1.0
        self.Q_hat = None

    def _add(self, channel, v) -> None:
        outer = np.outer(v, v)
        st = self._stats.get(channel)
        if st is None or st[1].shape != outer.shape:
            st = self._stats[channel] = [deque(maxlen=self.window), np.zeros_like(outer), 0]
        if self.window is None:
            st[1] = st[1] + outer
        else:
            st[0].append(outer)
        st[2] += 1

    def _add_excess(self, E) -> None:
        """Store one epoch's ``Δx Δxᵀ - ΔP`` (channel ``"dx"``)."""
        st = self._stats.get("dx")
        if st is None:
            st = self._stats["dx"] = [deque(maxlen=self.window), np.zeros_like(E), 0]
        if self.window is None:
            st[1] = st[1] + E
        else:
            st[0].append(E)
        st[2] += 1

    def _mean(self, channel):
        """``(mean outer product, count)`` of a channel's statistics (``None, 0`` if empty)."""
        st = self._stats.get(channel)
        if st is None or st[2] == 0:
            return None, 0
        if self.window is None:
            return st[1] / st[2], st[2]
        return np.mean(np.array(st[0]), axis=0), len(st[0])

    def predict(self, Phi, Q, G=None) -> None:
        """``P⁻ = Φ P Φᵀ + Q_eff`` with ``Q_eff`` from thesis eq. 3.27 (see class doc)."""
        Phi = np.asarray(Phi, dtype=float)
        Qn = self._process_noise(Q, G)
        Qeff = Qn
        if self.mode == "q":
            if self._dx is not None:
                self._add_excess(np.outer(self._dx, self._dx) - self._dP)
                self._dx = self._dP = None
                Eh, cnt = self._mean("dx")
                if cnt >= self.min_samples:
                    if self._q_add is None:
                        self._q_add = np.zeros(self.n)
                    gain = 1.0 / (cnt if self.window is None else self.window)
                    self._q_add = np.maximum(0.0, self._q_add + gain * np.diagonal(Eh))
            if self._q_add is not None:
                self.Q_hat = np.diag(self._q_add)
                Qeff = Qn + self.Q_hat
        x_f, P_f = self.x, self.P
        self.x = Phi @ self.x
        self.P = Phi @ self.P @ Phi.T + Qeff
        self._check_cov("adaptive predict")
        if self.history is not None:
            self.history.add_prediction(x_f, P_f, Phi, self.x, self.P)

    def update(self, z, H, R, channel=None) -> UpdateRecord:
        """Kalman update (:meth:`KalmanFilter.update`) feeding the innovation statistics.

        ``channel``: key of the measurement type for ``mode="scale"`` (e.g.
        ``"gnss_pos"``); default the measurement dimension.
        """
        zv = _as_vec(z)
        key = zv.size if channel is None else channel
        if self.mode == "scale":
            C, cnt = self._mean(key)
            Hm = np.asarray(H, dtype=float).reshape(zv.size, self.n)
            Rm = _as_mat(R)
            self.alpha = 1.0
            if C is not None and cnt >= self.min_samples and C.shape[0] == zv.size:
                hph = float(np.trace(Hm @ self.P @ Hm.T))
                if hph > 0:
                    self.alpha = max(1.0, (float(np.trace(C)) - float(np.trace(Rm))) / hph)
                    self.P = self.alpha * self.P
        x_before, P_before = self.x.copy(), self.P.copy()
        rec = super().update(z, H, R)
        if rec.accepted:
            if self.mode == "scale":
                self._add(key, rec.innovation)
            else:
                dx, dP = self.x - x_before, P_before - self.P
                self._dx = dx if self._dx is None else self._dx + dx
                self._dP = dP if self._dP is None else self._dP + dP
        rec.info.update(alpha=self.alpha, n_stat=self._mean("dx" if self.mode == "q" else key)[1])
        return rec


class JazwinskiFilter(KalmanFilter):
    """Jazwinski adaptive filter: ML estimate of the process-noise intensity q (thesis eq. 3.34-3.37).

    Model ``Q_k = Q₀ + q̂ I_r`` for the noise ``w`` entering through ``G``
    (thesis: ``Q = q I``; Q₀ is the nominal value given to ``predict``).
    For each accepted scalar measurement component i (row ``h_i`` of H),
    Jazwinski's maximum-likelihood condition ``ν² = M[ν²]`` (eq. 3.35-3.36)
    gives

    .. math::

        q_k = \\frac{\\nu_i^2 - h_i (\\Phi P \\Phi^T + G Q_0 G^T) h_i^T - R_{ii}}
                    {h_i G G^T h_i^T}

    and, averaged over the last ``N`` epochs (Jazwinski 1970 sec. 8.x, the
    windowed form), ``q̂ = max(0, Σ numerators / Σ denominators)``.  The
    a-priori covariance of the next step is ``P⁻ = Φ P Φᵀ + G (Q₀ + q̂ I) Gᵀ``
    (eq. 3.37).

    Window control: ``update(..., manoeuvre=True)`` narrows the window to
    ``window_min`` (recent innovations get the weight); each steady epoch
    widens it by one, back to ``window_max``.  Use
    :func:`manoeuvre_detector` on GNSS-derived acceleration for the flag.

    Caveat (thesis eq. 3.38): when ``‖Q‖ ≪ ‖R‖`` a single-step q sample has a
    standard deviation of about ``2 S / (h G Gᵀ hᵀ)``, so q̂ is very noisy. A
    long window and measurements that sense the noise directly (e.g. velocity)
    are needed. ``significance = k > 0`` (default 0, the plain ML estimate of
    the thesis) subtracts ``k`` standard deviations of the window's numerator
    sum (``Σ 2 s_i²`` under ``q = 0``): q̂ is raised only by innovations
    significantly larger than predicted, not by the scatter of consistent ones.

    Anomalous measurements: with ``gate_probability`` set, a measurement whose
    NIS exceeds the χ² gate is excluded from both the q statistics and the
    update and reported (``accepted=False``).  During a flagged manoeuvre the
    gate is suspended unless ``gate_during_manoeuvre=True`` (large innovations
    are then expected, not anomalous).
    """

    def __init__(self, x0, P0, *, window_max: int = 20, window_min: int = 3,
                 gate_during_manoeuvre: bool = False, significance: float = 0.0, **kw):
        super().__init__(x0, P0, **kw)
        if not significance >= 0.0:
            raise ValueError("significance must be >= 0")
        self.significance = float(significance)
        if not (1 <= window_min <= window_max):
            raise ValueError("need 1 <= window_min <= window_max")
        self.window_max = int(window_max)
        self.window_min = int(window_min)
        self.window = self.window_max
        self.gate_during_manoeuvre = gate_during_manoeuvre
        self._stats: deque = deque(maxlen=self.window_max)
        self.q_hat = 0.0
        self._P0prior = self.P.copy()   # a-priori covariance without the q̂ term
        self._GGt = None
        self._n_manoeuvre_epochs = 0

    def predict(self, Phi, Q, G=None) -> None:
        """``P⁻ = Φ P Φᵀ + G (Q₀ + q̂ I) Gᵀ`` (thesis eq. 3.37)."""
        Phi = np.asarray(Phi, dtype=float)
        Q0 = _as_mat(Q)
        if G is None:
            Gm = np.eye(self.n)
        else:
            Gm = np.asarray(G, dtype=float).reshape(self.n, -1)
        if Q0.shape != (Gm.shape[1], Gm.shape[1]):
            raise ValueError("Q must be (r, r) with r = G.shape[1]")
        x_f, P_f = self.x, self.P
        GGt = Gm @ Gm.T
        self.x = Phi @ self.x
        P0 = Phi @ self.P @ Phi.T + Gm @ Q0 @ Gm.T
        self._P0prior = 0.5 * (P0 + P0.T)
        self._GGt = GGt
        self.P = self._P0prior + self.q_hat * GGt
        self._check_cov("Jazwinski predict")
        if self.history is not None:
            self.history.add_prediction(x_f, P_f, Phi, self.x, self.P)

    def update(self, z, H, R, manoeuvre: bool = False) -> UpdateRecord:
        z, H, R, nu, PHt, S, cS, nis = self._innovation(z, H, R)
        self.n_updates += 1
        # window control
        if manoeuvre:
            self.window = self.window_min
            self._n_manoeuvre_epochs += 1
        else:
            self.window = min(self.window_max, self.window + 1)
        thr = self._gate(z.size)
        if manoeuvre and not self.gate_during_manoeuvre:
            thr = None
        info = dict(window=self.window, manoeuvre=bool(manoeuvre))
        if thr is not None and nis > thr:
            self.n_rejected += 1
            info["q_hat"] = self.q_hat
            return UpdateRecord(nu, S, nis, False, None, thr, info=info)
        # q statistics (before the update, from the a-priori quantities)
        if self._GGt is not None:
            HP0H = np.einsum("ij,jk,ik->i", H, self._P0prior, H)
            HGGH = np.einsum("ij,jk,ik->i", H, self._GGt, H)
            s0 = HP0H + np.diag(R)
            num = float(np.sum(nu * nu - s0))
            den = float(np.sum(HGGH))
            if den > 0.0:
                self._stats.append((num, den, float(np.sum(2.0 * s0 * s0))))
            recent = list(self._stats)[-self.window:]
            if recent:
                sn = sum(a for a, _, _ in recent)
                sd = sum(b for _, b, _ in recent)
                # with significance k, only the excess beyond k standard deviations of
                # the sum (var nu_i^2 = 2 s_i^2 when q = 0) counts
                sn -= self.significance * math.sqrt(sum(c for _, _, c in recent))
                self.q_hat = max(0.0, sn / sd) if sd > 0 else 0.0
        K = cho_solve(cS, PHt.T).T
        self.x = self.x + K @ nu
        self._joseph(H, R, K)
        self._check_cov("Jazwinski update")
        info["q_hat"] = self.q_hat
        return UpdateRecord(nu, S, nis, True, K, thr, info=info)
