"""Numba kernels of the sequential, adaptive and Jazwinski filters (:mod:`.fast_filters`).

Each kernel reproduces one step of a reference class of :mod:`.filters` (which
stays the readable definition) on small dense C-contiguous float64 arrays, in
place, so that an epoch of the INS/GNSS integration costs no scipy/numpy
dispatch. The plain Kalman steps are those of :mod:`._integration_kernels`
(:func:`~._integration_kernels._kf_predict_nb`,
:func:`~._integration_kernels._kf_update_nb`,
:func:`~._integration_kernels._chol_nb`), reused here. Model (thesis eq.
3.22-3.23): ``x_{k+1} = Phi_k x_k + w_k``, ``M[w w^T] = Q_k``,
``z_k = H_k x_k + v_k``, ``M[v v^T] = R_k``.

- :func:`_check_cov_nb`: the covariance health test of ``KalmanFilter._check_cov``:
  ``P <- (P + P^T) / 2``, finiteness of ``x`` and ``P``, Cholesky ``P = L L^T``
  (the eigenvalue-clipping repair itself is left to the caller, it is rare).
- :func:`_predict_nb`: ``x <- Phi x``, ``P <- Phi P Phi^T + Q`` (thesis eq. 3.24;
  optional, the caller may have propagated ``P`` itself), then for the adaptive
  filter (``AdaptiveKalmanFilter``, mode ``"q"``; thesis eq. 3.27-3.28, Mohamed &
  Schwarz 1999 eq. 26-28) the epoch bookkeeping: the excess diagonal
  ``e_j = diag(dx_j dx_j^T - dP_j) = dx_j^2 - diag dP_j`` of the epoch just closed
  enters a ring buffer of ``window`` epochs (or a running sum: growing mean,
  thesis eq. 3.28), and with ``N >= min_samples`` stored epochs
  ``q_add <- max(0, q_add + g mean(e))``, ``g = 1 / window`` (``1 / N`` for the
  growing mean); ``P <- P + diag(q_add)``; then the health test.
- :func:`_update_nb`: the Joseph-form Kalman update
  ``K = P H^T S^-1``, ``x <- x + K nu``,
  ``P <- (I - K H) P (I - K H)^T + K R K^T`` (thesis eq. 3.25, Jazwinski 1970
  ch. 7) with the χ² gate ``nu^T S^-1 nu > thr`` (rejected), and for the adaptive
  filter the accumulation ``dx_j += x^+ - x^-``, ``diag dP_j += diag(P^- - P^+)``.
- :func:`_seq_update_nb`: the sequential ("compact") update of
  ``SequentialKalmanFilter``: for a non-diagonal ``R = L L^T`` the measurement is
  decorrelated, ``z' = L^-1 z``, ``H' = L^-1 H``, ``R' = I``; per scalar component
  ``s = h P h^T + r``, ``k = P h^T / s``, ``x <- x + k nu_i`` and the scalar Joseph
  form ``P <- (I - k h) P (I - k h)^T + r k k^T``, evaluated for the symmetric
  ``P`` as ``P - k (P h)^T - (P h) k^T + s k k^T`` (O(n^2), valid for any ``k``);
  vector gate (whole measurement, ``chi2(p, m)``) or component gate (each scalar
  NIS ``nu_i^2 / s_i`` against ``chi2(p, 1)``).
- :func:`_jaz_predict_nb`: Jazwinski prediction (thesis eq. 3.37) with
  ``G = Q^(1/2)`` (eigen square root, negative eigenvalues clipped) and
  ``Q_0 = I``: ``G G^T = V max(W, 0) V^T``, which is ``(Q + Q^T)/2`` when no
  eigenvalue is clipped (:func:`_psd_part_nb`; otherwise the caller supplies it),
  ``P_0^- = sym(Phi P Phi^T + G G^T)``, ``P^- = P_0^- + q^ G G^T``.
- :func:`_jaz_stats_nb`: the Jazwinski update (thesis eq. 3.34-3.36; Jazwinski
  1970 sec. 8.x) is the gated Joseph update of :func:`_update_nb` (gate suspended
  during a manoeuvre by the caller) and this: window control (``window_min`` at a
  manoeuvre, else widened by one up to ``window_max``), per accepted measurement
  ``num = sum_i (nu_i^2 - s_i)``, ``s_i = h_i P_0^- h_i^T + R_ii``,
  ``den = sum_i h_i G G^T h_i^T``, ``c = sum_i 2 s_i^2`` into a ring buffer of
  ``window_max`` entries, and from the last ``window`` of them
  ``q^ = max(0, (sum num - k sqrt(sum c)) / sum den)`` (``k``: significance).

Helpers: :func:`_finite_meas_nb` (finiteness of ``x``, ``z``, ``H``, ``R``),
:func:`~._integration_kernels._innovation_nb` (``nu``, ``S``, its Cholesky factor and
the NIS; shared with the Kalman update),
:func:`_psd_part_nb` (``G G^T`` of the Jazwinski prediction).

Status codes (returned as ``int``): 1 done (accepted, or processed with some
components gated for the sequential filter), 0 rejected by the gate, -1 the
innovation covariance ``S`` is not positive definite, -2 the result needs the
caller's health test (``P`` not positive definite, or ``x``/``P`` not finite), -3
a scalar innovation variance ``s <= 0`` (sequential), -4 ``R`` not positive
definite (sequential decorrelation), -5 a non-finite ``x``, ``z``, ``H`` or ``R``
(nothing changed; the classes' scipy solves raise ``ValueError`` there).

References
----------
Thesis ch. 3, sec. 3.2-3.3 (eq. 3.22-3.37).
A. H. Jazwinski, *Stochastic Processes and Filtering Theory*, Academic Press, 1970,
ch. 7 (Joseph form, sequential processing) and sec. 8.x (adaptive noise estimation).
A. H. Mohamed, K. P. Schwarz, "Adaptive Kalman filtering for INS/GPS",
J. Geodesy 73, 1999.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._integration_kernels import _chol_nb, _innovation_nb, _kf_predict_nb, _kf_update_nb

# layout of the adaptive filter's integer state ``ist``
AD_HAVE, AD_COUNT, AD_HEAD, AD_ACTIVE = 0, 1, 2, 3
# layout of the Jazwinski filter's integer state ``ist`` and float state ``fst``
JZ_WINDOW, JZ_COUNT, JZ_HEAD, JZ_HAVE_GGT, JZ_WMIN, JZ_WMAX, JZ_MANOEUVRES = range(7)
JZ_QHAT, JZ_SIGNIF = 0, 1


@njit(cache=True)
def _check_cov_nb(x, P, L):
    """Health test of a state and covariance (``KalmanFilter._check_cov`` without the repair).

    ``P <- (P + P^T) / 2`` in place, then the finiteness of ``x`` and ``P`` and the
    Cholesky factorisation ``P = L L^T``.

    Parameters
    ----------
    x : ndarray (n,)
        State.
    P : ndarray (n, n)
        Covariance, symmetrised in place.
    L : ndarray (n, n)
        Workspace for the Cholesky factor.

    Returns
    -------
    int
        1 positive definite, 0 finite but not positive definite (to be repaired),
        -1 non-finite.
    """
    n = P.shape[0]
    ok = True
    for i in range(n):
        if not (math.isfinite(x[i]) and math.isfinite(P[i, i])):
            ok = False
        for j in range(i + 1, n):
            v = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = v
            P[j, i] = v
            if not math.isfinite(v):
                ok = False
    if not ok:
        return -1
    return 1 if _chol_nb(P, L) else 0


@njit(cache=True)
def _finite_meas_nb(x, z, H, R):
    """True if ``x``, ``z``, ``H`` and ``R`` are all finite (else the classes' scipy solves
    raise on the innovation)."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return False
    m = z.shape[0]
    for a in range(m):
        if not math.isfinite(z[a]):
            return False
        for j in range(H.shape[1]):
            if not math.isfinite(H[a, j]):
                return False
        for b in range(m):
            if not math.isfinite(R[a, b]):
                return False
    return True


