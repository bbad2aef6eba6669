"""Compiled ellipsoidal set-membership filter with the interface the integration pipeline drives.

:class:`FastSetMembership` computes exactly the steps of
:class:`~.set_membership.SetMembershipFilter` (the readable reference; Schweppe 1968,
Fogel & Huang 1982) in the numba kernels of :mod:`._smf_kernels`:

- prediction ``x⁻ = Φ x``, ``P⁻ = (1 + 1/p) Φ P Φᵀ + (1 + p) Q`` with the
  weighted-trace optimal ``p = √(tr_w(Φ P Φᵀ) / tr_w(Q))`` (``P⁻ = Φ P Φᵀ``
  when ``tr_w(Q) ≤ 0``), ``tr_w(A) = Σ A_ii / scale_i²``;
- update with ``z = H x + v``, ``vᵀ R⁻¹ v ≤ 1``: the ellipsoid
  ``W = P/(1-λ)``, ``V = R/λ``, ``S = H W Hᵀ + V``, ``K = W Hᵀ S⁻¹``,
  ``δ = νᵀ S⁻¹ ν``, centre ``x + K ν``, shape ``(1 - δ)(W - K H W)``, with ``λ``
  from a 25-point grid on ``[0.02, 0.98]`` refined by Brent's bounded
  minimisation (the iterates of ``scipy.optimize.minimize_scalar(...,
  method="bounded", options=dict(xatol=1e-6))``); an empty intersection
  (``δ ≥ 1``) rejects the measurement, an ellipsoid that is not smaller
  than the prior leaves it unchanged (zero gain).

The λ objective is evaluated with ``m × m`` work only (``f(λ)`` through
``tr(S⁻¹ G)`` or the determinant lemma, see :func:`._smf_kernels._smf_fuse_nb`),
the full shape matrix is formed once per update.  An update with ``n = 21``,
``m = 3`` costs ~10 µs instead of milliseconds for the scipy-driven reference.

Agreement with the reference: the sequence of λ trials is the same
(the minimiser reproduces scipy's iterates exactly for the same ``f``); what
differs is the rounding of ``f`` (loops instead of BLAS/LAPACK), which moves
the parabolic steps near the optimum by ~1e-12 in λ.  ``x`` and ``P`` then
agree to ~1e-10 after hundreds of epochs (the reference against itself with
``P0`` perturbed by 1e-15 differs by as much); the recorded ``S`` and ``δ``,
which depend on λ directly (``R/λ``), to ~1e-8 when λ is small.  With
``criterion="det"`` the recursion itself amplifies rounding once unobservable
bounds grow (reference against itself: ~1e-6 after 150 epochs).

References
----------
F. C. Schweppe, "Recursive state estimation: unknown but bounded errors and
system inputs", IEEE TAC 13(1), 1968.
E. Fogel, Y. F. Huang, "On the value of information in system identification -
bounded noise case", Automatica 18(2), 1982.
R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall,
1973, ch. 5.
"""
from __future__ import annotations

import numpy as np

from ._smf_kernels import N_GRID, _smf_predict_nb, _smf_update_nb, smf_workspace_size
from .filters import FilterDivergenceError

__all__ = ["FastSetMembership"]

_F8 = np.dtype(np.float64)


def _c64(a) -> np.ndarray:
    """``a`` as a C-contiguous float64 array (no copy when it already is one)."""
    if type(a) is np.ndarray and a.dtype == _F8 and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


