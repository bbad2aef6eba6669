"""Kalman, sequential, adaptive and Jazwinski filters on numba kernels, one interface for all.

The classes of :mod:`.filters` and :mod:`.adaptive_filters` are the readable definition
of each filter; the wrappers here run the same equations through the kernels of
:mod:`._filter_kernels` (and :mod:`._integration_kernels` for the plain Kalman
steps) and give the same results to rounding (the tests hold them to 1e-9
relative), at a few microseconds per step instead of about a millisecond.

=====================  ==============================================================
wrapper                reference, configured as the INS/GNSS pipeline configures it
=====================  ==============================================================
:class:`FastKalman`     ``KalmanFilter(x0, P0, gate_probability=p)``
:class:`FastSequential` ``SequentialKalmanFilter(x0, P0, gate_probability=p,
                        gate_mode="vector")`` (``"component"`` too)
:class:`FastAdaptive`   ``AdaptiveKalmanFilter(x0, P0, gate_probability=p, mode="q",
                        window=20)`` (``window=None``: growing mean, thesis eq. 3.28)
:class:`FastJazwinski`  ``JazwinskiFilter(x0, P0, gate_probability=p,
                        significance=1.0)`` driven with
                        ``predict(Phi, I, psd_sqrt(Q))``
=====================  ==============================================================

Interface (the same for every wrapper)
--------------------------------------
``f.x`` (n,), ``f.P`` (n, n)
    State and covariance, C-contiguous float64 arrays that stay the same objects
    for the life of the filter (modify them in place; assigning copies into them).
``f.n``, ``f.n_updates``, ``f.n_rejected``, ``f.n_repairs``, ``f.gate_probability``
    As in :class:`~.filters.KalmanFilter` (``gate_probability`` may be set to
    None and back at any time).
``f._gate(dof)``, ``f._check_cov(where)``
    χ² threshold (None without gate) and the covariance health test of
    :meth:`KalmanFilter._check_cov` (:class:`~.filters.FilterDivergenceError` on a
    non-finite state or covariance; eigenvalue-clipping repair with the class's
    ``RuntimeWarning`` text, the reference class named, ``n_repairs += 1``).
``f.inplace``, ``f.after_inplace()``
    With ``inplace`` True and ``x = 0`` the caller may propagate
    ``P <- Phi P Phi^T + Q`` itself and then call ``after_inplace()``, which does
    the rest of ``predict`` (the health test; adaptive: the epoch bookkeeping and
    ``P += diag(q_add)``). The Jazwinski filter needs ``Q`` itself
    (``inplace = False``).
``f.predict(Phi, Q)``
    ``Q`` is the process noise of the step, ``Q_k``.
``f.update(z, H, R, gate=True, aid="")``
    Returns ``(nu, S, accepted, nis, thr)``: the a-priori innovation (m,), its
    covariance ``H P^- H^T + R`` (m, m) (new arrays each call), the decision, the
    NIS ``nu^T S^-1 nu`` of the whole vector and the threshold used (None without
    gate). ``gate=False`` is the same as ``gate_probability=None`` for one call.

References
----------
Thesis ch. 3, sec. 3.2-3.3 (eq. 3.22-3.37); A. H. Jazwinski, *Stochastic Processes
and Filtering Theory*, 1970, ch. 7 and sec. 8.x; A. H. Mohamed, K. P. Schwarz,
"Adaptive Kalman filtering for INS/GPS", J. Geodesy 73, 1999.
"""
from __future__ import annotations

import warnings

import numpy as np
from numpy.linalg import LinAlgError

from ._filter_kernels import (AD_ACTIVE, AD_COUNT, AD_HAVE, JZ_MANOEUVRES, JZ_QHAT,
                              JZ_WINDOW, _check_cov_nb, _jaz_predict_nb, _jaz_stats_nb,
                              _predict_nb, _seq_update_nb, _update_nb)
from .filters import FilterDivergenceError, _as_mat, _chi2_ppf

__all__ = ["FastKalman", "FastSequential", "FastAdaptive", "FastJazwinski"]

