"""Numba kernels of :class:`~.fast_set_membership.FastSetMembership` (ellipsoidal set-membership filter).

The filter is the one of :class:`~.set_membership.SetMembershipFilter` (Schweppe 1968;
Fogel & Huang 1982), which stays the readable reference; these kernels compute
the same steps on small dense arrays without any scipy/numpy dispatch.  The
state set is the ellipsoid ``E(x, P) = {ξ : (ξ - x)ᵀ P⁻¹ (ξ - x) ≤ 1}``.

Prediction (:func:`_smf_predict_nb`)
    Outer bound of the Minkowski sum ``Φ E(x, P) ⊕ E(0, Q)``:

    .. math::

        A = \\Phi P \\Phi^T,\\quad t_a = \\sum_i w_i A_{ii},\\quad
        t_b = \\sum_i w_i Q_{ii},\\quad p = \\sqrt{t_a / t_b},

        x^- = \\Phi x,\\qquad P^- = (1 + 1/p)\\, A + (1 + p)\\, Q

    (``P⁻ = A`` when ``t_b ≤ 0``); ``p`` minimises the weighted trace
    ``Σ w_i P⁻_ii`` of the bound, ``w_i = 1 / scale_i²``.

Update with ``z = H x + v``, ``vᵀ R⁻¹ v ≤ 1`` (:func:`_smf_update_nb`)
    For ``λ ∈ (0, 1)`` the intersection lies in the ellipsoid (:func:`_smf_fuse_nb`)

    .. math::

        W = P / (1 - λ),\\quad V = R / λ,\\quad S = H W H^T + V,\\quad
        K = W H^T S^{-1},\\quad δ = ν^T S^{-1} ν,\\quad ν = z - H x,

        x^+ = x + K ν,\\qquad P^+(λ) = (1 - δ)\\,(W - K H W)

    (``K`` and ``δ`` from the Cholesky factor of ``(S + Sᵀ)/2``, ``P⁺``
    symmetrised).  ``δ ≥ 1`` means the intersection is empty (the
    objective is then ``-∞`` and the measurement is rejected).  ``λ``
    minimises ``f(λ) = Σ w_i P⁺_ii`` (``crit=0``, weighted trace) or
    ``log det P⁺`` (``crit=1``, from the Cholesky factor of ``P⁺``):
    ``f`` is tabulated on the 25 points ``linspace(0.02, 0.98, 25)``
    (an empty intersection at any of them rejects the measurement), then
    refined on the bracket of the grid minimum ``i`` (``(g_{i-1}, g_{i+1})``,
    with ``10⁻⁶`` / ``1 - 10⁻⁶`` at the ends) by Brent's bounded
    minimisation (below); the refined ``λ`` is used if its value is finite and
    not above the grid value, else ``g_i``.  If the fused ellipsoid is not
    smaller (``f(P⁺) ≥ f(P)``) the prior one is kept (zero gain).

Bounded scalar minimisation (:func:`_bmin_start`, :func:`_bmin_feed`)
    Brent's method without derivatives on ``[a, b]`` (Brent 1973, ch. 5,
    procedure *localmin*; the ``fmin`` function of Forsythe, Malcolm & Moler
    1977, ch. 8): golden-section steps ``d = c e``, ``c = (3 - √5)/2``,
    ``e`` the distance from ``x`` to the farther end, or, when the previous
    steps shrank enough, the minimum of the parabola through
    ``(v, f_v), (w, f_w), (x, f_x)``

    .. math::

        r = (x - w)(f_x - f_v),\\quad q = (x - v)(f_x - f_w),\\quad
        p = (x - v) q - (x - w) r,\\quad d = \\frac{p}{2 (q - r)}

    (sign folded into ``q > 0``), accepted if ``|p| < |q e_{old}| / 2`` and the
    point falls inside ``(a, b)``; no point is evaluated closer than
    ``tol₁ = √ε |x| + t / 3`` to ``x`` or ``2 tol₁`` to ``a``, ``b``, and the
    search stops when ``|x - (a + b)/2| ≤ 2 tol₁ - (b - a)/2``, or after
    ``maxiter`` evaluations.  With ``√ε = √(2.2·10⁻¹⁶)``, ``t = xatol`` and
    ``maxiter = 500`` the sequence of evaluated points, the returned ``x`` and
    ``f(x)`` are those of ``scipy.optimize.minimize_scalar(f, bounds=(a, b),
    method="bounded", options=dict(xatol=t))`` (verified in the tests).
    The minimiser is written in reverse communication (the caller evaluates
    ``f`` at ``state[_U]`` and feeds the value back), so the same compiled
    code serves the filter kernel and Python test functions
    (:func:`bounded_minimize`).

All kernels use ``error_model="numpy"`` (a division by zero gives ``inf``/``nan``
as in numpy, caught by the finiteness checks, instead of an exception) and no
``fastmath`` (the iterates must follow IEEE arithmetic exactly).

References
----------
F. C. Schweppe, "Recursive state estimation: unknown but bounded errors and
system inputs", IEEE TAC 13(1), 1968.
E. Fogel, Y. F. Huang, "On the value of information in system identification -
bounded noise case", Automatica 18(2), 1982.
R. P. Brent, *Algorithms for Minimization without Derivatives*, Prentice-Hall,
1973, ch. 5.
G. E. Forsythe, M. A. Malcolm, C. B. Moler, *Computer Methods for Mathematical
Computations*, Prentice-Hall, 1977, ch. 8.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._integration_kernels import _chol_nb

__all__ = [
    "BMIN_STATE_SIZE",
    "N_GRID",
    "bounded_minimize",
    "smf_workspace_size",
    "smf_workspace_views",
]

#: squared inverse golden ratio ``(3 - √5) / 2``
_GOLD = 0.5 * (3.0 - math.sqrt(5.0))
#: square root of the machine-precision constant used by scipy's bounded method
_SQRT_EPS = math.sqrt(2.2e-16)

# layout of the minimiser state vector
_A, _B, _X, _W, _V, _FX, _FW, _FV, _E, _D, _U, _TOL, _NUM, _MAXIT = range(14)
BMIN_STATE_SIZE = 16
N_GRID = 25


# --------------------------------------------------------------------------- minimiser
@njit(cache=True, error_model="numpy")
def _bmin_start(st, lo, hi, xatol, maxiter):
    """Start Brent's bounded minimisation of ``f`` on ``[lo, hi]``.

    Parameters
    ----------
    st : ndarray (BMIN_STATE_SIZE,)
        State vector, overwritten.
    lo, hi : float
        Bounds (``lo < hi``).
    xatol : float
        Absolute tolerance ``t`` of the stopping rule.
    maxiter : int
        Maximum number of function evaluations.

    Returns
    -------
    u : float
        First point at which ``f`` must be evaluated, ``lo + c (hi - lo)``
        (its value is then passed to :func:`_bmin_feed`).
    """
    u = lo + _GOLD * (hi - lo)
    st[_A] = lo
    st[_B] = hi
    st[_X] = u
    st[_W] = u
    st[_V] = u
    st[_U] = u
    st[_E] = 0.0
    st[_D] = 0.0
    st[_TOL] = xatol
    st[_NUM] = 0.0
    st[_MAXIT] = maxiter
    return u


@njit(cache=True, error_model="numpy")
def _bmin_feed(st, fu):
    """Feed ``f(st[_U])`` to the minimiser and choose the next point.

    One iteration of Brent's *localmin* (see the module notes): update the
    bracket ``[a, b]`` and the three best points ``x`` (best), ``w`` (second),
    ``v`` (previous ``w``) with the new value, test the stopping rule and
    compute the next golden-section or parabolic point.

    Parameters
    ----------
    st : ndarray (BMIN_STATE_SIZE,)
        State from :func:`_bmin_start` / previous calls, updated in place.
    fu : float
        Value of the objective at ``st[_U]``.

    Returns
    -------
    status : int
        0: evaluate the objective at ``st[_U]`` and call again; 1: converged;
        2: ``maxiter`` evaluations done.  When finished the result is
        ``x = st[_X]``, ``f(x) = st[_FX]``, ``st[_NUM]`` evaluations.
    """
    a = st[_A]
    b = st[_B]
    x = st[_X]
    w = st[_W]
    v = st[_V]
    fx = st[_FX]
    fw = st[_FW]
    fv = st[_FV]
    e = st[_E]
    d = st[_D]
    u = st[_U]
    num = st[_NUM]
    if num == 0.0:                   # the first point: x = w = v = u
        fx = fu
        fw = fu
        fv = fu
    elif fu <= fx:                   # u is the new best point
        if u >= x:
            a = x
        else:
            b = x
        v = w
        fv = fw
        w = x
        fw = fx
        x = u
        fx = fu
    else:                            # x stays; u narrows the bracket
        if u < x:
            a = u
        else:
            b = u
        if fu <= fw or w == x:
            v = w
            fv = fw
            w = u
            fw = fu
        elif fu <= fv or v == x or v == w:
            v = u
            fv = fu
    num += 1.0
    st[_A] = a
    st[_B] = b
    st[_X] = x
    st[_W] = w
    st[_V] = v
    st[_FX] = fx
    st[_FW] = fw
    st[_FV] = fv
    st[_NUM] = num
    if num > 1.0 and num >= st[_MAXIT]:
        return 2
    xm = 0.5 * (a + b)
    tol1 = _SQRT_EPS * abs(x) + st[_TOL] / 3.0
    tol2 = 2.0 * tol1
    if abs(x - xm) <= tol2 - 0.5 * (b - a):
        return 1
    golden = True
    if abs(e) > tol1:                # try a parabola through v, w, x
        r = (x - w) * (fx - fv)
        q = (x - v) * (fx - fw)
        p = (x - v) * q - (x - w) * r
        q = 2.0 * (q - r)
        if q > 0.0:
            p = -p
        q = abs(q)
        e_old = e
        e = d
        if abs(p) < abs(0.5 * q * e_old) and p > q * (a - x) and p < q * (b - x):
            golden = False
            d = p / q
            u = x + d
            if (u - a) < tol2 or (b - u) < tol2:   # not too close to the ends
                d = tol1 if xm - x >= 0.0 else -tol1
    if golden:
        e = (a - x) if x >= xm else (b - x)
        d = _GOLD * e
    if abs(d) >= tol1:               # not too close to x
        u = x + d
    else:
        u = x + (tol1 if d >= 0.0 else -tol1)
    st[_E] = e
    st[_D] = d
    st[_U] = u
    return 0


def bounded_minimize(f, lo: float, hi: float, xatol: float = 1e-6, maxiter: int = 500):
    """Minimise a Python scalar function on ``[lo, hi]`` with the compiled Brent minimiser.

    Drives :func:`_bmin_start` / :func:`_bmin_feed` (the code the filter kernel
    uses) from Python, e.g. to compare with
    ``scipy.optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded",
    options=dict(xatol=xatol, maxiter=maxiter))``.

    Parameters
    ----------
    f : callable
        ``f(float) -> float``.
    lo, hi : float
        Bounds, ``lo < hi``.
    xatol : float
        Absolute tolerance (the relative part is ``√(2.2·10⁻¹⁶) |x|``).
    maxiter : int
        Maximum number of evaluations.

    Returns
    -------
    x, fx : float
        Best point and its value.
    nfev : int
        Number of evaluations.
    converged : bool
        False if stopped by ``maxiter``.
    """
    if not lo < hi:
        raise ValueError("bounds must satisfy lo < hi")
    st = np.zeros(BMIN_STATE_SIZE)
    u = _bmin_start(st, float(lo), float(hi), float(xatol), float(maxiter))
    while True:
        status = _bmin_feed(st, float(f(u)))
        if status:
            break
        u = st[_U]
    return float(st[_X]), float(st[_FX]), int(st[_NUM]), status == 1


# --------------------------------------------------------------------------- filter
@njit(cache=True)
def smf_workspace_size(n, m):
    """Length of the float64 workspace of :func:`_smf_update_nb` for ``n`` states, ``m`` rows."""
    return 2 * n * n + 2 * n * m + 7 * m * m + m + N_GRID + BMIN_STATE_SIZE + 4


def smf_workspace_views(ws: np.ndarray, n: int, m: int) -> dict:
    """Named views of the workspace of :func:`_smf_update_nb` (inspection and tests).

    After an update ``HP = H P``, ``HPHt = H P Hᵀ``, ``G = H P diag(w) P Hᵀ``
    and ``pre`` (see :func:`_smf_fuse_nb`) hold the per-update constants of the
    prior ``P``; ``st`` the state of the λ search (``st[_X]``, ``st[_FX]``,
    ``st[_NUM]``); ``vals`` the objective on the grid.

    Parameters
    ----------
    ws : ndarray
        Workspace of length ``smf_workspace_size(n, m)``.
    n, m : int
        States and measurement rows.

    Returns
    -------
    dict of str to ndarray
    """
    shapes = [("HP", (m, n)), ("Kt", (m, n)), ("HPHt", (m, m)), ("S", (m, m)), ("Sh", (m, m)),
              ("L", (m, m)), ("Li", (m, m)), ("G", (m, m)), ("Rs", (m, m)), ("t", (m,)),
              ("Pn", (n, n)), ("Lx", (n, n)), ("vals", (N_GRID,)), ("st", (BMIN_STATE_SIZE,)),
              ("pre", (4,))]
    out, o = {}, 0
    for name, shp in shapes:
        k = int(np.prod(shp))
        out[name] = ws[o:o + k].reshape(shp)
        o += k
    assert o == smf_workspace_size(n, m)
    return out


@njit(cache=True, error_model="numpy")
def _logdet_chol_nb(A, L):
    """``log det A`` from the Cholesky factor ``L`` (work array) of ``A``; ``+inf`` if not PD."""
    if not _chol_nb(A, L):
        return np.inf
    s = 0.0
    for i in range(A.shape[0]):
        s += math.log(L[i, i])
    return 2.0 * s


@njit(cache=True, error_model="numpy")
def _smf_fuse_nb(lam, P, HP, HPHt, R, nu, w, crit, full, pre, G, S, Sh, L, Li, Kt, t, Pn, Lx):
    """Bounding ellipsoid of the intersection for one ``λ`` (module notes), no allocation.

    The objective needs only ``m × m`` work per ``λ`` (``c = 1 - λ``,
    ``g = 1 - δ``, ``G = H P diag(w) P Hᵀ``):

    .. math::

        \\sum_i w_i P^+_{ii} = g \\left(\\frac{\\operatorname{tr}_w P}{c}
            - \\frac{\\operatorname{tr}(S^{-1} G)}{c^2}\\right),

        \\log\\det P^+ = n \\log g + \\log\\det P - n \\log c + \\log\\det R
            - m \\log λ - \\log\\det S

    (the second by the matrix determinant lemma,
    ``det(W - W Hᵀ S⁻¹ H W) = det W det V / det S``); the full ``P⁺`` is formed
    only when ``full`` (or for ``"det"`` when ``P`` or ``R`` is not positive
    definite, then ``log det`` from its Cholesky factor, ``+inf`` if it fails).

    Parameters
    ----------
    lam : float
        ``λ ∈ (0, 1)``.
    P : (n, n)
        Prior shape matrix.
    HP, HPHt : (m, n), (m, m)
        ``H P`` and ``H P Hᵀ`` (so that ``H W = H P / c``).
    R : (m, m)
        Measurement-noise shape matrix.
    nu : (m,)
        Innovation ``z - H x``.
    w : (n,)
        Trace weights ``1 / scale²``.
    crit : int
        0 weighted trace, 1 log-determinant.
    full : bool
        Form the gain (``Kt = Kᵀ``) and the full shape matrix ``Pn = P⁺(λ)``.
    pre : (4,)
        Per-update constants: ``tr_w P``, ``log det P``, ``log det (R + Rᵀ)/2``,
        1 if the determinant lemma is usable (both finite) else 0.
    G : (m, m)
        ``H P diag(w) P Hᵀ``.
    S, Sh, L, Li, Kt, t, Pn, Lx : work arrays
        (m, m) ``S``, its symmetric part, its Cholesky factor ``L``, ``L⁻¹``;
        (m, n) transposed gain ``Kᵀ``; (m,) ``L⁻¹ ν``; (n, n) ``P⁺(λ)`` and its Cholesky
        factor.

    Returns
    -------
    ok : bool
        False if ``(S + Sᵀ)/2`` is not positive definite.
    delta : float
        ``δ = νᵀ S⁻¹ ν``.
    f : float
        Objective of ``P⁺(λ)``, ``-inf`` if ``δ ≥ 1`` (empty intersection).
    """
    m = HP.shape[0]
    n = HP.shape[1]
    c = 1.0 - lam
    ic = 1.0 / c
    il = 1.0 / lam
    for a in range(m):
        for b in range(m):
            S[a, b] = HPHt[a, b] * ic + R[a, b] * il
    for a in range(m):
        for b in range(m):
            Sh[a, b] = 0.5 * (S[a, b] + S[b, a])
    if not _chol_nb(Sh, L):
        return False, np.nan, np.nan
    # Li = L^-1 (lower triangular)
    for j in range(m):
        d = 1.0 / L[j, j]
        Li[j, j] = d
        for i in range(j):
            Li[i, j] = 0.0
    for j in range(m):
        for i in range(j + 1, m):
            s = 0.0
            for k in range(j, i):
                s -= L[i, k] * Li[k, j]
            Li[i, j] = s * Li[i, i]
    # delta = |L^-1 nu|^2
    delta = 0.0
    for a in range(m):
        s = 0.0
        for b in range(a + 1):
            s += Li[a, b] * nu[b]
        t[a] = s
        delta += s * s
    if delta >= 1.0:
        return True, delta, -np.inf
    g = 1.0 - delta
    lemma = pre[3] != 0.0
    if not full and crit == 0:
        # tr(S^-1 G) = sum_ab (L^-T L^-1)_ab G_ab
        tr = 0.0
        for a in range(m):
            for b in range(m):
                s = 0.0
                for k in range(max(a, b), m):
                    s += Li[k, a] * Li[k, b]
                tr += s * G[a, b]
        return True, delta, g * (pre[0] * ic - tr * (ic * ic))
    if crit == 1 and lemma:
        lds = 0.0
        for a in range(m):
            lds += math.log(L[a, a])
        f = (n * math.log(g) + pre[1] - n * math.log(c) + pre[2] - m * math.log(lam)
             - 2.0 * lds)
        if not full:
            return True, delta, f
    # K^T = S^-1 (H W) = ic (L^-T L^-1) (H P); Sh <- S^-1 (no longer needed as S)
    for a in range(m):
        for b in range(a, m):
            s = 0.0
            for k in range(b, m):
                s += Li[k, a] * Li[k, b]
            Sh[a, b] = s * ic
            Sh[b, a] = s * ic
    for a in range(m):
        for j in range(n):
            Kt[a, j] = 0.0
        for b in range(m):
            sab = Sh[a, b]
            for j in range(n):
                Kt[a, j] += sab * HP[b, j]
    # Pn = g (W - K H W) = g (P - K H P) / c, symmetrised (row-wise, contiguous)
    for i in range(n):
        for j in range(n):
            Pn[i, j] = P[i, j]
        for a in range(m):
            kai = Kt[a, i]
            for j in range(n):
                Pn[i, j] -= kai * HP[a, j]
    for i in range(n):
        Pn[i, i] = g * (Pn[i, i] * ic)
        for j in range(i + 1, n):
            v = g * (0.5 * (Pn[i, j] + Pn[j, i]) * ic)
            Pn[i, j] = v
            Pn[j, i] = v
    if crit == 1:
        if lemma:
            return True, delta, f
        return True, delta, _logdet_chol_nb(Pn, Lx)
    f = 0.0
    for i in range(n):
        f += w[i] * Pn[i, i]
    return True, delta, f


@njit(cache=True, error_model="numpy")
def _smf_update_nb(x, P, z, H, R, w, grid, crit, ws, nu, S_out):
    """One ellipsoidal set-membership update in place (the steps of ``SetMembershipFilter._update_one``).

    Parameters
    ----------
    x : (n,)
        Centre, updated in place.
    P : (n, n)
        Shape matrix (symmetric), updated in place.
    z : (m,)
        Measurement.
    H : (m, n)
        Measurement matrix.
    R : (m, m)
        Shape matrix of the measurement-error ellipsoid ``vᵀ R⁻¹ v ≤ 1``.
    w : (n,)
        Trace weights ``1 / scale²``.
    grid : (N_GRID,)
        ``numpy.linspace(0.02, 0.98, 25)``.
    crit : int
        0 weighted trace, 1 log-determinant.
    ws : (smf_workspace_size(n, m),)
        Work array.
    nu, S_out : (m,), (m, m)
        Output: innovation ``z - H x`` (prior) and, when accepted, the ``S`` of
        the final fuse, when rejected ``H P Hᵀ + R``.

    Returns
    -------
    status : int
        1 updated; 2 accepted but the prior ellipsoid kept (no ``λ`` shrinks
        it; zero gain); 0 rejected (empty intersection); -1 ``S`` not positive
        definite; -2 non-finite result.
    delta : float
        ``δ = νᵀ S⁻¹ ν`` of the final fuse (``inf`` when rejected).
    lam : float
        ``λ`` of the final fuse (also when the prior was kept; 0 when rejected).
    """
    n = x.shape[0]
    m = z.shape[0]
    o = 0
    HP = ws[o:o + n * m].reshape((m, n))
    o += n * m
    Kt = ws[o:o + n * m].reshape((m, n))
    o += n * m
    HPHt = ws[o:o + m * m].reshape((m, m))
    o += m * m
    S = ws[o:o + m * m].reshape((m, m))
    o += m * m
    Sh = ws[o:o + m * m].reshape((m, m))
    o += m * m
    L = ws[o:o + m * m].reshape((m, m))
    o += m * m
    Li = ws[o:o + m * m].reshape((m, m))
    o += m * m
    G = ws[o:o + m * m].reshape((m, m))
    o += m * m
    Rs = ws[o:o + m * m].reshape((m, m))
    o += m * m
    t = ws[o:o + m]
    o += m
    Pn = ws[o:o + n * n].reshape((n, n))
    o += n * n
    Lx = ws[o:o + n * n].reshape((n, n))
    o += n * n
    vals = ws[o:o + N_GRID]
    o += N_GRID
    st = ws[o:o + BMIN_STATE_SIZE]
    o += BMIN_STATE_SIZE
    pre = ws[o:o + 4]
    # nu = z - H x, H P (zeros of H skipped), H P H^T
    for a in range(m):
        s = z[a]
        for k in range(n):
            s -= H[a, k] * x[k]
        nu[a] = s
    for a in range(m):
        for j in range(n):
            HP[a, j] = 0.0
        for k in range(n):
            h = H[a, k]
            if h != 0.0:
                for j in range(n):
                    HP[a, j] += h * P[k, j]
    for a in range(m):
        for b in range(m):
            s = 0.0
            for k in range(n):
                s += HP[a, k] * H[b, k]
            HPHt[a, b] = s
    # per-update constants of the objective
    if crit == 0:
        s = 0.0
        for i in range(n):
            s += w[i] * P[i, i]
        pre[0] = s
        for a in range(m):
            for b in range(m):
                s = 0.0
                for i in range(n):
                    s += HP[a, i] * w[i] * HP[b, i]
                G[a, b] = s
        pre[3] = 0.0
    else:
        pre[1] = _logdet_chol_nb(P, Lx)
        for a in range(m):
            for b in range(m):
                Rs[a, b] = 0.5 * (R[a, b] + R[b, a])
        pre[2] = _logdet_chol_nb(Rs, Sh)
        pre[3] = 1.0 if (math.isfinite(pre[1]) and math.isfinite(pre[2])) else 0.0
    # one evaluation site (compiled once): phase 0 the coarse grid (emptiness check and
    # bracket of the minimum), 1 Brent's refinement on the bracket, 2 the final fuse
    rejected = False
    phase = 0
    g = 0
    i = 0
    lam = grid[0]
    lamv = lam
    fnew = np.nan
    while True:
        ok, delta, f = _smf_fuse_nb(lamv, P, HP, HPHt, R, nu, w, crit, phase == 2, pre, G,
                                    S, Sh, L, Li, Kt, t, Pn, Lx)
        if not ok:
            return -1, np.nan, np.nan
        if phase == 0:
            if f == -np.inf:
                rejected = True
                break
            vals[g] = f
            g += 1
            if g < N_GRID:
                lamv = grid[g]
                continue
            # argmin with numpy's rule (the first NaN wins, else the first minimum)
            i = 0
            for k in range(N_GRID):
                if vals[k] != vals[k]:
                    i = k
                    break
                if vals[k] < vals[i]:
                    i = k
            lo = grid[i - 1] if i > 0 else 1e-6
            hi = grid[i + 1] if i < N_GRID - 1 else 1 - 1e-6
            lamv = _bmin_start(st, lo, hi, 1e-6, 500.0)
            phase = 1
        elif phase == 1:
            if _bmin_feed(st, f) == 0:
                lamv = st[_U]
                continue
            fbest = st[_FX]
            lam = st[_X] if (math.isfinite(fbest) and fbest <= vals[i]) else grid[i]
            lamv = lam
            phase = 2
        else:
            fnew = f
            rejected = delta >= 1.0
            break
    if rejected:
        for a in range(m):
            for b in range(m):
                S_out[a, b] = HPHt[a, b] + R[a, b]
        return 0, np.inf, 0.0
    for a in range(m):
        for b in range(m):
            S_out[a, b] = S[a, b]
    # objective of the prior: the fused ellipsoid must be smaller
    if crit == 1:
        fprior = pre[1]
    else:
        fprior = pre[0]
    if fnew >= fprior:
        return 2, delta, lam
    fin = True
    for i in range(n):
        s = 0.0
        for a in range(m):
            s += Kt[a, i] * nu[a]
        x[i] += s
        fin = fin and math.isfinite(x[i])
    for i in range(n):
        for j in range(n):
            v = Pn[i, j]
            P[i, j] = v
            fin = fin and math.isfinite(v)
    return (1 if fin else -2), delta, lam


@njit(cache=True, error_model="numpy")
def _smf_predict_nb(x, P, Phi, Q, w, y, M, T):
    """Set-membership prediction in place: outer bound of ``Φ E(x, P) ⊕ E(0, Q)`` (module notes).

    Parameters
    ----------
    x : (n,)
        Centre, ``x ← Φ x``.
    P : (n, n)
        Shape matrix (symmetric), ``P ← (1 + 1/p) A + (1 + p) Q`` symmetrised,
        ``A = Φ P Φᵀ`` (``P ← A`` when ``Σ w_i Q_ii ≤ 0``).
    Phi, Q : (n, n)
        Transition matrix and process-noise shape matrix.
    w : (n,)
        Trace weights ``1 / scale²``.
    y, M, T : (n,), (n, n), (n, n)
        Work arrays.

    Returns
    -------
    finite : bool
        False if ``x`` or ``P`` became non-finite.

    Notes
    -----
    ``A = Φ (Φ P)ᵀ`` (``P`` symmetric): ``M = Φ P``, ``T = Mᵀ``, then
    ``M ← Φ T``; both products in i-k-j order over contiguous rows, zeros
    of ``Φ`` skipped.
    """
    n = x.shape[0]
    for i in range(n):
        y[i] = 0.0
        for j in range(n):
            M[i, j] = 0.0
    for i in range(n):
        for k in range(n):
            p = Phi[i, k]
            if p != 0.0:
                y[i] += p * x[k]
                for j in range(n):
                    M[i, j] += p * P[k, j]
    for i in range(n):
        for j in range(n):
            T[j, i] = M[i, j]
    for i in range(n):
        for j in range(n):
            M[i, j] = 0.0
        for k in range(n):
            p = Phi[i, k]
            if p != 0.0:
                for j in range(n):
                    M[i, j] += p * T[k, j]
    ta = 0.0
    tb = 0.0
    for i in range(n):
        ta += w[i] * M[i, i]
        tb += w[i] * Q[i, i]
    fin = True
    for i in range(n):
        x[i] = y[i]
        fin = fin and math.isfinite(y[i])
    scaled = tb > 0.0
    ca = 1.0
    cb = 0.0
    if scaled:
        p = math.sqrt(ta / tb)
        ca = 1.0 + 1.0 / p
        cb = 1.0 + p
    for i in range(n):
        for j in range(i, n):
            if scaled:
                v = 0.5 * ((ca * M[i, j] + cb * Q[i, j]) + (ca * M[j, i] + cb * Q[j, i]))
            else:
                v = 0.5 * (M[i, j] + M[j, i])
            P[i, j] = v
            P[j, i] = v
            fin = fin and math.isfinite(v)
    return fin