class FastSetMembership:
    """Ellipsoidal bounded-error filter, compiled (same results as :class:`~.set_membership.SetMembershipFilter`).

    The state set is ``E(x, P) = {ξ : (ξ - x)ᵀ P⁻¹ (ξ - x) ≤ 1}`` (``P`` a
    shape matrix, not a covariance); see :mod:`._smf_kernels` for the
    equations.

    Parameters
    ----------
    x0 : (n,)
        Initial centre.
    P0 : (n, n)
        Initial shape matrix (symmetrised).
    criterion : {"trace", "det"}
        Size of the bounding ellipsoid minimised over ``λ``: weighted trace
        ``Σ P_ii / scale_i²`` or ``log det P``.
    scale : (n,) or None
        Typical magnitudes of the states (weights ``1 / scale²`` of the trace,
        also used to choose ``p`` in the prediction); None: ones.

    Attributes
    ----------
    x, P : ndarray
        Centre (n,) and shape matrix (n, n), float64, C-contiguous, modified in
        place.
    n : int
        Number of states.
    n_updates, n_rejected : int
        Updates (measurements, or box components) seen and rejected.
    n_repairs : int
        Always 0 (the shape matrix is never repaired).
    gate_probability : None
        No χ² gate: inconsistency is the empty intersection.
    inplace : bool
        False: the pipeline calls :meth:`predict`.
    last_lambda : float
        ``λ`` of the last accepted ellipsoidal update (also when the prior was
        kept, whereas the reference records 0 then).
    """

    inplace = False

    def __init__(self, x0, P0, *, criterion: str = "trace", scale=None):
        x = np.atleast_1d(np.asarray(x0, dtype=float)).ravel()
        n = x.size
        P0 = np.asarray(P0, dtype=float)
        if P0.shape != (n, n):
            raise ValueError(f"P0 must be ({n}, {n}), got {P0.shape}")
        if criterion not in ("trace", "det"):
            raise ValueError("criterion must be 'trace' or 'det'")
        sc = np.ones(n) if scale is None else np.atleast_1d(np.asarray(scale, dtype=float)).ravel()
        if sc.shape != (n,) or not np.all(np.isfinite(sc) & (sc > 0)):
            raise ValueError("scale must be n finite values > 0")
        self.x = np.ascontiguousarray(x.copy())
        self.P = np.ascontiguousarray(0.5 * (P0 + P0.T))
        self.n = n
        self.criterion = criterion
        self._crit = 0 if criterion == "trace" else 1
        self._w = np.ascontiguousarray(1.0 / sc ** 2)
        self._grid = np.ascontiguousarray(np.linspace(0.02, 0.98, N_GRID))
        self.n_updates = 0
        self.n_rejected = 0
        self.n_repairs = 0
        self.gate_probability = None
        self.last_lambda = 0.0
        self._y = np.zeros(n)
        self._M = np.zeros((n, n))
        self._T = np.zeros((n, n))
        self._ws: dict[int, np.ndarray] = {}
        self._r1 = np.zeros((1, 1))

    # ---- pipeline interface ---------------------------------------------------
    def _gate(self, dof: int) -> None:
        """No χ² gate (returns None)."""
        return

    def after_inplace(self) -> None:
        """No-op (:attr:`inplace` is False)."""

    def _check_cov(self, where: str) -> None:
        """Raise :class:`FilterDivergenceError` if ``x`` or ``P`` is not finite; symmetrise ``P``."""
        if not (np.all(np.isfinite(self.P)) and np.all(np.isfinite(self.x))):
            raise FilterDivergenceError(f"FastSetMembership: non-finite ellipsoid after {where}")
        self.P[...] = 0.5 * (self.P + self.P.T)

    def _workspace(self, m: int) -> np.ndarray:
        ws = self._ws.get(m)
        if ws is None:
            ws = self._ws[m] = np.zeros(smf_workspace_size(self.n, m))
        return ws

    # ---- geometry ---------------------------------------------------------------
    def contains(self, xi, tol: float = 1e-9) -> bool:
        """True if ``(ξ - x)ᵀ P⁻¹ (ξ - x) ≤ 1 + tol``."""
        return self.mahalanobis2(xi) <= 1.0 + tol

    def mahalanobis2(self, xi) -> float:
        """``(ξ - x)ᵀ P⁻¹ (ξ - x)``."""
        d = np.atleast_1d(np.asarray(xi, dtype=float)).ravel() - self.x
        return float(d @ np.linalg.solve(self.P, d))

    # ---- steps --------------------------------------------------------------------
    def predict(self, Phi, Q) -> None:
        """``x ← Φ x``, ``P ← (1 + 1/p) Φ P Φᵀ + (1 + p) Q`` (outer bound of the Minkowski sum).

        Parameters
        ----------
        Phi, Q : (n, n)
            Transition matrix and process-noise shape matrix.

        Raises
        ------
        FilterDivergenceError
            If the result is not finite.
        """
        if not _smf_predict_nb(self.x, self.P, _c64(Phi), _c64(Q), self._w, self._y, self._M,
                               self._T):
            raise FilterDivergenceError("FastSetMembership: non-finite ellipsoid after predict")

    def update(self, z, H, R, gate: bool = True, aid: str = "", *, kind: str = "ellipsoid"):
        """Intersect with the measurement set and take the smallest bounding ellipsoid.

        Parameters
        ----------
        z : (m,)
            Measurement.
        H : (m, n)
            Measurement matrix.
        R : (m, m)
            Shape matrix of the measurement-error ellipsoid ``vᵀ R⁻¹ v ≤ 1``
            (a (m,) vector is taken as a diagonal); for ``kind="box"`` the
            half-widths ``r`` of ``|v_i| ≤ r_i``.
        gate, aid
            Ignored (pipeline interface: no χ² gate, no per-aid state).
        kind : {"ellipsoid", "box"}
            Measurement-error set; ``"box"`` processes the strips in turn.

        Returns
        -------
        nu : (m,)
            Innovation ``z - H x`` (prior).
        S : (m, m)
            Accepted: ``H W Hᵀ + V`` of the final fuse; rejected:
            ``H P Hᵀ + R``; box: ``diag(r²)``.
        accepted : bool
            False if the intersection is empty (for a box: any strip).
        nis : float
            ``δ = νᵀ S⁻¹ ν`` of the final fuse (sum over strips for a box),
            ``inf`` when rejected.
        thr : None
            No gate threshold.

        Raises
        ------
        FilterDivergenceError
            If the result is not finite or ``S`` is not positive definite.
        """
        z = _c64(z).reshape(-1)
        m = z.shape[0]
        H = _c64(H).reshape(m, self.n)
        R = _c64(R)
        if kind == "box":
            return self._update_box(z, H, R)
        if kind != "ellipsoid":
            raise ValueError("kind must be 'ellipsoid' or 'box'")
        if R.ndim < 2:
            R = np.diag(R.reshape(-1)) if R.size == m else R.reshape(1, 1)
        if R.shape != (m, m):
            raise ValueError("R must be (m, m) for kind='ellipsoid'")
        nu = np.empty(m)
        S = np.empty((m, m))
        self.n_updates += 1
        st, delta, lam = _smf_update_nb(self.x, self.P, z, H, R, self._w, self._grid,
                                        self._crit, self._workspace(m), nu, S)
        if st <= 0:
            self._fail(st)
            self.n_rejected += 1
            return nu, S, False, np.inf, None
        self.last_lambda = lam
        return nu, S, True, delta, None

    def _fail(self, st: int) -> None:
        if st == -1:
            raise FilterDivergenceError("FastSetMembership: S not positive definite")
        if st == -2:
            raise FilterDivergenceError("FastSetMembership: non-finite ellipsoid after update")

    def _update_box(self, z, H, R):
        r = R.reshape(-1)
        m = z.shape[0]
        if r.size != m or np.any(r <= 0):
            raise ValueError("box half-widths must be (m,) and positive")
        nu0 = z - H @ self.x
        ws = self._workspace(1)
        r1 = self._r1
        nu1 = np.empty(1)
        S1 = np.empty((1, 1))
        nis = 0.0
        ok_all = True
        self.n_updates += 1
        for i in range(m):
            r1[0, 0] = r[i] ** 2
            st, delta, _ = _smf_update_nb(self.x, self.P, z[i:i + 1], H[i:i + 1], r1, self._w,
                                          self._grid, self._crit, ws, nu1, S1)
            if st <= 0:
                self._fail(st)
                self.n_rejected += 1
                ok_all = False
                nis = np.inf
            else:
                nis += delta
        return nu0, np.diag(r ** 2), ok_all, float(nis), None