@njit(cache=True)
def _predict_nb(x, P, Phi, Q, prop, adapt, dx, dPd, ring, acc, ist, q_add, window,
                min_samples, L):
    """Time update of the Kalman, sequential and adaptive (mode ``"q"``) filters.

    With ``prop``: ``x <- Phi x``, ``P <- Phi P Phi^T + Q`` (thesis eq. 3.24,
    :func:`~._integration_kernels._kf_predict_nb`); without it the caller has
    propagated ``P`` already (closed loop, ``x = 0``) and ``Phi``, ``Q`` are unused.

    With ``adapt`` the epoch closed by this prediction (if it had an accepted
    update, ``ist[AD_HAVE]``) is stored as in ``AdaptiveKalmanFilter.predict``
    (thesis eq. 3.27-3.28; Mohamed & Schwarz 1999): its excess diagonal

    .. math:: e_j = \\operatorname{diag}(\\Delta x_j \\Delta x_j^T - \\Delta P_j)
              = \\Delta x_j^2 - \\operatorname{diag}\\Delta P_j

    enters the ring buffer ``ring`` (``window`` rows) or, for ``window = 0``
    (growing mean), the running sum ``acc``; ``dx``, ``dPd`` are cleared. With
    ``N >= min_samples`` stored epochs
    ``q_add <- max(0, q_add + g \\bar e)``, ``\\bar e`` their mean (summed oldest
    first), ``g = 1/window`` (``1/N`` for the growing mean). Only the diagonal of the
    mean excess enters ``Q_eff = Q + diag(max(0, diag Q^))``, so storing diagonals
    is equivalent to storing the matrices. Then ``P <- P + diag(q_add)`` (the
    bookkeeping does not depend on ``P``, so the order with the propagation is
    immaterial) and the health test :func:`_check_cov_nb`.

    Parameters
    ----------
    x, P : ndarray (n,), (n, n)
        State and covariance, in place.
    Phi, Q : ndarray (n, n)
        Transition and process noise (used with ``prop``).
    prop, adapt : bool
        Propagate; adaptive bookkeeping.
    dx, dPd : ndarray (n,)
        Accumulated correction and diagonal of its predicted covariance since the
        last prediction (adaptive; cleared here).
    ring : ndarray (max(window, 1), n)
        Ring buffer of excess diagonals.
    acc : ndarray (n,)
        Running sum of excess diagonals (growing mean).
    ist : ndarray of int64 (4,)
        ``[have, count, head, active]``.
    q_add : ndarray (n,)
        Adapted addition to the diagonal of ``Q`` (zeros when not adaptive).
    window, min_samples : int
        Window length (0: growing mean); epochs needed before adapting.
    L : ndarray (n, n)
        Workspace.

    Returns
    -------
    int
        Status of :func:`_check_cov_nb`.
    """
    n = P.shape[0]
    if adapt and ist[AD_HAVE] != 0:
        ist[AD_HAVE] = 0
        if window > 0:
            h = ist[AD_HEAD]
            for i in range(n):
                ring[h, i] = dx[i] * dx[i] - dPd[i]
            ist[AD_HEAD] = (h + 1) % window
            if ist[AD_COUNT] < window:
                ist[AD_COUNT] += 1
        else:
            for i in range(n):
                acc[i] = acc[i] + (dx[i] * dx[i] - dPd[i])
            ist[AD_COUNT] += 1
        for i in range(n):
            dx[i] = 0.0
            dPd[i] = 0.0
        cnt = ist[AD_COUNT]
        if cnt >= min_samples:
            ist[AD_ACTIVE] = 1
            if window > 0:
                gain = 1.0 / window
                first = (ist[AD_HEAD] - cnt + window) % window
                for i in range(n):
                    s = 0.0
                    for j in range(cnt):
                        s += ring[(first + j) % window, i]
                    v = q_add[i] + gain * (s / cnt)
                    q_add[i] = v if v > 0.0 else 0.0
            else:
                gain = 1.0 / cnt
                for i in range(n):
                    v = q_add[i] + gain * (acc[i] / cnt)
                    q_add[i] = v if v > 0.0 else 0.0
    if prop:
        _kf_predict_nb(x, P, Phi, Q)
    if adapt:
        for i in range(n):
            P[i, i] += q_add[i]
    return _check_cov_nb(x, P, L)


