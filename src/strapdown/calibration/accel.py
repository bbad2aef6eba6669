"""Accelerometer triad calibration from static positions against gravity (thesis 3.5).

Model (thesis eq. 3.42-3.43, :mod:`strapdown.calibration.model`)::

    u = K f + b + n,        K = diag(1 + s) + M

with the mean outputs ``u`` of each static position, the true specific force
``f = -C_bn g^n`` in body axes, the sensitivity matrix ``K`` (scale factors and
misalignment angles ``alpha_i, beta_i`` of the sensitive axes) and the bias ``b``.

Methods of :func:`calibrate_accel`:

``"pairs"`` (thesis 3.5, "pairs of equations for each parameter"; Titterton &
Weston 2nd ed. 8.5.1, six-position test)
    With axis ``i`` up / down, ``u(+-i) = +-g K e_i + b``, so

    .. math::

        K_{ji} = \\frac{u_j(+i) - u_j(-i)}{2g}, \\qquad
        b_j = \\frac{u_j(+j) + u_j(-j)}{2}.

    (Sensor ``j``'s bias from the pair in which its own axis is vertical.)
``"lsq"`` (Groves 2nd ed. 4.4; Titterton & Weston 8.5.2)
    Linear least squares per sensor row ``u_j = [f^T, 1] [K_j; b_j]`` over any
    ``>= 6`` positions of known attitude whose ``f`` span 3-D. On exactly the 6
    canonical positions it gives the same ``K`` as ``"pairs"`` and
    ``b_j = mean of the three pair means``.
norm (``f_true=None``: attitudes not known exactly)
    ``|K^-1 (u - b)| = g`` for every position, solved by Gauss-Newton
    (:func:`scipy.optimize.least_squares`). Any ``K R`` with ``R`` a rotation fits
    equally, so ``K`` is made **lower triangular** with a positive diagonal
    (``K = L Q`` of the true matrix): sensor x defines body x, sensors x and y the
    body x-y plane. 9 parameters, ``>= 9`` positions, and the up directions must not
    lie on a quadric other than the sphere (e.g. :func:`~.stand.positions` ``"12"``).

Uncertainty: ``cov = sigma^2 (H^T H)^-1`` (``sigma`` given, weighted) or
``sigma_hat^2 = RSS / (m - p)`` per sensor (``m`` positions, ``p`` = 4 per sensor
row, 9 for the norm method), linearized for the norm method. Positions whose
studentized residual exceeds ``outlier_threshold`` are flagged (wrong attitude
entered, motion during the static interval), removed one at a time (the worst
first, then refit: one gross error spreads into the others' residuals) and the
result is estimated from the remaining positions.
"""
from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from ..earth import normal_gravity
from ..errors import InputError
from .model import TriadCalibration

__all__ = ["calibrate_accel", "local_gravity", "lower_triangular_equivalent"]

_AX = "xyz"
#: Indices into the 12-parameter vector (K row by row, b) of the lower-triangular K.
_LOWER = np.array([0, 3, 4, 6, 7, 8])


def local_gravity(lat_deg: float, alt: float = 0.0) -> float:
    """WGS-84 normal gravity [m/s^2] at latitude ``lat_deg`` [deg] and height ``alt`` [m]."""
    return float(normal_gravity(np.deg2rad(lat_deg), alt))


def lower_triangular_equivalent(K: ArrayLike) -> NDArray:
    """``L`` of ``K = L Q`` (``Q`` orthogonal, ``L`` lower triangular, positive diagonal):
    the matrix the norm method estimates (module notes)."""
    q, r = np.linalg.qr(np.asarray(K, dtype=float).T)
    L = r.T
    return L * np.sign(np.diagonal(L))[None, :]


# -- input checks -------------------------------------------------------------------
def _as_sigma(sigma: float | ArrayLike | None, n: int) -> NDArray | None:
    if sigma is None:
        return None
    s = np.asarray(sigma, dtype=float)
    try:
        s = np.broadcast_to(s, (n, 3)) if s.ndim < 2 else s.reshape(n, 3)
    except ValueError:
        raise InputError(f"sigma must be a scalar, (3,) or ({n}, 3), got shape "
                         f"{np.shape(sigma)}") from None
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise InputError("sigma must be finite and > 0")
    return np.array(s)