_F64 = np.float64
_asc = np.ascontiguousarray


class FastKalman:
    """:class:`~.filters.KalmanFilter` on numba kernels (thesis eq. 3.22-3.25).

    ``predict``: ``x <- Phi x``, ``P <- Phi P Phi^T + Q`` (thesis eq. 3.24);
    ``update``: ``nu = z - H x``, ``S = H P H^T + R``, χ² gate on
    ``nu^T S^-1 nu``, ``K = P H^T S^-1`` (Cholesky), ``x += K nu`` and the Joseph
    form ``P = (I - K H) P (I - K H)^T + K R K^T`` (thesis eq. 3.25; Jazwinski 1970
    ch. 7); after each step the health test of :meth:`_check_cov`.

    Parameters
    ----------
    x0 : array_like (n,)
        Initial state.
    P0 : array_like (n, n)
        Initial covariance (symmetrised).
    gate_probability : float or None
        χ² gate probability in (0, 1); a measurement with
        ``NIS > chi2.ppf(p, m)`` is rejected.
    min_eig : float
        Relative eigenvalue floor of the covariance repair.

    Notes
    -----
    The interface shared by all wrappers is described in :mod:`.fast_filters`.
    """

    _ref_name = "KalmanFilter"
    _where_predict = "predict"
    _where_update = "update"
    _adapt = False
    inplace = True

    def __init__(self, x0, P0, gate_probability: float | None = None, *,
                 min_eig: float = 1e-12):
        x = np.array(x0, dtype=_F64).ravel()
        n = x.size
        P0 = np.asarray(P0, dtype=_F64)
        if P0.shape != (n, n):
            raise ValueError(f"P0 must be ({n}, {n}), got {P0.shape}")
        if gate_probability is not None and not (0.0 < gate_probability < 1.0):
            raise ValueError("gate_probability must be in (0, 1)")
        self._x = _asc(x)
        self._P = _asc(0.5 * (P0 + P0.T))
        self.n = n
        self._shape = (n, n)
        self.gate_probability = gate_probability
        self.min_eig = float(min_eig)
        self.n_updates = 0
        self.n_rejected = 0
        self.n_repairs = 0
        self._L = np.empty((n, n))
        # adaptive bookkeeping (FastAdaptive); unused placeholders otherwise
        self._win = 0
        self._min_samples = 0
        self._dx = np.zeros(n)
        self._dPd = np.zeros(n)
        self._xw = np.zeros(n)
        self._dw = np.zeros(n)
        self._ring = np.zeros((1, n))
        self._acc = np.zeros(n)
        self._ist = np.zeros(4, dtype=np.int64)
        self._q_add = np.zeros(n)
        self._check_cov("initial P")

    # ---- state ----------------------------------------------------------------
    @property
    def x(self) -> np.ndarray:
        """State (n,), always the same array (an assignment is copied into it)."""
        return self._x

    @x.setter
    def x(self, value) -> None:
        self._x[...] = value

    @property
    def P(self) -> np.ndarray:
        """Covariance (n, n), always the same array (an assignment is copied into it)."""
        return self._P

    @P.setter
    def P(self, value) -> None:
        self._P[...] = value

    # ---- covariance health and gate ---------------------------------------------
    def _check_cov(self, where: str) -> None:
        """Symmetrise ``P``; raise on a non-finite ``x``/``P``; repair a non-PD ``P``.

        Same semantics and warning text as :meth:`KalmanFilter._check_cov`
        (eigenvalues clipped to ``min_eig`` times the largest magnitude).
        """
        st = _check_cov_nb(self._x, self._P, self._L)
        if st == 1:
            return
        if st == -1:
            raise FilterDivergenceError(
                f"{self._ref_name}: non-finite state/covariance after {where}")
        P = self._P
        w, V = np.linalg.eigh(P)
        floor = self.min_eig * max(float(np.max(np.abs(w))), 1e-300)
        w_clip = np.maximum(w, floor)
        Pr = (V * w_clip) @ V.T
        P[...] = 0.5 * (Pr + Pr.T)
        self.n_repairs += 1
        warnings.warn(
            f"{self._ref_name}: covariance lost positive definiteness after {where} "
            f"(min eigenvalue {w.min():.3e}); eigenvalues clipped to {floor:.3e} "
            f"(repair #{self.n_repairs})",
            RuntimeWarning, stacklevel=3)

    def _raise(self, st: int) -> None:
        """Raise for a failed update before it changed anything (status -1 or -5)."""
        if st == -5:
            raise ValueError(f"{self._ref_name}: state x or measurement z, H, R must not "
                             "contain infs or NaNs")
        raise FilterDivergenceError(
            f"{self._ref_name}: innovation covariance S not positive definite")

    def _gate(self, dof: int) -> float | None:
        """χ² gate threshold ``chi2.ppf(gate_probability, dof)`` (cached), None without gate."""
        p = self.gate_probability
        if p is None:
            return None
        return _chi2_ppf(p, dof)

    def _meas(self, z, H, R):
        """``z, H, R, m`` as C-contiguous float64 (m,), (m, n), (m, m) (class coercions)."""
        z = _asc(z, dtype=_F64)
        H = _asc(H, dtype=_F64)
        R = _asc(R, dtype=_F64)
        if z.ndim == 1:
            m = z.shape[0]
            if H.shape == (m, self.n) and R.shape == (m, m):
                return z, H, R, m
        z = _asc(np.atleast_1d(z).ravel())
        m = z.shape[0]
        H = _asc(H.reshape(m, self.n))
        R = _asc(_as_mat(R))
        if R.shape != (m, m):
            raise ValueError(f"R must be ({m}, {m}), got {R.shape}")
        return z, H, R, m

    def _mats(self, Phi, Q):
        Phi = _asc(Phi, dtype=_F64)
        Q = _asc(Q, dtype=_F64)
        if Phi.shape != self._shape or Q.shape != self._shape:
            raise ValueError(f"Phi and Q must be {self._shape}, got {Phi.shape}, {Q.shape}")
        return Phi, Q

    # ---- steps --------------------------------------------------------------------
    def predict(self, Phi, Q) -> None:
        """Time update ``x <- Phi x``, ``P <- Phi P Phi^T + Q`` (+ adaptive ``diag(q_add)``)."""
        Phi, Q = self._mats(Phi, Q)
        st = _predict_nb(self._x, self._P, Phi, Q, True, self._adapt, self._dx, self._dPd,
                         self._ring, self._acc, self._ist, self._q_add, self._win,
                         self._min_samples, self._L)
        if st != 1:
            self._check_cov(self._where_predict)

    def after_inplace(self) -> None:
        """The rest of :meth:`predict` after the caller propagated ``P`` in place (``x = 0``)."""
        P = self._P
        st = _predict_nb(self._x, P, P, P, False, self._adapt, self._dx, self._dPd,
                         self._ring, self._acc, self._ist, self._q_add, self._win,
                         self._min_samples, self._L)
        if st != 1:
            self._check_cov(self._where_predict)

    def update(self, z, H, R, gate: bool = True, aid: str = ""):
        """Joseph-form update with the χ² gate; ``(nu, S, accepted, nis, thr)``.

        ``aid`` (the measurement's channel) does not enter the Kalman filter nor the
        adaptive filter of mode ``"q"``.
        """
        z, H, R, m = self._meas(z, H, R)
        thr = self._gate(m) if gate else None
        nu = np.empty(m)
        S = np.empty((m, m))
        st, nis = _update_nb(self._x, self._P, z, H, R, -1.0 if thr is None else thr, nu, S,
                             self._adapt, self._dx, self._dPd, self._xw, self._dw, self._ist)
        if st == -1 or st == -5:
            self._raise(st)
        self.n_updates += 1
        if st == 0:
            self.n_rejected += 1
            return nu, S, False, nis, thr
        if st == -2:
            self._check_cov(self._where_update)
            if self._adapt:
                self._dx += self._x - self._xw
                self._dPd += self._dw - np.diagonal(self._P)
                self._ist[AD_HAVE] = 1
        return nu, S, True, nis, thr