@njit(cache=True)
def _update_nb(x, P, z, H, R, thr, nu, S, adapt, dx, dPd, xw, dw, ist):
    """Joseph-form Kalman update with the χ² gate, optionally feeding the adaptive statistics.

    :func:`~._integration_kernels._kf_update_nb` (``KalmanFilter.update``, thesis
    eq. 3.25): ``nu = z - H x``, ``S = H P H^T + R``, ``nis = nu^T S^-1 nu``; with
    ``thr >= 0`` and ``nis > thr`` nothing changes (status 0). Otherwise
    ``K = P H^T S^-1``, ``x += K nu``, ``P = (I - K H) P (I - K H)^T + K R K^T``.
    A non-finite ``x``, ``z``, ``H`` or ``R`` is refused beforehand (status -5); a
    non-finite ``x`` after the update (overflow) is reported like a non-PD ``P``
    (status -2), for the caller's health test to raise. Also the Kalman part of the
    Jazwinski update (:func:`_jaz_stats_nb` does the rest).

    With ``adapt`` (``AdaptiveKalmanFilter.update``, mode ``"q"``) an accepted update
    adds ``x^+ - x^-`` to ``dx`` and ``diag(P^- - P^+)`` to ``dPd`` and sets
    ``ist[AD_HAVE]``; the prior ``x^-`` and ``diag P^-`` are left in ``xw``, ``dw``
    (for status -2 the caller accumulates after repairing ``P``).

    Returns
    -------
    (int, float)
        Status (1, 0, -1, -2, -5; module notes) and the NIS.
    """
    n = x.shape[0]
    if not _finite_meas_nb(x, z, H, R):
        return -5, math.nan
    if adapt:
        for i in range(n):
            xw[i] = x[i]
            dw[i] = P[i, i]
    st, nis = _kf_update_nb(x, P, z, H, R, thr, nu, S)
    if st == 1:
        for i in range(n):
            if not math.isfinite(x[i]):
                st = -2
    if st == 1 and adapt:
        for i in range(n):
            dx[i] = dx[i] + (x[i] - xw[i])
            dPd[i] = dPd[i] + (dw[i] - P[i, i])
        ist[AD_HAVE] = 1
    return st, nis


