"""Generic linear(ized) filters: the Kalman filter, its sequential form, χ² gating, RTS smoothing.

This module holds the Kalman filter (:class:`KalmanFilter`, Joseph form), the
sequential ("compact") filter (:class:`SequentialKalmanFilter`), the χ² gate, the
fixed-interval RTS smoother and what every filter shares -- the update record
(:class:`UpdateRecord`) and :class:`FilterDivergenceError`. The adaptive filters
(innovation-based and Jazwinski) are in :mod:`strapdown.estimation.adaptive_filters`,
the ellipsoidal set-membership filter in :mod:`strapdown.estimation.set_membership`.

All filters (these and those of the two modules above) work on a model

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
Thesis ch. 3, sec. 3.2 (eq. 3.22-3.25).
A. H. Jazwinski, *Stochastic Processes and Filtering Theory*, Academic Press,
1970, ch. 7 (Joseph form, sequential processing).
H. E. Rauch, F. Tung, C. T. Striebel, "Maximum likelihood estimates of linear
dynamic systems", AIAA J. 3(8), 1965.
"""

from __future__ import annotations

import warnings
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
    "rts_smoother",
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