class FastSequential(FastKalman):
    """:class:`~.filters.SequentialKalmanFilter` on a numba kernel (scalar Joseph updates).

    A non-diagonal ``R = L L^T`` is decorrelated first (``z' = L^-1 z``,
    ``H' = L^-1 H``, ``R' = I``); each scalar component is then processed with
    ``s = h P h^T + r``, ``k = P h^T / s``, ``x += k nu_i``,
    ``P = (I - k h) P (I - k h)^T + r k k^T`` (Jazwinski 1970 ch. 7;
    :func:`~._filter_kernels._seq_update_nb`).

    Parameters
    ----------
    x0, P0, gate_probability, min_eig
        As :class:`FastKalman`.
    gate_mode : {"vector", "component"}
        ``"vector"`` (the pipeline's): the full NIS against ``chi2.ppf(p, m)``
        rejects the whole measurement; ``"component"``: each scalar NIS against
        ``chi2.ppf(p, 1)`` skips that component (each counted in ``n_rejected``).

    Attributes
    ----------
    component_accepted : ndarray of bool (m,) or None
        Per-component decisions of the last update.
    component_nis : ndarray (m,) or None
        Per-component scalar NIS of the last update (None after a vector rejection,
        as in the class's record).
    """

    _ref_name = "SequentialKalmanFilter"
    _where_update = "sequential update"

    def __init__(self, x0, P0, gate_probability: float | None = None,
                 gate_mode: str = "vector", *, min_eig: float = 1e-12):
        super().__init__(x0, P0, gate_probability, min_eig=min_eig)
        if gate_mode not in ("component", "vector"):
            raise ValueError("gate_mode must be 'component' or 'vector'")
        self.gate_mode = gate_mode
        self._vector = gate_mode == "vector"
        self.component_accepted = None
        self.component_nis = None

    def update(self, z, H, R, gate: bool = True, aid: str = ""):
        """Sequential update; ``(nu, S, accepted, nis, thr)`` with the full-vector ``S`` and NIS."""
        z, H, R, m = self._meas(z, H, R)
        p = self.gate_probability if gate else None
        thr = None if p is None else _chi2_ppf(p, m if self._vector else 1)
        t = -1.0 if thr is None else thr
        nu = np.empty(m)
        S = np.empty((m, m))
        cn = np.empty(m)
        ok = np.empty(m, dtype=np.bool_)
        st, nis, aux = _seq_update_nb(self._x, self._P, z, H, R, t if self._vector else -1.0,
                                      -1.0 if self._vector else t, nu, S, cn, ok, self._L)
        if st == -1 or st == -5:
            self._raise(st)
        self.n_updates += 1
        self.component_accepted = ok
        if st == 0:
            self.component_nis = None
            self.n_rejected += 1
            return nu, S, False, nis, thr
        self.component_nis = cn
        if st == -4:
            raise LinAlgError(f"{self._ref_name}: R is not positive definite (decorrelation)")
        if st == -3:
            raise FilterDivergenceError(
                f"{self._ref_name}: scalar innovation variance {aux} <= 0")
        n_gated = int(aux)
        self.n_rejected += n_gated
        if st == -2:
            self._check_cov(self._where_update)
        return nu, S, n_gated == 0, nis, thr