@njit(cache=True)
def _seq_update_nb(x, P, z, H, R, thr_vec, thr_c, nu, S, comp_nis, comp_ok, L):
    """Sequential scalar update of ``SequentialKalmanFilter`` (Jazwinski 1970 ch. 7), in place.

    1. ``nu = z - H x``, ``S = H P H^T + R``, ``nis = nu^T S^-1 nu`` (the full
       vector, as reported); with ``thr_vec >= 0`` and ``nis > thr_vec`` the whole
       measurement is rejected (status 0, ``comp_ok`` all False).
    2. If ``R`` has a non-zero off-diagonal element, decorrelation with its lower
       Cholesky factor (lower triangle of ``R``): ``z' = L^-1 z``, ``H' = L^-1 H``,
       ``r' = 1``; else ``z' = z``, ``H' = H``, ``r = diag R``.
    3. For each component ``i``: ``s = h P h^T + r_i`` (status -3 if not
       ``s > 0``, the components before it applied, as in the class),
       ``nu_i' = z_i' - h x``, ``comp_nis[i] = nu_i'^2 / s``; with ``thr_c >= 0``
       and ``comp_nis[i] > thr_c`` the component is skipped, else ``k = P h^T / s``,
       ``x += k nu_i'`` and
       ``P <- (I - k h) P (I - k h)^T + r k k^T = P - k (Ph)^T - (Ph) k^T + s k k^T``
       (each element from the same symmetric expression, so a symmetric ``P`` stays
       exactly symmetric, as the class's symmetrisation makes it).
    4. The health test :func:`_check_cov_nb` (status -2 if it fails).

    Parameters
    ----------
    x, P : ndarray (n,), (n, n)
        State and covariance, in place.
    z, H, R : ndarray (m,), (m, n), (m, m)
        Measurement.
    thr_vec, thr_c : float
        Vector and component gate thresholds (< 0: off).
    nu, S : ndarray (m,), (m, m)
        Out: a-priori innovation and its covariance.
    comp_nis : ndarray (m,)
        Out: scalar NIS of each (decorrelated) component (0 where not reached).
    comp_ok : ndarray of bool (m,)
        Out: component decisions.
    L : ndarray (n, n)
        Workspace.

    Returns
    -------
    (int, float, float)
        Status (module notes), full NIS, and the number of gated components (or the
        offending ``s`` for status -3).
    """
    n = x.shape[0]
    m = z.shape[0]
    for a in range(m):
        comp_nis[a] = 0.0
        comp_ok[a] = True
    if not _finite_meas_nb(x, z, H, R):
        return -5, math.nan, 0.0
    nis = _innovation_nb(x, P, z, H, R, nu, S, L, np.empty((n, m)))
    if nis < 0.0:
        return -1, math.nan, 0.0
    if thr_vec >= 0.0 and nis > thr_vec:
        for a in range(m):
            comp_ok[a] = False
        return 0, nis, float(m)
    zd = np.empty(m)
    Hd = np.empty((m, n))
    rd = np.empty(m)
    corr = False
    for a in range(m):
        for b in range(m):
            if a != b and R[a, b] != 0.0:
                corr = True
    if corr:
        if not _chol_nb(R, L):
            return -4, nis, 0.0
        for a in range(m):
            s = z[a]
            for b in range(a):
                s -= L[a, b] * zd[b]
            zd[a] = s / L[a, a]
            rd[a] = 1.0
        for j in range(n):
            for a in range(m):
                s = H[a, j]
                for b in range(a):
                    s -= L[a, b] * Hd[b, j]
                Hd[a, j] = s / L[a, a]
    else:
        for a in range(m):
            zd[a] = z[a]
            rd[a] = R[a, a]
            for j in range(n):
                Hd[a, j] = H[a, j]
    ph = np.empty(n)
    kv = np.empty(n)
    n_gated = 0
    jnz = np.empty(n, dtype=np.int64)
    for a in range(m):
        nz = 0
        hx = 0.0
        for j in range(n):
            h = Hd[a, j]
            if h != 0.0:
                jnz[nz] = j
                nz += 1
                hx += h * x[j]
        s = 0.0
        for i in range(n):
            t = 0.0
            for q in range(nz):
                j = jnz[q]
                t += P[i, j] * Hd[a, j]
            ph[i] = t
            s += Hd[a, i] * t
        s += rd[a]
        if not s > 0.0:
            return -3, nis, s
        nua = zd[a] - hx
        cn = nua * nua / s
        comp_nis[a] = cn
        if thr_c >= 0.0 and cn > thr_c:
            comp_ok[a] = False
            n_gated += 1
            continue
        for i in range(n):
            kv[i] = ph[i] / s
            x[i] += kv[i] * nua
        # every element from the same symmetric expression: P stays exactly symmetric
        for i in range(n):
            ki, pi = kv[i], ph[i]
            for j in range(n):
                P[i, j] = (P[i, j] - (ki * ph[j] + pi * kv[j])) + s * (ki * kv[j])
    if _check_cov_nb(x, P, L) != 1:
        return -2, nis, float(n_gated)
    return 1, nis, float(n_gated)