def _check(f_mean: ArrayLike, f_true: ArrayLike | None, gravity: float, min_n: int
           ) -> tuple[NDArray, NDArray | None]:
    u = np.asarray(f_mean, dtype=float)
    if u.ndim != 2 or u.shape[1] != 3:
        raise InputError(f"f_mean must be (n, 3), got shape {u.shape}")
    bad = np.flatnonzero(~np.all(np.isfinite(u), axis=1))
    if bad.size:
        raise InputError(f"f_mean has non-finite values at position(s) {bad.tolist()}")
    if u.shape[0] < min_n:
        raise InputError(f"needs at least {min_n} positions, got {u.shape[0]}")
    if not (np.isfinite(gravity) and gravity > 0):
        raise InputError(f"gravity must be finite and > 0, got {gravity!r}")
    f = None
    if f_true is not None:
        f = np.asarray(f_true, dtype=float)
        if f.shape != u.shape:
            raise InputError(f"f_true must have the shape of f_mean {u.shape}, got {f.shape}")
        bad = np.flatnonzero(~np.all(np.isfinite(f), axis=1))
        if bad.size:
            raise InputError(f"f_true has non-finite values at position(s) {bad.tolist()}")
    return u, f


# -- linear least squares --------------------------------------------------------------
def _lsq(u: NDArray, f: NDArray, sigma: NDArray | None, active: NDArray) -> dict:
    """Per-sensor (weighted) LSQ on the ``active`` positions; statistics for all positions.

    Returns K, b, cov (12, 12), residuals (n, 3), studentized residuals t (n, 3)
    (externally studentized when sigma is estimated), the per-axis sigma_hat and dof.
    """
    n = u.shape[0]
    H = np.c_[f, np.ones(n)]                                    # (n, 4)
    Ha = H[active]
    m, p = Ha.shape
    if np.linalg.matrix_rank(Ha) < 4:
        raise InputError("the positions do not determine K and b: their specific forces "
                         "must span 3-D (e.g. each axis up and down)")
    dof = m - p
    w = np.ones((n, 3)) if sigma is None else 1.0 / sigma ** 2  # weights per axis
    wa = w[active]
    # normal matrices per sensor row j: N_j = H^T W_j H  (3, 4, 4)
    N = np.einsum("ka,kj,kb->jab", Ha, wa, Ha)
    Ninv = np.linalg.inv(N)
    rhs = np.einsum("ka,kj,kj->ja", Ha, wa, u[active])
    theta = np.einsum("jab,jb->ja", Ninv, rhs)                  # (3, 4): [K_j, b_j]
    K, b = theta[:, :3], theta[:, 3]
    r = u - (f @ K.T + b)                                       # all positions
    # leverage of each position for each sensor row: h = w H N^-1 H^T
    hq = np.einsum("ka,jab,kb->kj", H, Ninv, H)
    h = w * hq
    rss = np.sum(wa * r[active] ** 2, axis=0)                   # (3,)
    if sigma is None:
        s2 = rss / dof if dof > 0 else np.full(3, np.nan)
        scale = s2
    else:
        s2 = rss / dof if dof > 0 else np.full(3, np.nan)       # reported only
        scale = np.ones(3)                                      # weights carry sigma
    cov_rows = Ninv * scale[:, None, None]
    cov = np.zeros((12, 12))
    for j in range(3):                                          # 3 independent rows
        idx = [3 * j, 3 * j + 1, 3 * j + 2, 9 + j]
        cov[np.ix_(idx, idx)] = cov_rows[j]
    # studentized residuals: fitted positions have var (1 - h) s^2, excluded ones
    # (prediction) (1 + h) s^2
    one_h = np.where(active[:, None], 1.0 - h, 1.0 + h)
    with np.errstate(divide="ignore", invalid="ignore"):
        if sigma is None:
            # leave-one-out sigma so that the tested position does not inflate it
            loo = np.where(active[:, None],
                           (rss[None, :] - r ** 2 / np.where(one_h > 1e-12, one_h, np.inf))
                           / (dof - 1), s2[None, :]) if dof > 1 else np.full((n, 3), np.nan)
            t = r / np.sqrt(np.clip(loo, 1e-300, None) * one_h)
        else:
            t = r * np.sqrt(w) / np.sqrt(one_h)
    t = np.where(one_h > 1e-12, t, 0.0)                         # leverage 1: not testable
    t = np.nan_to_num(t, nan=0.0)
    return dict(K=K, b=b, cov=cov, residuals=r, t=t, sigma_hat=np.sqrt(s2), dof=dof)