class FastAdaptive(FastKalman):
    """:class:`~.adaptive_filters.AdaptiveKalmanFilter` (``mode="q"``) on numba kernels.

    Per epoch ``j`` (the accepted updates between two predictions)
    ``dx_j = Σ K nu`` and ``dP_j = Σ (P^- - P^+)``; the excess
    ``e_j = dx_j^2 - diag dP_j`` is kept over the last ``window`` epochs (or all,
    ``window=None``: growing mean, thesis eq. 3.28), and with at least
    ``min_samples`` epochs stored each prediction updates
    ``q_add <- max(0, q_add + g mean(e))`` (``g = 1/window``, ``1/N`` for the
    growing mean) and uses ``P^- = Phi P Phi^T + Q + diag(q_add)`` (thesis eq. 3.27;
    Mohamed & Schwarz 1999 eq. 26-28; :func:`~._filter_kernels._predict_nb`).

    Parameters
    ----------
    x0, P0, gate_probability, min_eig
        As :class:`FastKalman`.
    window : int or None
        Sliding window of epochs (>= 1), or None for the growing mean.
    min_samples : int
        Stored epochs needed before ``q_add`` is adapted.

    Attributes
    ----------
    q_add : ndarray (n,)
        Adapted addition to the diagonal of ``Q`` (zeros until adapting starts; the
        class's ``_q_add`` is None then, the same effect).
    """

    _ref_name = "AdaptiveKalmanFilter"
    _where_predict = "adaptive predict"
    _adapt = True

    def __init__(self, x0, P0, gate_probability: float | None = None,
                 window: int | None = 20, min_samples: int = 5, *, min_eig: float = 1e-12):
        super().__init__(x0, P0, gate_probability, min_eig=min_eig)
        if window is not None and window < 1:
            raise ValueError("window must be >= 1 or None")
        self.window = window
        self.mode = "q"
        self.min_samples = int(min_samples)
        self._min_samples = self.min_samples
        self._win = 0 if window is None else int(window)
        self._ring = np.zeros((max(self._win, 1), self.n))

    @property
    def q_add(self) -> np.ndarray:
        """Adapted addition to the diagonal of ``Q`` (the live array)."""
        return self._q_add

    @property
    def adapting(self) -> bool:
        """True once ``min_samples`` epochs were stored (the class's ``_q_add`` is set)."""
        return bool(self._ist[AD_ACTIVE])

    @property
    def n_stat(self) -> int:
        """Number of epochs in the statistics (the class's ``info["n_stat"]``)."""
        return int(self._ist[AD_COUNT])


