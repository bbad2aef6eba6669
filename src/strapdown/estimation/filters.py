"""Generic linear(ized) filters: Kalman, sequential, adaptive, Jazwinski, set-membership, RTS.

All filters work on a model

.. math::

    x_{k+1} = \\Phi_k x_k + G_k w_k,\\quad M[w w^T] = Q_k, \\qquad
    z_k = H_k x_k + v_k,\\quad M[v v^T] = R_k

(thesis eq. 3.22-3.23 and 3.29-3.32) and expose ``predict(Phi, Q, G=None)`` and
``update(z, H, R, ...) -> UpdateRecord``, the state ``x`` and covariance ``P``.

Covariance health
-----------------
After every step ``P`` is symmetrised.  If it is not positive definite (a
Cholesky factorisation fails) it is *repaired* by clipping its eigenvalues to
``min_eig`` (relative to the largest eigenvalue); each repair issues a
``RuntimeWarning`` and increments ``n_repairs``.  A covariance with NaN/inf
entries raises :class:`FilterDivergenceError`.  Nothing is silently dropped:
gated (rejected) measurements are reported in the returned :class:`UpdateRecord`
and counted in ``n_rejected``.

References
----------
Thesis ch. 3, sec. 3.2-3.3 (eq. 3.22-3.38).
A. H. Jazwinski, *Stochastic Processes and Filtering Theory*, Academic Press,
1970, ch. 7 (Joseph form, sequential processing) and sec. 8.x (adaptive noise
estimation).
R. K. Mehra, "On the identification of variances and adaptive Kalman
filtering", IEEE TAC 15(2), 1970.
A. H. Mohamed, K. P. Schwarz, "Adaptive Kalman filtering for INS/GPS",
J. Geodesy 73, 1999.
F. C. Schweppe, "Recursive state estimation: unknown but bounded errors and
system inputs", IEEE TAC 13(1), 1968; D. Ya. Maksarov, A. B. Kurzhanski;
E. Fogel, Y. F. Huang, "On the value of information in system identification -
bounded noise case", Automatica 18(2), 1982.
H. E. Rauch, F. Tung, C. T. Striebel, "Maximum likelihood estimates of linear
dynamic systems", AIAA J. 3(8), 1965.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import LinAlgError, cho_factor, cho_solve, cholesky, solve_triangular
from scipy.special import gammaincinv

__all__ = [
    "FilterDivergenceError",
    "UpdateRecord",
    "FilterHistory",
    "KalmanFilter",
    "SequentialKalmanFilter",
    "AdaptiveKalmanFilter",
    "JazwinskiFilter",
    "SetMembershipFilter",
    "rts_smoother",
    "manoeuvre_detector",
    "chi2_gate_threshold",
    "chi2_ppf",
]


class FilterDivergenceError(FloatingPointError):
    """Raised when a filter covariance or state becomes non-finite."""


@dataclass
class UpdateRecord:
    """What one measurement update did.

    Attributes
    ----------
    innovation : ndarray (m,)
        ``ν = z - H x⁻`` (a-priori innovation, original measurement coordinates).
    S : ndarray (m, m)
        Innovation covariance ``H P⁻ Hᵀ + R``.
    nis : float
        Normalised innovation squared ``νᵀ S⁻¹ ν``.
    accepted : bool
        True if the measurement (all of its components) was used.
    gain : ndarray (n, m) or None
        Kalman gain used (for the sequential filter: the scalar gains as
        columns, in decorrelated coordinates; rejected columns are zero).
    threshold : float or None
        χ² gate threshold applied to ``nis`` (None when gating is off).
    component_accepted : ndarray of bool (m,) or None
        Per-component decisions (sequential / box updates).
    component_nis : ndarray (m,) or None
        Per-component scalar NIS (sequential / box updates).
    info : dict
        Filter-specific extras (e.g. ``q_hat``, ``window``, ``lambda``).
    """

    innovation: np.ndarray
    S: np.ndarray
    nis: float
    accepted: bool
    gain: np.ndarray | None
    threshold: float | None = None
    component_accepted: np.ndarray | None = None
    component_nis: np.ndarray | None = None
    info: dict = field(default_factory=dict)


def chi2_ppf(probability, dof):
    """Quantile of the χ² distribution with ``dof`` degrees of freedom (arrays broadcast).

    ``F^-1(p; k) = 2 P^-1(k/2, p)`` with ``P^-1`` the inverse regularised lower
    incomplete gamma function (:func:`scipy.special.gammaincinv`), the same values
    as ``scipy.stats.chi2.ppf`` without importing :mod:`scipy.stats` (0.4 s).
    """
    return 2.0 * gammaincinv(0.5 * np.asarray(dof, dtype=float), probability)


def chi2_gate_threshold(probability: float, dof: int) -> float:
    """χ² gate ``chi2.ppf(probability, dof)`` (NIS above it is rejected)."""
    return float(_chi2_ppf(float(probability), int(dof)))


_PPF_CACHE: dict[tuple[float, int], float] = {}


def _chi2_ppf(p: float, dof: int) -> float:
    key = (p, dof)
    val = _PPF_CACHE.get(key)
    if val is None:
        val = float(chi2_ppf(p, dof))
        _PPF_CACHE[key] = val
    return val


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


class FilterHistory:
    """Stores what the RTS smoother needs: filtered and predicted moments and Φ.

    Epoch ``k`` has prior ``(xs_p[k], Ps_p[k])`` and filtered moments
    ``(xs_f[k], Ps_f[k])``; ``Phis[k]`` maps epoch ``k`` to ``k + 1``.  The
    filter appends at each ``predict`` (closing the current epoch); the last
    epoch is closed with the filter's current state by :meth:`arrays`.
    A filter created without ``keep_history=True`` holds no history at all, so
    its memory does not grow with time.
    """

    def __init__(self, x0: np.ndarray, P0: np.ndarray):
        self.xs_p = [x0.copy()]
        self.Ps_p = [P0.copy()]
        self.xs_f: list[np.ndarray] = []
        self.Ps_f: list[np.ndarray] = []
        self.Phis: list[np.ndarray] = []

    def add_prediction(self, x_f, P_f, Phi, x_p, P_p) -> None:
        self.xs_f.append(x_f.copy())
        self.Ps_f.append(P_f.copy())
        self.Phis.append(np.array(Phi, dtype=float, copy=True))
        self.xs_p.append(x_p.copy())
        self.Ps_p.append(P_p.copy())

    def __len__(self) -> int:
        return len(self.xs_p)

    def arrays(self, x_last, P_last):
        """Return ``(xs_f, Ps_f, xs_p, Ps_p, Phis)`` as arrays, closing the last epoch."""
        xs_f = np.array(self.xs_f + [x_last])
        Ps_f = np.array(self.Ps_f + [P_last])
        Phis = np.array(self.Phis) if self.Phis else np.zeros((0,) + P_last.shape)
        return xs_f, Ps_f, np.array(self.xs_p), np.array(self.Ps_p), Phis


def rts_smoother(xs_f, Ps_f, xs_p, Ps_p, Phis):
    """Fixed-interval Rauch-Tung-Striebel smoother.

    .. math::

        C_k = P_{k|k} \\Phi_k^T P_{k+1|k}^{-1},\\quad
        \\hat x_{k|N} = \\hat x_{k|k} + C_k(\\hat x_{k+1|N} - \\hat x_{k+1|k}),\\quad
        P_{k|N} = P_{k|k} + C_k (P_{k+1|N} - P_{k+1|k}) C_k^T

    (Rauch, Tung & Striebel 1965; Jazwinski 1970 sec. 7.x).

    Parameters
    ----------
    xs_f, Ps_f : (N, n), (N, n, n)
        Filtered (a-posteriori) estimates ``x_{k|k}``, ``P_{k|k}``.
    xs_p, Ps_p : (N, n), (N, n, n)
        Predicted (a-priori) estimates ``x_{k|k-1}``, ``P_{k|k-1}`` (index 0 is
        the initial prior and is not used).
    Phis : (N-1, n, n) or (N, n, n)
        ``Phis[k]`` maps epoch k to k+1 (a trailing extra matrix is ignored).

    Returns
    -------
    xs_s : (N, n), Ps_s : (N, n, n), Cs : (N-1, n, n)
        Smoothed states, covariances and smoother gains.
    """
    xs_f = np.asarray(xs_f, dtype=float)
    Ps_f = np.asarray(Ps_f, dtype=float)
    xs_p = np.asarray(xs_p, dtype=float)
    Ps_p = np.asarray(Ps_p, dtype=float)
    Phis = np.asarray(Phis, dtype=float)
    N, n = xs_f.shape
    if Ps_f.shape != (N, n, n) or xs_p.shape != (N, n) or Ps_p.shape != (N, n, n):
        raise ValueError("rts_smoother: xs_f (N,n), Ps_f/Ps_p (N,n,n), xs_p (N,n) required")
    if Phis.ndim != 3 or Phis.shape[0] < N - 1 or Phis.shape[1:] != (n, n):
        raise ValueError("rts_smoother: Phis must be (N-1, n, n) or (N, n, n)")
    xs_s = xs_f.copy()
    Ps_s = Ps_f.copy()
    Cs = np.zeros((max(N - 1, 0), n, n))
    for k in range(N - 2, -1, -1):
        Pp = 0.5 * (Ps_p[k + 1] + Ps_p[k + 1].T)
        try:
            c = cho_factor(Pp)
        except LinAlgError as exc:
            raise FilterDivergenceError(f"rts_smoother: P_pred[{k + 1}] not positive definite") from exc
        # C = P_f Φᵀ Pp⁻¹  ->  Cᵀ = Pp⁻¹ Φ P_f
        C = cho_solve(c, Phis[k] @ Ps_f[k]).T
        Cs[k] = C
        xs_s[k] = xs_f[k] + C @ (xs_s[k + 1] - xs_p[k + 1])
        Pk = Ps_f[k] + C @ (Ps_s[k + 1] - Pp) @ C.T
        Ps_s[k] = 0.5 * (Pk + Pk.T)
    return xs_s, Ps_s, Cs


# --------------------------------------------------------------------------- helpers
def _as_vec(z) -> np.ndarray:
    return np.atleast_1d(np.asarray(z, dtype=float)).ravel()


def _as_mat(a, rows: int | None = None) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 0:
        a = a.reshape(1, 1)
    elif a.ndim == 1:
        a = a.reshape(1, -1) if rows == 1 else np.diag(a) if rows is None else a.reshape(rows, -1)
    return a


class KalmanFilter:
    """Linear Kalman filter, Joseph-form update with Cholesky solves (thesis eq. 3.22-3.25).

    Prediction: ``x⁻ = Φ x``, ``P⁻ = Φ P Φᵀ + G Q Gᵀ`` (G defaults to I).
    Update: ``ν = z - H x⁻``, ``S = H P⁻ Hᵀ + R``, ``K = P⁻ Hᵀ S⁻¹`` (from the
    Cholesky factor of S), ``x = x⁻ + K ν``,
    ``P = (I - K H) P⁻ (I - K H)ᵀ + K R Kᵀ`` (Joseph form, Jazwinski 1970 eq. 7.x).

    Parameters
    ----------
    x0 : (n,) initial state; P0 : (n, n) initial covariance.
    gate_probability : float or None
        If given, a measurement with ``NIS > chi2.ppf(gate_probability, m)``
        is rejected (not used) and reported in the record.
    keep_history : bool
        Store what :meth:`smooth` needs (otherwise no per-epoch storage).
    min_eig : float
        Relative eigenvalue floor used when repairing a non-PD covariance.
    """

    def __init__(self, x0, P0, *, gate_probability: float | None = None,
                 keep_history: bool = False, min_eig: float = 1e-12):
        self.x = _as_vec(x0).copy()
        n = self.x.size
        P0 = np.asarray(P0, dtype=float)
        if P0.shape != (n, n):
            raise ValueError(f"P0 must be ({n}, {n}), got {P0.shape}")
        self.P = 0.5 * (P0 + P0.T)
        self.n = n
        if gate_probability is not None and not (0.0 < gate_probability < 1.0):
            raise ValueError("gate_probability must be in (0, 1)")
        self.gate_probability = gate_probability
        self.min_eig = float(min_eig)
        self.n_updates = 0
        self.n_rejected = 0
        self.n_repairs = 0
        self.history = FilterHistory(self.x, self.P) if keep_history else None
        self._check_cov("initial P")

    # ---- covariance health --------------------------------------------------
    def _check_cov(self, where: str) -> None:
        P = 0.5 * (self.P + self.P.T)
        if not (np.all(np.isfinite(P)) and np.all(np.isfinite(self.x))):
            raise FilterDivergenceError(f"{type(self).__name__}: non-finite state/covariance after {where}")
        try:
            cho_factor(P)
        except LinAlgError:
            w, V = np.linalg.eigh(P)
            floor = self.min_eig * max(float(np.max(np.abs(w))), 1e-300)
            w_clip = np.maximum(w, floor)
            P = (V * w_clip) @ V.T
            P = 0.5 * (P + P.T)
            self.n_repairs += 1
            warnings.warn(
                f"{type(self).__name__}: covariance lost positive definiteness after {where} "
                f"(min eigenvalue {w.min():.3e}); eigenvalues clipped to {floor:.3e} "
                f"(repair #{self.n_repairs})",
                RuntimeWarning, stacklevel=3)
        self.P = P

    def _gate(self, dof: int) -> float | None:
        if self.gate_probability is None:
            return None
        return _chi2_ppf(self.gate_probability, dof)

    # ---- prediction -----------------------------------------------------------
    def _process_noise(self, Q, G) -> np.ndarray:
        Q = _as_mat(Q)
        if G is None:
            if Q.shape != (self.n, self.n):
                raise ValueError(f"Q must be ({self.n}, {self.n}) when G is None")
            return Q
        G = np.asarray(G, dtype=float).reshape(self.n, -1)
        return G @ Q @ G.T

    def predict(self, Phi, Q, G=None) -> None:
        """Time update ``x⁻ = Φ x``, ``P⁻ = Φ P Φᵀ + G Q Gᵀ`` (thesis eq. 3.24)."""
        Phi = np.asarray(Phi, dtype=float)
        x_f, P_f = self.x, self.P
        self.x = Phi @ self.x
        self.P = Phi @ self.P @ Phi.T + self._process_noise(Q, G)
        self._check_cov("predict")
        if self.history is not None:
            self.history.add_prediction(x_f, P_f, Phi, self.x, self.P)

    # ---- update ---------------------------------------------------------------
    def _innovation(self, z, H, R):
        z = _as_vec(z)
        m = z.size
        H = np.asarray(H, dtype=float).reshape(m, self.n)
        R = _as_mat(R)
        if R.shape != (m, m):
            raise ValueError(f"R must be ({m}, {m}), got {R.shape}")
        nu = z - H @ self.x
        PHt = self.P @ H.T
        S = H @ PHt + R
        S = 0.5 * (S + S.T)
        try:
            cS = cho_factor(S)
        except LinAlgError as exc:
            raise FilterDivergenceError(f"{type(self).__name__}: innovation covariance S not positive definite") from exc
        nis = float(nu @ cho_solve(cS, nu))
        return z, H, R, nu, PHt, S, cS, nis

    def _joseph(self, H, R, K) -> None:
        A = np.eye(self.n) - K @ H
        P = A @ self.P @ A.T + K @ R @ K.T
        self.P = 0.5 * (P + P.T)

    def update(self, z, H, R) -> UpdateRecord:
        """Measurement update (Joseph form, thesis eq. 3.25) with optional χ² gate."""
        z, H, R, nu, PHt, S, cS, nis = self._innovation(z, H, R)
        thr = self._gate(z.size)
        self.n_updates += 1
        if thr is not None and nis > thr:
            self.n_rejected += 1
            return UpdateRecord(nu, S, nis, False, None, thr)
        K = cho_solve(cS, PHt.T).T
        self.x = self.x + K @ nu
        self._joseph(H, R, K)
        self._check_cov("update")
        return UpdateRecord(nu, S, nis, True, K, thr)

    # ---- smoothing ------------------------------------------------------------
    def smooth(self):
        """RTS-smooth the stored history (requires ``keep_history=True``).

        Returns ``(xs_s, Ps_s)``; see :func:`rts_smoother`.
        """
        if self.history is None:
            raise RuntimeError("smoothing requested but the filter was created without keep_history=True")
        xs_s, Ps_s, _ = rts_smoother(*self.history.arrays(self.x, self.P))
        return xs_s, Ps_s


class SequentialKalmanFilter(KalmanFilter):
    """Kalman filter processing measurement components one at a time (thesis "compact" algorithm).

    For a non-diagonal R the measurement is first decorrelated with the lower
    Cholesky factor ``R = L Lᵀ``: ``z' = L⁻¹ z``, ``H' = L⁻¹ H``, ``R' = I``.
    Each scalar component ``i`` is then processed with
    ``s = h P hᵀ + r``, ``k = P hᵀ / s``, ``x += k ν_i``,
    ``P = (I - k h) P (I - k h)ᵀ + r k kᵀ`` (scalar Joseph form; no matrix
    inversion, Jazwinski 1970 sec. 7.x).  In exact arithmetic the result
    equals the vector update.

    Gating (``gate_probability``): ``gate_mode="component"`` (default) tests
    each scalar NIS ``ν_i² / s_i`` against ``chi2.ppf(p, 1)`` and skips the
    failing components; ``gate_mode="vector"`` tests the full NIS against
    ``chi2.ppf(p, m)`` and rejects the whole measurement.
    """

    def __init__(self, x0, P0, *, gate_mode: str = "component", **kw):
        super().__init__(x0, P0, **kw)
        if gate_mode not in ("component", "vector"):
            raise ValueError("gate_mode must be 'component' or 'vector'")
        self.gate_mode = gate_mode

    def update(self, z, H, R) -> UpdateRecord:
        z, H, R, nu, PHt, S, cS, nis = self._innovation(z, H, R)
        m = z.size
        self.n_updates += 1
        thr_vec = self._gate(m) if self.gate_mode == "vector" else None
        if thr_vec is not None and nis > thr_vec:
            self.n_rejected += 1
            return UpdateRecord(nu, S, nis, False, None, thr_vec,
                                np.zeros(m, dtype=bool), None)
        off = R - np.diag(np.diag(R))
        if np.any(off != 0.0):
            L = cholesky(R, lower=True)
            zd = solve_triangular(L, z, lower=True)
            Hd = solve_triangular(L, H, lower=True)
            rd = np.ones(m)
        else:
            zd, Hd, rd = z, H, np.diag(R).copy()
        thr_c = self._gate(1) if self.gate_mode == "component" else None
        gains = np.zeros((self.n, m))
        comp_ok = np.ones(m, dtype=bool)
        comp_nis = np.zeros(m)
        for i in range(m):
            h = Hd[i]
            Ph = self.P @ h
            s = float(h @ Ph) + rd[i]
            if not s > 0.0:
                raise FilterDivergenceError(f"SequentialKalmanFilter: scalar innovation variance {s} <= 0")
            nui = zd[i] - float(h @ self.x)
            comp_nis[i] = nui * nui / s
            if thr_c is not None and comp_nis[i] > thr_c:
                comp_ok[i] = False
                continue
            k = Ph / s
            gains[:, i] = k
            self.x = self.x + k * nui
            A = np.eye(self.n) - np.outer(k, h)
            P = A @ self.P @ A.T + rd[i] * np.outer(k, k)
            self.P = 0.5 * (P + P.T)
        accepted = bool(comp_ok.all())
        if not accepted:
            self.n_rejected += int((~comp_ok).sum())
        self._check_cov("sequential update")
        return UpdateRecord(nu, S, nis, accepted, gains, thr_vec if thr_vec is not None else thr_c,
                            comp_ok, comp_nis)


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


class SetMembershipFilter:
    """Ellipsoidal bounded-error (set-membership) filter (Schweppe 1968; Maksarov-Kurzhanski; Fogel-Huang 1982).

    The state set is the ellipsoid ``E(x, P) = {ξ : (ξ - x)ᵀ P⁻¹ (ξ - x) ≤ 1}``
    (``P`` is a *shape* matrix, not a covariance).

    Prediction, ``x⁺ ∈ Φ E(x, P) ⊕ G E(0, Q)``: outer bound of the Minkowski sum

    .. math:: P^- = (1 + 1/p)\\, \\Phi P \\Phi^T + (1 + p)\\, G Q G^T,\\quad
              p = \\sqrt{\\operatorname{tr}(\\Phi P \\Phi^T) / \\operatorname{tr}(G Q G^T)}

    (p minimises the trace of the bound; with ``scale`` the weighted trace
    ``tr(D⁻¹ P D⁻¹)``, ``D = diag(scale)``, see below).

    Update with ``z = H x + v``: ``kind="ellipsoid"``: ``vᵀ R⁻¹ v ≤ 1``;
    ``kind="box"``: ``|v_i| ≤ r_i`` (``R`` is then the vector of half-widths and
    each component is a strip processed in turn).  The intersection is bounded,
    for ``λ ∈ (0, 1)``, by
    ``(1-λ)(ξ-x)ᵀP⁻¹(ξ-x) + λ (z-Hξ)ᵀR⁻¹(z-Hξ) ≤ 1``, which is the ellipsoid
    with ``W = P/(1-λ)``, ``V = R/λ``, ``S = H W Hᵀ + V``, ``K = W Hᵀ S⁻¹``,
    centre ``x + K ν`` and shape ``(1 - νᵀS⁻¹ν)(W - K H W)``; λ minimises the
    trace (``criterion="trace"``) or log-determinant (``"det"``) of the shape.
    If no λ improves on the prior ellipsoid it is kept (always a valid bound).

    ``scale``: typical magnitudes of the state components (e.g. their initial
    σ). The trace criterion adds squared semi-axes, so with states in mixed
    units (metres and radians) it would ignore the small-unit states and let
    their bounds grow without limit; the weighted trace ``tr(D⁻¹ P D⁻¹)``
    makes it unit-free. The determinant criterion is invariant to the
    scaling already.
    If ``νᵀS⁻¹ν > 1`` for some λ the intersection is empty: the measurement is
    inconsistent with the declared bounds, it is rejected and reported
    (``accepted=False``, counted in ``n_rejected``).
    """

    def __init__(self, x0, P0, *, criterion: str = "trace", scale=None):
        self.x = _as_vec(x0).copy()
        self.n = self.x.size
        P0 = np.asarray(P0, dtype=float)
        if P0.shape != (self.n, self.n):
            raise ValueError("P0 shape mismatch")
        self.P = 0.5 * (P0 + P0.T)
        if criterion not in ("trace", "det"):
            raise ValueError("criterion must be 'trace' or 'det'")
        self.criterion = criterion
        w = np.ones(self.n) if scale is None else _as_vec(scale)
        if w.shape != (self.n,) or not np.all(np.isfinite(w) & (w > 0)):
            raise ValueError("scale must be n finite values > 0")
        self._w = 1.0 / w ** 2          # weights of the diagonal in the trace criterion
        self.n_updates = 0
        self.n_rejected = 0

    def _check(self, where):
        if not (np.all(np.isfinite(self.P)) and np.all(np.isfinite(self.x))):
            raise FilterDivergenceError(f"SetMembershipFilter: non-finite ellipsoid after {where}")
        self.P = 0.5 * (self.P + self.P.T)

    def contains(self, xi, tol: float = 1e-9) -> bool:
        """True if ``(ξ - x)ᵀ P⁻¹ (ξ - x) ≤ 1 + tol``."""
        return self.mahalanobis2(xi) <= 1.0 + tol

    def mahalanobis2(self, xi) -> float:
        d = _as_vec(xi) - self.x
        return float(d @ np.linalg.solve(self.P, d))

    def predict(self, Phi, Q, G=None) -> None:
        Phi = np.asarray(Phi, dtype=float)
        A = Phi @ self.P @ Phi.T
        Q = _as_mat(Q)
        B = Q if G is None else np.asarray(G, float).reshape(self.n, -1) @ Q @ np.asarray(G, float).reshape(self.n, -1).T
        ta, tb = float(np.diagonal(A) @ self._w), float(np.diagonal(B) @ self._w)
        self.x = Phi @ self.x
        if tb <= 0.0:
            self.P = A
        else:
            p = np.sqrt(ta / tb)
            self.P = (1.0 + 1.0 / p) * A + (1.0 + p) * B
        self._check("predict")

    def _fuse(self, nu, H, R, lam):
        W = self.P / (1.0 - lam)
        V = R / lam
        WHt = W @ H.T
        S = H @ WHt + V
        cS = cho_factor(0.5 * (S + S.T))
        K = cho_solve(cS, WHt.T).T
        delta = float(nu @ cho_solve(cS, nu))
        X = W - K @ WHt.T
        return (1.0 - delta) * (0.5 * (X + X.T)), K, S, delta

    def _objective(self, P):
        if self.criterion == "trace":
            return float(np.diagonal(P) @ self._w)
        sign, ld = np.linalg.slogdet(P)
        return ld if sign > 0 else np.inf

    def _update_one(self, z, H, R):
        nu = z - H @ self.x

        def f(lam):
            P, _, _, delta = self._fuse(nu, H, R, lam)
            if delta >= 1.0:
                return -np.inf
            return self._objective(P)

        # emptiness check on a coarse grid and optimisation of λ
        grid = np.linspace(0.02, 0.98, 25)
        vals = np.array([f(l) for l in grid])
        if np.any(np.isneginf(vals)):
            return nu, None, None, None, None, False
        i = int(np.argmin(vals))
        lo, hi = grid[max(i - 1, 0)] if i > 0 else 1e-6, grid[min(i + 1, grid.size - 1)] if i < grid.size - 1 else 1 - 1e-6
        from scipy.optimize import minimize_scalar
        res = minimize_scalar(f, bounds=(lo, hi), method="bounded", options=dict(xatol=1e-6))
        lam = float(res.x) if np.isfinite(res.fun) and res.fun <= vals[i] else float(grid[i])
        P, K, S, delta = self._fuse(nu, H, R, lam)
        if delta >= 1.0:
            return nu, None, None, None, None, False
        if self._objective(P) >= self._objective(self.P):
            return nu, np.zeros((self.n, z.size)), S, delta, 0.0, True
        self.x = self.x + K @ nu
        self.P = P
        return nu, K, S, delta, lam, True

    def update(self, z, H, R, kind: str = "ellipsoid") -> UpdateRecord:
        z = _as_vec(z)
        m = z.size
        H = np.asarray(H, dtype=float).reshape(m, self.n)
        self.n_updates += 1
        if kind == "ellipsoid":
            R = _as_mat(R)
            if R.shape != (m, m):
                raise ValueError("R must be (m, m) for kind='ellipsoid'")
            nu, K, S, delta, lam, ok = self._update_one(z, H, R)
            if not ok:
                self.n_rejected += 1
                return UpdateRecord(nu, H @ self.P @ H.T + R, np.inf, False, None,
                                    info=dict(reason="empty intersection: measurement inconsistent with bounds"))
            self._check("update")
            return UpdateRecord(nu, S, delta, True, K, info=dict(lam=lam))
        if kind == "box":
            r = _as_vec(R)
            if r.size != m or np.any(r <= 0):
                raise ValueError("box half-widths must be (m,) and positive")
            nu0 = z - H @ self.x
            gains = np.zeros((self.n, m))
            ok_c = np.ones(m, dtype=bool)
            nis_c = np.zeros(m)
            lams = np.zeros(m)
            for i in range(m):
                nu, K, S, delta, lam, ok = self._update_one(z[i : i + 1], H[i : i + 1], np.array([[r[i] ** 2]]))
                if not ok:
                    ok_c[i] = False
                    nis_c[i] = np.inf
                    continue
                gains[:, i] = K[:, 0]
                nis_c[i] = delta
                lams[i] = lam
            self.n_rejected += int((~ok_c).sum())
            self._check("box update")
            return UpdateRecord(nu0, np.diag(r ** 2), float(np.sum(nis_c)), bool(ok_c.all()), gains,
                                component_accepted=ok_c, component_nis=nis_c, info=dict(lam=lams))
        raise ValueError("kind must be 'ellipsoid' or 'box'")