# -- pairs of opposite positions ---------------------------------------------------------
def _pairs(u: NDArray, f: NDArray, gravity: float, var: NDArray, active: NDArray,
           tol: float = 0.05) -> tuple[NDArray, NDArray, NDArray, list[int]]:
    """Closed form of the module notes from the canonical positions among ``active``.

    ``var`` (n, 3): output variance of each position and axis. Returns K, b, cov (12, 12)
    and the indices of the positions used (duplicates of a position are averaged).
    """
    c = f / gravity
    i = np.argmax(np.abs(c), axis=1)
    s = np.sign(c[np.arange(len(c)), i])
    canon = np.linalg.norm(c - s[:, None] * np.eye(3)[i], axis=1) < tol
    mean = np.zeros((3, 2, 3))
    vmean = np.zeros((3, 2, 3))
    missing, used = [], []
    for a in range(3):
        for k, sign in enumerate((1.0, -1.0)):
            sel = active & canon & (i == a) & (s == sign)
            if not sel.any():
                missing.append(f"{'+' if sign > 0 else '-'}{_AX[a]} up")
                continue
            used += np.flatnonzero(sel).tolist()
            mean[a, k] = u[sel].mean(axis=0)
            vmean[a, k] = var[sel].sum(axis=0) / sel.sum() ** 2
    if missing:
        raise InputError("method 'pairs' needs the 6 canonical positions (each axis up and "
                         f"down, within {tol:g} g); missing: {', '.join(missing)}")
    up, dn = mean[:, 0, :], mean[:, 1, :]                       # (axis i, sensor j)
    K = ((up - dn) / (2.0 * gravity)).T                         # K[j, i]
    b = 0.5 * (np.diagonal(up) + np.diagonal(dn))
    vu, vd = vmean[:, 0, :].T, vmean[:, 1, :].T                 # [j, i]
    cov = np.zeros((12, 12))
    kk = np.arange(9)
    cov[kk, kk] = ((vu + vd) / (4.0 * gravity ** 2)).ravel()
    for j in range(3):
        cov[9 + j, 9 + j] = (vu[j, j] + vd[j, j]) / 4.0
        # K_jj and b_j share the two positions with axis j vertical
        cov[3 * j + j, 9 + j] = cov[9 + j, 3 * j + j] = (vu[j, j] - vd[j, j]) / (4.0 * gravity)
    return K, b, cov, sorted(used)


# -- norm (orientation-free) method ------------------------------------------------------
def _unpack(theta: NDArray) -> tuple[NDArray, NDArray]:
    K = np.zeros(9)
    K[_LOWER] = theta[:6]
    return K.reshape(3, 3), theta[6:]