class FastJazwinski(FastKalman):
    """:class:`~.adaptive_filters.JazwinskiFilter` as the pipeline drives it, on numba kernels.

    ``predict(Phi, Q)`` is ``JazwinskiFilter.predict(Phi, I, G)`` with
    ``G = Q^(1/2)`` (eigen square root, negative eigenvalues clipped) and
    ``Q_0 = I``: ``P_0^- = sym(Phi P Phi^T + G G^T)``, ``P^- = P_0^- + q^ G G^T``,
    so ``q^`` acts as a scale correction of ``Q_k`` (thesis eq. 3.37). The update
    estimates ``q^`` from the innovations over a window of ``window`` accepted
    measurements (thesis eq. 3.34-3.36; Jazwinski 1970 sec. 8.x), narrowed to
    ``window_min`` at a manoeuvre and widened by one per steady update to
    ``window_max`` (:func:`~._filter_kernels._jaz_stats_nb`).

    Parameters
    ----------
    x0, P0, gate_probability, min_eig
        As :class:`FastKalman`.
    window_max, window_min : int
        Window bounds, ``1 <= window_min <= window_max``.
    significance : float
        ``k >= 0``: ``k`` standard deviations of the window's numerator sum are
        subtracted before ``q^`` is formed (1.0, the pipeline's setting; the
        class's default is 0).
    gate_during_manoeuvre : bool
        Keep the gate during a flagged manoeuvre (else it is suspended).

    Attributes
    ----------
    q_hat : float
        Current process-noise intensity estimate.
    window : int
        Current window length.

    Notes
    -----
    ``G G^T`` is formed as ``(Q + Q^T)/2`` when ``Q`` is positive definite on its
    support (nothing to clip; the usual case), else from the clipped
    eigendecomposition as the pipeline's ``_psd_sqrt``. The class given
    ``G = _psd_sqrt(Q)`` carries the rounding of the eigen reconstruction,
    ``|G G^T - Q| ~ eps |Q|`` (about 1e-8 relative on the gyro-bias entries of an
    INS ``Q``), scaled by ``1 + q^``; this filter does not. Given a square root
    whose ``G G^T`` reproduces ``Q`` entrywise (a Cholesky factor) the class and this
    filter agree to 1e-9.
    """

    _ref_name = "JazwinskiFilter"
    _where_predict = "Jazwinski predict"
    _where_update = "Jazwinski update"
    inplace = False

    def __init__(self, x0, P0, gate_probability: float | None = None, window_max: int = 20,
                 window_min: int = 3, significance: float = 1.0,
                 gate_during_manoeuvre: bool = False, *, min_eig: float = 1e-12):
        super().__init__(x0, P0, gate_probability, min_eig=min_eig)
        if not significance >= 0.0:
            raise ValueError("significance must be >= 0")
        if not (1 <= window_min <= window_max):
            raise ValueError("need 1 <= window_min <= window_max")
        self.significance = float(significance)
        self.window_max = int(window_max)
        self.window_min = int(window_min)
        self.gate_during_manoeuvre = bool(gate_during_manoeuvre)
        n = self.n
        self._P0prior = self._P.copy()
        self._GGt = np.zeros((n, n))
        self._stats = np.zeros((self.window_max, 3))
        # [window, count, head, have_ggt, window_min, window_max, n_manoeuvre]
        self._jist = np.array([self.window_max, 0, 0, 0, self.window_min, self.window_max, 0],
                              dtype=np.int64)
        self._fst = np.array([0.0, self.significance])

    @property
    def q_hat(self) -> float:
        """Process-noise intensity estimate ``q^``."""
        return float(self._fst[JZ_QHAT])

    @q_hat.setter
    def q_hat(self, value: float) -> None:
        self._fst[JZ_QHAT] = value

    @property
    def window(self) -> int:
        """Current window length."""
        return int(self._jist[JZ_WINDOW])

    @property
    def n_manoeuvre_epochs(self) -> int:
        """Updates flagged as manoeuvre so far."""
        return int(self._jist[JZ_MANOEUVRES])

    def predict(self, Phi, Q) -> None:
        """``P^- = Phi P Phi^T + G (I + q^ I) G^T``, ``G = Q^(1/2)`` (thesis eq. 3.37)."""
        Phi, Q = self._mats(Phi, Q)
        st = _jaz_predict_nb(self._x, self._P, Phi, Q, False, self._P0prior, self._GGt,
                             self._jist, self._fst, self._L)
        if st == 2:
            # Q indefinite or singular on its support: the clipped eigen square root as the
            # pipeline forms it (GGt holds (Q + Q^T) / 2)
            w, V = np.linalg.eigh(self._GGt)
            G = V * np.sqrt(np.clip(w, 0.0, None))
            self._GGt[...] = G @ G.T
            st = _jaz_predict_nb(self._x, self._P, Phi, Q, True, self._P0prior, self._GGt,
                                 self._jist, self._fst, self._L)
        if st != 1:
            self._check_cov(self._where_predict)

    def after_inplace(self) -> None:
        """Not available: the Jazwinski prediction needs ``Q`` (``inplace`` is False)."""
        raise RuntimeError("FastJazwinski cannot be propagated in place (inplace is False): "
                           "call predict(Phi, Q)")

    def update(self, z, H, R, gate: bool = True, aid: str = "", manoeuvre: bool = False):
        """Jazwinski update; ``(nu, S, accepted, nis, thr)``.

        ``manoeuvre`` narrows the window and, unless ``gate_during_manoeuvre``,
        suspends the gate (``thr`` None).
        """
        z, H, R, m = self._meas(z, H, R)
        thr = self._gate(m) if gate else None
        if manoeuvre and not self.gate_during_manoeuvre:
            thr = None
        nu = np.empty(m)
        S = np.empty((m, m))
        d = self._dx
        st, nis = _update_nb(self._x, self._P, z, H, R, -1.0 if thr is None else thr, nu, S,
                             False, d, d, d, d, self._ist)
        if st == -1 or st == -5:
            self._raise(st)
        _jaz_stats_nb(nu, H, R, st != 0, bool(manoeuvre), self._P0prior, self._GGt,
                      self._stats, self._jist, self._fst)
        self.n_updates += 1
        if st == 0:
            self.n_rejected += 1
            return nu, S, False, nis, thr
        if st == -2:
            self._check_cov(self._where_update)
        return nu, S, True, nis, thr