@njit(cache=True)
def _psd_part_nb(Q, GGt, L):
    """``G G^T`` of the clipped eigen square root of ``Q_s = (Q + Q^T)/2`` when nothing is clipped.

    The pipeline's ``_psd_sqrt`` forms ``G = V max(W, 0)^(1/2)`` from
    ``Q_s = V W V^T``, so ``G G^T = V max(W, 0) V^T``. When ``Q_s`` is positive
    definite on its support (the rows with a non-zero diagonal, the other rows all
    zero), which a Cholesky factorisation of that block shows, nothing is clipped
    and ``G G^T = Q_s`` up to rounding (the eigen reconstruction is exact only to
    ``O(eps |Q|)`` itself): ``GGt <- Q_s``, True. Otherwise (``Q_s`` indefinite or
    singular on its support) False, ``GGt`` holding ``Q_s``: the caller forms
    ``G G^T`` from ``np.linalg.eigh`` as the class does (rare; it keeps LAPACK out
    of the compiled kernels). A non-finite ``Q`` gives a NaN ``G G^T`` and True
    (the covariance health test then raises).
    """
    n = Q.shape[0]
    fast = True
    finite = True
    k = 0
    for i in range(n):
        if Q[i, i] != 0.0:
            k += 1
        for j in range(n):
            v = 0.5 * (Q[i, j] + Q[j, i])
            GGt[i, j] = v
            if not math.isfinite(v):
                finite = False
            elif (Q[i, i] == 0.0 or Q[j, j] == 0.0) and v != 0.0:
                fast = False
    if not finite:
        for i in range(n):
            for j in range(n):
                GGt[i, j] = math.nan
        return True
    if fast and k > 0:
        idx = np.empty(k, dtype=np.int64)
        c = 0
        for i in range(n):
            if Q[i, i] != 0.0:
                idx[c] = i
                c += 1
        A = np.empty((k, k))
        for a in range(k):
            for b in range(k):
                A[a, b] = GGt[idx[a], idx[b]]
        fast = _chol_nb(A, L)
    return fast


