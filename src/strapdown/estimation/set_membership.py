"""The ellipsoidal set-membership (bounded-error) filter.

Instead of a Gaussian mean and covariance, :class:`SetMembershipFilter` carries an
ellipsoid guaranteed to contain the state when every process and measurement error
is bounded (an ellipsoid ``Q``, ``R``, or a box of half-widths): the thesis's
alternative for errors known only by their bounds (sec. 3.2, end). Same interface as
the Kalman filters of :mod:`strapdown.estimation.filters` (``predict(Phi, Q, G=None)``,
``update(z, H, R, kind="ellipsoid") -> UpdateRecord``); the compiled form for the
integration is :mod:`strapdown.estimation.fast_set_membership`.

References
----------
F. C. Schweppe, "Recursive state estimation: unknown but bounded errors and
system inputs", IEEE TAC 13(1), 1968; D. Ya. Maksarov, A. B. Kurzhanski;
E. Fogel, Y. F. Huang, "On the value of information in system identification -
bounded noise case", Automatica 18(2), 1982.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve

from .filters import FilterDivergenceError, UpdateRecord, _as_mat, _as_vec

__all__ = ["SetMembershipFilter"]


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