def _norm_fit(u: NDArray, gravity: float, sigma: NDArray | None, active: NDArray,
              theta0: NDArray) -> dict:
    n = u.shape[0]
    # noise of |x| - g is the output noise along the measured direction (K ~ I)
    d = u / np.linalg.norm(u, axis=1, keepdims=True)
    sr = None if sigma is None else np.sqrt(np.sum(d ** 2 * sigma ** 2, axis=1))
    wr = np.ones(n) if sr is None else 1.0 / sr

    def parts(theta: NDArray) -> tuple[NDArray, NDArray]:
        K, b = _unpack(theta)
        x = np.linalg.solve(K, (u - b).T).T                     # K^-1 (u - b)
        nx = np.linalg.norm(x, axis=1)
        v = np.linalg.solve(K.T, (x / nx[:, None]).T).T         # K^-T x/|x|
        # d|x|/dK_ab = -v_a x_b ; d|x|/db = -v
        jk = -(v[:, :, None] * x[:, None, :]).reshape(n, 9)[:, _LOWER]
        J = np.c_[jk, -v]
        return nx - gravity, J

    def fun(theta):
        return (parts(theta)[0] * wr)[active]

    def jac(theta):
        return (parts(theta)[1] * wr[:, None])[active]

    sol = optimize.least_squares(fun, theta0, jac=jac, method="lm", xtol=1e-15,
                                 ftol=1e-15, gtol=1e-15)
    r, J = parts(sol.x)
    Jw = J * wr[:, None]
    Ja = Jw[active]
    m, p = Ja.shape
    sv = np.linalg.svd(Ja, compute_uv=False)
    # an undetermined direction shows as a singular value at the noise level
    if sv[-1] < 1e-6 * sv[0]:
        raise InputError("the positions do not determine the lower-triangular K and b from "
                         "the norm alone (use >= 9 positions not on a quadric other than "
                         "the sphere, e.g. positions('12'))")
    dof = m - p
    Ninv = np.linalg.inv(Ja.T @ Ja)
    rss = float(np.sum((r * wr)[active] ** 2))
    s2 = rss / dof if dof > 0 else np.nan
    scale = s2 if sigma is None else 1.0
    h = np.einsum("ka,ab,kb->k", Jw, Ninv, Jw)
    one_h = np.where(active, 1.0 - h, 1.0 + h)
    rw = r * wr
    with np.errstate(divide="ignore", invalid="ignore"):
        if sigma is None:
            loo = np.where(active, (rss - rw ** 2 / np.where(one_h > 1e-12, one_h, np.inf))
                           / (dof - 1), s2) if dof > 1 else np.full(n, np.nan)
            t = rw / np.sqrt(np.clip(loo, 1e-300, None) * one_h)
        else:
            t = rw / np.sqrt(one_h)
    t = np.nan_to_num(np.where(one_h > 1e-12, t, 0.0), nan=0.0)
    K, b = _unpack(sol.x)
    cov = np.zeros((12, 12))
    idx = np.r_[_LOWER, 9, 10, 11]
    cov[np.ix_(idx, idx)] = Ninv * scale
    return dict(K=K, b=b, cov=cov, residuals=r, t=t, sigma_hat=np.sqrt(s2), dof=dof,
                theta=sol.x, nfev=sol.nfev)


# -- screening --------------------------------------------------------------------------
def _screen(fit: Callable[[NDArray], dict], n: int, min_active: int, threshold: float,
            sigma_known: bool) -> tuple[dict, NDArray, list[int], float]:
    """Backward deletion of the worst position while its statistic exceeds the threshold.

    With an estimated sigma the statistic is Student-t with ``dof - 1`` degrees of
    freedom; the threshold is mapped to the same two-sided tail probability as
    ``threshold`` for a normal variable, so few positions make detection weak (with 6
    positions and unknown sigma virtually nothing can be flagged: give ``sigma``).
    """
    active = np.ones(n, dtype=bool)
    outliers: list[int] = []
    p_tail = stats.norm.sf(threshold)
    while True:
        res = fit(active)
        t = np.max(np.abs(res["t"]).reshape(n, -1), axis=1)
        thr = threshold if sigma_known else (
            float(stats.t.isf(p_tail, res["dof"] - 1)) if res["dof"] > 1 else np.inf)
        ta = np.where(active, t, -np.inf)
        worst = int(np.argmax(ta))
        if ta[worst] <= thr or active.sum() - 1 < min_active:
            res["t_max"] = t
            return res, active, outliers, thr
        active[worst] = False
        outliers.append(worst)