@njit(cache=True)
def _jaz_predict_nb(x, P, Phi, Q, ggt_ready, P0prior, GGt, ist, fst, L):
    """Jazwinski time update ``P^- = Phi P Phi^T + G (Q_0 + q^ I) G^T`` (thesis eq. 3.37), in place.

    As the pipeline drives ``JazwinskiFilter``: ``G = Q^(1/2)`` (clipped eigen square
    root), ``Q_0 = I``, so ``G Q_0 G^T = G G^T`` and

    .. math:: P_0^- = \\tfrac12 (M + M^T),\\ M = \\Phi P \\Phi^T + G G^T, \\qquad
              P^- = P_0^- + \\hat q\\, G G^T

    ``G G^T`` comes from :func:`_psd_part_nb`, or, with ``ggt_ready``, is already in
    ``GGt`` (the caller's eigendecomposition when :func:`_psd_part_nb` declines:
    status 2, nothing changed). ``P0prior`` and ``GGt`` keep ``P_0^-`` and ``G G^T``
    for the update's q statistics (``ist[JZ_HAVE_GGT]`` is set);
    ``q^ = fst[JZ_QHAT]``. Then the health test.

    Returns
    -------
    int
        2 (``G G^T`` needed from the caller) or the status of :func:`_check_cov_nb`.
    """
    n = P.shape[0]
    if not ggt_ready and not _psd_part_nb(Q, GGt, L):
        return 2
    _kf_predict_nb(x, P, Phi, GGt)
    q = fst[JZ_QHAT]
    for i in range(n):
        for j in range(n):
            p = P[i, j]
            P0prior[i, j] = p
            P[i, j] = p + q * GGt[i, j]
    ist[JZ_HAVE_GGT] = 1
    return _check_cov_nb(x, P, L)