def calibrate_accel(f_mean: ArrayLike, f_true: ArrayLike | None, gravity: float, *,
                    sigma: float | ArrayLike | None = None, method: str = "lsq",
                    outlier_threshold: float = 4.0, raise_on_outlier: bool = False,
                    pair_tolerance: float = 0.05) -> TriadCalibration:
    """Calibrate an accelerometer triad from the mean outputs of static positions.

    Parameters
    ----------
    f_mean
        Mean outputs ``u`` (n, 3) [m/s^2] of each position.
    f_true
        True specific force (n, 3) [m/s^2] in body axes (known attitudes,
        :func:`strapdown.calibration.stand.static_specific_force`), or None for the
        orientation-free norm method (module notes; ``method`` is then ignored).
    gravity
        Local gravity ``g`` [m/s^2] (:func:`local_gravity`).
    sigma
        1-sigma noise of each mean output [m/s^2]: scalar, (3,) per axis or (n, 3). None:
        estimated from the residuals per sensor, ``RSS / (m - p)``.
    method
        ``"lsq"`` (any >= 6 spanning positions) or ``"pairs"`` (the 6 canonical
        positions: each axis up and down within ``pair_tolerance`` g; duplicates are
        averaged, other positions used only for the residual check).
    outlier_threshold
        Studentized-residual limit (normal-equivalent tail) for flagging a position.
    raise_on_outlier
        Raise :class:`~strapdown.errors.InputError` naming the first flagged position
        instead of excluding it.

    Returns
    -------
    TriadCalibration
        ``kind="accel"``, ``covariance`` (12, 12) over the first 12
        :data:`~strapdown.calibration.model.PARAMETER_NAMES` (zero rows/columns for
        the upper triangle fixed by the norm method's convention). ``info``:
        ``method``, ``residuals`` (n, 3) ``u - K f - b`` (norm method: (n,)
        ``|K^-1(u - b)| - g``), ``normalized_residuals`` (n,) per-position max
        studentized residual, ``outliers`` (indices, excluded from the estimate),
        ``threshold``, ``sigma_hat``, ``dof``, ``n_positions``, ``used``.

    References
    ----------
    Thesis 3.5 (eq. 3.42-3.43, pairs of opposite positions); Titterton & Weston,
    *Strapdown Inertial Navigation Technology*, 2nd ed., 8.5; Groves, *Principles of
    GNSS, Inertial, and Multisensor Integrated Navigation Systems*, 2nd ed., 4.4.
    """
    if method not in ("lsq", "pairs"):
        raise InputError(f"method must be 'lsq' or 'pairs', got {method!r}")
    norm = f_true is None
    if norm and method == "pairs":
        raise InputError("method 'pairs' needs f_true (the nominal attitudes); "
                         "with f_true=None the norm method is used: pass method='lsq'")
    u, f = _check(f_mean, f_true, gravity, 9 if norm else 6)
    n = u.shape[0]
    sig = _as_sigma(sigma, n)

    if norm:
        # start: K = diag(mean |u_i| along its axis / g), b = 0 (K ~ I for any real triad)
        theta0 = np.r_[1.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
        res, active, outliers, thr = _screen(
            lambda a: _norm_fit(u, gravity, sig, a, theta0), n, 10, outlier_threshold,
            sig is not None)
        K, b, cov = res["K"], res["b"], res["cov"]
        used = np.flatnonzero(active).tolist()
        name = "norm"
    else:
        res, active, outliers, thr = _screen(lambda a: _lsq(u, f, sig, a), n, 6,
                                             outlier_threshold, sig is not None)
        K, b, cov = res["K"], res["b"], res["cov"]
        used = np.flatnonzero(active).tolist()
        name = "lsq"
        if method == "pairs":
            var = sig ** 2 if sig is not None else np.broadcast_to(
                res["sigma_hat"] ** 2, (n, 3))
            K, b, cov, used = _pairs(u, f, gravity, var, active, pair_tolerance)
            res["residuals"] = u - (f @ K.T + b)
            name = "pairs"
    if outliers and raise_on_outlier:
        k = outliers[0]
        raise InputError(
            f"position {k}: normalized residual {res['t_max'][k]:.1f} exceeds "
            f"{thr:.3g} (wrong attitude entered, or motion during the static interval)")
    info = dict(method=name, residuals=res["residuals"], normalized_residuals=res["t_max"],
                outliers=sorted(outliers), threshold=thr, sigma_hat=res["sigma_hat"],
                dof=res["dof"], n_positions=n, used=used, sigma_given=sig is not None)
    if norm:
        info["convention"] = "K lower triangular (K = L Q of the true matrix)"
    return TriadCalibration("accel", K, b, covariance=cov, info=info)