@njit(cache=True)
def _jaz_stats_nb(nu, H, R, accepted, manoeuvre, P0prior, GGt, stats, ist, fst):
    """Window control and q statistics of ``JazwinskiFilter.update`` (thesis eq. 3.34-3.36).

    Called after the gated Joseph update (:func:`_update_nb`; the caller suspends
    the gate during a manoeuvre) of a measurement whose ``S`` was positive definite;
    the statistics use only a-priori quantities, so the order is immaterial.

    1. Window control (also for a rejected measurement): a manoeuvre sets
       ``window = window_min`` (and counts the epoch), else
       ``window = min(window_max, window + 1)``.
    2. For an accepted measurement after the first prediction, with rows ``h_i``:

       .. math:: s_i = h_i P_0^- h_i^T + R_{ii},\\quad
                 \\mathrm{num} = \\sum_i (\\nu_i^2 - s_i),\\quad
                 \\mathrm{den} = \\sum_i h_i G G^T h_i^T,\\quad
                 c = \\sum_i 2 s_i^2

       ``(num, den, c)`` enter the ring buffer ``stats`` (``window_max`` rows) if
       ``den > 0``; over its last ``window`` entries (oldest first)
       ``q^ = max(0, (Σ num - k sqrt(Σ c)) / Σ den)`` (``k`` = significance: only
       innovations larger than ``k`` standard deviations of the numerator sum under
       ``q = 0`` raise ``q^``; ``q^ = 0`` if ``Σ den = 0``). ``q^`` enters the next
       prediction (:func:`_jaz_predict_nb`).

    Parameters
    ----------
    nu : ndarray (m,)
        A-priori innovation.
    H, R : ndarray (m, n), (m, m)
        Measurement matrix and noise covariance.
    accepted, manoeuvre : bool
        The gate's decision; manoeuvre flag of the epoch.
    P0prior, GGt : ndarray (n, n)
        From :func:`_jaz_predict_nb`.
    stats : ndarray (window_max, 3)
        Ring buffer of ``(num, den, c)``.
    ist : ndarray of int64 (7,)
        ``[window, count, head, have_ggt, window_min, window_max, n_manoeuvre]``.
    fst : ndarray (2,)
        ``[q_hat, significance]``.
    """
    n = H.shape[1]
    m = nu.shape[0]
    if manoeuvre:
        ist[JZ_WINDOW] = ist[JZ_WMIN]
        ist[JZ_MANOEUVRES] += 1
    elif ist[JZ_WINDOW] < ist[JZ_WMAX]:
        ist[JZ_WINDOW] += 1
    if not accepted or ist[JZ_HAVE_GGT] == 0:
        return
    num = 0.0
    den = 0.0
    c = 0.0
    for a in range(m):
        hp = 0.0
        hg = 0.0
        for i in range(n):
            ha = H[a, i]
            if ha != 0.0:
                tp = 0.0
                tg = 0.0
                for j in range(n):
                    tp += P0prior[i, j] * H[a, j]
                    tg += GGt[i, j] * H[a, j]
                hp += ha * tp
                hg += ha * tg
        s0 = hp + R[a, a]
        num += nu[a] * nu[a] - s0
        den += hg
        c += 2.0 * s0 * s0
    wmax = ist[JZ_WMAX]
    if den > 0.0:
        h = ist[JZ_HEAD]
        stats[h, 0] = num
        stats[h, 1] = den
        stats[h, 2] = c
        ist[JZ_HEAD] = (h + 1) % wmax
        if ist[JZ_COUNT] < wmax:
            ist[JZ_COUNT] += 1
    k = min(ist[JZ_WINDOW], ist[JZ_COUNT])
    if k > 0:
        first = (ist[JZ_HEAD] - k + wmax) % wmax
        sn = 0.0
        sd = 0.0
        sc = 0.0
        for j in range(k):
            r = (first + j) % wmax
            sn += stats[r, 0]
            sd += stats[r, 1]
            sc += stats[r, 2]
        sn -= fst[JZ_SIGNIF] * math.sqrt(sc)
        if sd > 0.0:
            q = sn / sd
            fst[JZ_QHAT] = q if q > 0.0 else 0.0
        else:
            fst[JZ_QHAT] = 0.0
