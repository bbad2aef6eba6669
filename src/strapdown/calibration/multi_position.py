"""Turntable-free multi-position calibration (Tedaldi et al. 2014; Skog & Haendel 2006).

Model (the same as :mod:`strapdown.calibration.accel` and
:mod:`strapdown.calibration.gyro`)::

    u_a = K_a f + b_a + n,        f = K_a^-1 (u_a - b_a)
    u_g = K_g w + b_g + n,        w = K_g^-1 (u_g - b_g)

Accelerometer, norm method (:func:`calibrate_accel_norm`): for every static pose
``k`` with mean output ``u_k``

.. math::  r_k(\\theta) = |K_a^{-1}(u_k - b_a)| - g = 0 .

Any ``K_a R`` (``R`` a rotation) fits equally, so the gauge is fixed:
``model="triangular"`` makes ``K_a`` lower triangular with a positive diagonal
(``K_a = L Q``; 3 scales + 3 non-orthogonality terms, Tedaldi's ``T K`` up to
inversion; sensor x defines body x, sensors x, y the x-y plane; the convention of
:func:`strapdown.calibration.accel.calibrate_accel`), ``model="full"`` makes it
symmetric (``K_a = S Q``, the polar factor: the 6 identifiable elements of a full
matrix with no preferred sensor axis). 9 unknowns, solved by Levenberg-Marquardt;
``cov = s^2 (J^T J)^-1`` with ``s^2 = RSS/(m - 9)`` or the given ``sigma``.

Gyro between poses (:func:`calibrate_gyro_between_poses`, Tedaldi sec. IV-C): the
bias ``b_g`` is the mean gyro over all static samples (the vertical Earth rate
``Omega sin(lat) f/|f|`` removed when ``lat`` is given), its variance white noise
plus the tremor's share (:func:`_static_mean_variance`). For transition ``k``
(end of static interval ``k`` to the start of ``k+1``) the corrected rate is
integrated to ``dC_k = prod exp([theta_i]x)``, ``theta_i = (w_i + w_{i+1}) dt/2 +
(w_i dt) x (w_{i+1} dt)/12`` (trapezoid with the two-sample coning term, products
by a vectorised pairwise reduction), and

.. math::  r_k(K_g) = P_{k+1} ( dC_k^T \\hat f_k - \\hat f_{k+1} )  \\in R^2

with ``P`` the basis of the plane normal to ``\\hat f_{k+1}``. The pose directions
``\\hat f`` are the calibrated accel means of each interval, every sample first
rotated to the interval's end (``k``) or start (``k+1``) with the integrated gyro
(small-angle rotation vector), which removes hand tremor and the slow ends of the
moves. The gyro axes are those of the calibrated accelerometer.

Outliers: the worst pose (transition) is removed while its studentized residual
(leave-one-out ``s``) exceeds the normal 4-sigma tail, mapped to Student-t / chi^2(2);
every removal is listed with index and reason.

References
----------
D. Tedaldi, A. Pretto, E. Menegatti, "A robust and easy to implement method for IMU
calibration without external equipments", ICRA 2014.
I. Skog, P. Haendel, "Calibration of a MEMS inertial measurement unit", XVII IMEKO
World Congress, 2006.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy import optimize, stats

from .. import rotation as rot
from ..earth import RATE
from ..errors import AlgorithmError, InputError
from .model import PARAMETER_NAMES, TriadCalibration

__all__ = [
    "OUTLIER_THRESHOLD",
    "AccelNormResult",
    "GyroPosesResult",
    "calibrate_accel_norm",
    "calibrate_gyro_between_poses",
]

#: Normal-equivalent studentized residual above which a pose / transition is rejected.
OUTLIER_THRESHOLD = 4.0
_LOWER = np.array([0, 3, 4, 6, 7, 8])
_SYM = np.array([[0, 0], [1, 1], [2, 2], [1, 0], [2, 0], [2, 1]])


def _report(cal: TriadCalibration, used: NDArray) -> pd.DataFrame:
    x = np.r_[cal.matrix.ravel(), cal.bias]
    sd = np.sqrt(np.clip(np.diagonal(cal.covariance), 0, None))
    names = PARAMETER_NAMES[:12]
    return pd.DataFrame(dict(parameter=names, value=x, sigma=sd, estimated=used))


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


@dataclass
class _PosesResult:
    """What both estimators return (see the subclasses)."""

    calibration: TriadCalibration
    residuals: NDArray
    normalized: NDArray
    rejected: list
    used: list
    sigma_hat: float
    dof: int
    model: str

    def _extra(self) -> dict:
        return {}

    def to_dict(self) -> dict:
        """JSON-ready: coefficients, covariance, σ, residuals, rejections."""
        c = self.calibration
        return _jsonable(dict(kind=c.kind, model=self.model, matrix=c.matrix, bias=c.bias,
                              covariance=c.covariance, sigma=c.sigma,
                              residuals=self.residuals, normalized=self.normalized,
                              rejected=[[int(i), r] for i, r in self.rejected],
                              used=self.used, sigma_hat=self.sigma_hat, dof=self.dof,
                              **self._extra()))


@dataclass
class AccelNormResult(_PosesResult):
    """Result of :func:`calibrate_accel_norm`.

    ``calibration`` (:class:`TriadCalibration`, ``kind="accel"``, covariance (12, 12) in
    :data:`PARAMETER_NAMES` order), ``residuals`` (n,) ``|K^-1(u-b)| - g`` of every pose,
    ``normalized`` (n,) studentized residuals, ``rejected`` list of ``(index, reason)``,
    ``used`` indices, ``sigma_hat`` residual RMS [m/s^2], ``dof``, ``model``.
    """

    condition: float = np.nan

    def _extra(self) -> dict:
        return {"condition": self.condition}

    def report(self) -> pd.DataFrame:
        est = np.zeros(12, bool)
        est[_LOWER if self.model == "triangular" else np.arange(9)] = True
        est[9:] = True
        return _report(self.calibration, est)


@dataclass
class GyroPosesResult(_PosesResult):
    """Result of :func:`calibrate_gyro_between_poses`.

    ``calibration`` (``kind="gyro"``, covariance (12, 12)), ``residuals`` (m, 2) [rad]
    per transition, ``normalized`` (m,) ``|r|/s``, ``rejected`` list of
    ``(transition index, reason)`` (transition ``k`` goes from interval ``k`` to
    ``k+1``), ``used``, ``sigma_hat`` [rad], ``dof``, ``model``.
    """

    info: dict = field(default_factory=dict)

    def _extra(self) -> dict:
        return {"info": self.info}

    def report(self) -> pd.DataFrame:
        est = np.ones(12, bool)
        if self.model == "diagonal":
            est[:9] = False
            est[[0, 4, 8]] = True
        return _report(self.calibration, est)


# -- accelerometer norm method ----------------------------------------------------------
def _kmap(model: str) -> NDArray:
    """(9, 6) map from the 6 free parameters to K row by row."""
    M = np.zeros((9, 6))
    if model == "triangular":
        M[_LOWER, np.arange(6)] = 1.0
    else:
        for j, (a, b) in enumerate(_SYM):
            M[3 * a + b, j] = 1.0
            M[3 * b + a, j] = 1.0
    return M


def _norm_parts(theta, u, g, M):
    n = u.shape[0]
    K = (M @ theta[:6]).reshape(3, 3)
    x = np.linalg.solve(K, (u - theta[6:]).T).T
    nx = np.linalg.norm(x, axis=1)
    v = np.linalg.solve(K.T, (x / nx[:, None]).T).T
    jk = -(v[:, :, None] * x[:, None, :]).reshape(n, 9) @ M
    return nx - g, np.c_[jk, -v]


def _norm_fit(u, g, wr, active, M):
    theta0 = np.r_[np.where(M.T @ np.eye(3).ravel() > 0, 1.0, 0.0), np.zeros(3)]
    sol = optimize.least_squares(
        lambda th: (_norm_parts(th, u, g, M)[0] * wr)[active], theta0,
        jac=lambda th: (_norm_parts(th, u, g, M)[1] * wr[:, None])[active],
        method="lm", xtol=1e-14, ftol=1e-14, gtol=1e-14)
    r, J = _norm_parts(sol.x, u, g, M)
    return sol.x, r, J * wr[:, None]


def _check_directions(u: NDArray, what: str) -> float:
    d = u / np.linalg.norm(u, axis=1, keepdims=True)
    ev = np.linalg.eigvalsh(d.T @ d / len(d))
    if ev[0] < 1e-3:
        raise InputError(f"degenerate {what}: the gravity directions are coplanar (smallest "
                         f"eigenvalue of mean(d d^T) {ev[0]:.1e} < 1e-3, e.g. all rotations "
                         f"about one axis); tilt about a second axis")
    return float(ev[0])


def calibrate_accel_norm(f_means: ArrayLike, gravity: float, *,
                         sigma: float | ArrayLike | None = None, model: str = "triangular",
                         outlier_threshold: float = OUTLIER_THRESHOLD) -> AccelNormResult:
    """Accelerometer ``K`` and ``b`` from the norm of static poses (module notes).

    Parameters
    ----------
    f_means
        Mean raw outputs (n, 3) [m/s^2] of the static poses, ``n >= 9`` (``>= 12`` for a
        useful residual sigma and outlier test).
    gravity
        Local gravity [m/s^2].
    sigma
        1-sigma noise of each mean [m/s^2]: scalar, (n,) or (n, 3); None: estimated.
    model
        ``"triangular"`` (lower-triangular ``K``) or ``"full"`` (symmetric ``K``).
    outlier_threshold
        Normal-equivalent limit of the studentized residual.

    Returns
    -------
    AccelNormResult

    Raises
    ------
    InputError
        Bad shapes, fewer than 9 poses, coplanar poses.
    AlgorithmError
        The fit does not determine the 9 parameters (rank-deficient ``J^T J``).
    """
    if model not in ("triangular", "full"):
        raise InputError(f"model must be 'triangular' or 'full', got {model!r}")
    u = np.asarray(f_means, dtype=float)
    if u.ndim != 2 or u.shape[1] != 3 or not np.all(np.isfinite(u)):
        raise InputError(f"f_means must be a finite (n, 3) array, got shape {u.shape}")
    n = u.shape[0]
    if n < 9:
        raise InputError(f"the norm method has 9 unknowns (3 scales, 3 misalignments, 3 "
                         f"biases) and needs >= 9 poses (>= 12 recommended), got {n}")
    if not (np.isfinite(gravity) and gravity > 0):
        raise InputError(f"gravity must be finite and > 0, got {gravity!r}")
    _check_directions(u, "pose set")
    d = u / np.linalg.norm(u, axis=1, keepdims=True)
    if sigma is None:
        wr = np.ones(n)
    else:
        s = np.asarray(sigma, dtype=float)
        if s.shape == (n,):
            s = s[:, None] * np.ones((1, 3))
        try:
            s = np.broadcast_to(s, (n, 3))
        except ValueError:
            raise InputError(f"sigma must be a scalar, (3,), ({n},) or ({n}, 3), got "
                             f"shape {s.shape}") from None
        if np.any(~np.isfinite(s)) or np.any(s <= 0):
            raise InputError("sigma must be finite and > 0")
        wr = 1.0 / np.sqrt(np.sum(d ** 2 * s ** 2, axis=1))
    M = _kmap(model)
    active = np.ones(n, bool)
    rejected = []
    p = 9
    p_tail = stats.norm.sf(outlier_threshold)
    while True:
        theta, r, Jw = _norm_fit(u, gravity, wr, active, M)
        Ja = Jw[active]
        sv = np.linalg.svd(Ja, compute_uv=False)
        cond = float(sv[0] / sv[-1]) if sv[-1] > 0 else np.inf
        if cond > 1e6:
            raise AlgorithmError(f"the poses do not determine the 9 accel parameters from the "
                                 f"norm (condition of J {cond:.1e}): the gravity directions "
                                 f"lie on a quadric; use more varied poses")
        Ninv = np.linalg.inv(Ja.T @ Ja)
        m = int(active.sum())
        dof = m - p
        rw = r * wr
        rss = float(np.sum(rw[active] ** 2))
        s2 = rss / dof if dof > 0 else np.nan
        h = np.einsum("ka,ab,kb->k", Jw, Ninv, Jw)
        one_h = np.where(active, 1 - h, 1 + h)
        with np.errstate(divide="ignore", invalid="ignore"):
            if sigma is None:
                loo = np.where(active, (rss - rw ** 2 / one_h) / (dof - 1), s2)
                tst = rw / np.sqrt(np.clip(loo, 1e-300, None) * one_h)
                thr = float(stats.t.isf(p_tail, dof - 1)) if dof > 1 else np.inf
            else:
                tst = rw / np.sqrt(one_h)
                thr = outlier_threshold
        tst = np.nan_to_num(tst)
        ta = np.where(active, np.abs(tst), -np.inf)
        worst = int(np.argmax(ta))
        if ta[worst] <= thr or m - 1 < p + 3:
            break
        active[worst] = False
        rejected.append((worst, f"norm residual {r[worst]:+.3g} m/s^2, studentized "
                                f"{tst[worst]:+.1f} exceeds {thr:.2f}"))
    scale = s2 if sigma is None else 1.0
    T = np.zeros((12, 9))
    T[:9, :6] = M
    T[9:, 6:] = np.eye(3)
    cov = T @ (Ninv * scale) @ T.T
    K = (M @ theta[:6]).reshape(3, 3)
    info = dict(method="norm-multi-position", model=model, rejected=rejected,
                convention=("K lower triangular (K = L Q)" if model == "triangular"
                            else "K symmetric (K = S Q, polar factor)"))
    cal = TriadCalibration("accel", K, theta[6:], covariance=cov, info=info)
    return AccelNormResult(cal, r, tst, rejected, np.flatnonzero(active).tolist(),
                           float(np.sqrt(s2)), dof, model, cond)


# -- gyro between poses ---------------------------------------------------------------------
def _qprod(q):
    """Ordered product along axis 1 of (m, L, 4) by pairwise reduction."""
    while q.shape[1] > 1:
        if q.shape[1] % 2:
            pad = np.zeros((q.shape[0], 1, 4))
            pad[..., 0] = 1.0
            q = np.concatenate([q, pad], axis=1)
        q = rot.quat_mult(q[:, 0::2], q[:, 1::2])
    return q[:, 0]


def _increments(w, dt):
    """Rotation vectors between consecutive samples (module notes)."""
    a, b = w[:-1] * dt[:, None], w[1:] * dt[:, None]
    return 0.5 * (a + b) + np.cross(a, b) / 12.0


def _basis(d):
    a = np.eye(3)[np.argmin(np.abs(d), axis=1)]
    e1 = np.cross(d, a)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return np.stack([e1, np.cross(d, e1)], axis=1)           # (m, 2, 3)


def _static_mean_variance(u: NDArray, ivs: list[tuple[int, int]], dt: float) -> NDArray:
    r"""Variance of the mean rate over all static samples: white noise plus hand tremor.

    .. math:: \sigma_b^2 = \frac{\sigma_n^2}{N} + \frac{2}{T^2} \sum_k
              \operatorname{var}(\theta_k)

    The white noise ``sigma_n^2`` from the fourth differences of the rates within the
    intervals (``var(Δ^4 u) = C(8,4) sigma_n^2`` for white noise; a tremor at 3-12 Hz
    sampled at 100 Hz is suppressed by ``(2 sin(pi f / f_s))^8 <= 0.02``;
    Hall, Kay & Titterington, Biometrika 77, 1990, difference-based variance
    estimation). The tremor leaves in the mean only the change of the wobble angle
    over each interval, ``Δθ_k / T``: ``θ_k`` is the integral of the detrended rate
    within interval ``k`` and ``2 var(θ_k)`` the variance of its end-to-end change;
    ``N`` samples and ``T`` seconds in all intervals. (The spread of the interval means
    counts the tremor's high-frequency rate instead and overstates the σ ~1.3x on
    hand-held poses; the noise term alone understates it ~1.2x.)
    """
    n = sum(b - a for a, b in ivs)
    d4 = np.concatenate([np.diff(u[a:b], n=4, axis=0) for a, b in ivs])
    var_n = (d4 ** 2).mean(axis=0) / 70.0                      # C(8, 4) = 70
    var_theta = np.zeros(3)
    for a, b in ivs:
        theta = np.cumsum(u[a:b] - u[a:b].mean(axis=0), axis=0) * dt
        var_theta += 2.0 * theta.var(axis=0)
    return var_n / n + var_theta / (n * dt) ** 2


def calibrate_gyro_between_poses(t: ArrayLike, gyro: ArrayLike, accel_calibrated: ArrayLike,
                                 intervals, *, earth_rate: float | None = None,
                                 lat: float | None = None, model: str = "full",
                                 outlier_threshold: float = OUTLIER_THRESHOLD
                                 ) -> GyroPosesResult:
    """Gyro ``K`` and ``b`` from the rotations between static poses (module notes).

    Parameters
    ----------
    t
        Sample times (n,) [s].
    gyro
        Raw gyro output (n, 3) [rad/s].
    accel_calibrated
        Calibrated specific force (n, 3) [m/s^2] (``calibration.correct(accel)``).
    intervals
        Static intervals ``(t0, t1, i0, i1)`` in time order
        (:attr:`~.static_detect.StaticDetection.intervals`), at least 6 for ``"full"``.
    earth_rate
        Earth rate [rad/s] (default :data:`strapdown.earth.RATE` when ``lat`` is given).
    lat
        Latitude [rad]: removes the vertical Earth rate from the bias. The horizontal part
        (heading unknown) stays; its size ``Omega cos(lat)/sqrt(3)`` per axis is added to
        the bias variance.
    model
        ``"full"`` (9 elements of ``K``) or ``"diagonal"`` (3 scale factors).

    Returns
    -------
    GyroPosesResult
    """
    if model not in ("full", "diagonal"):
        raise InputError(f"model must be 'full' or 'diagonal', got {model!r}")
    t = np.asarray(t, dtype=float)
    u = np.asarray(gyro, dtype=float)
    f = np.asarray(accel_calibrated, dtype=float)
    if u.shape != (t.size, 3) or f.shape != (t.size, 3):
        raise InputError(f"gyro and accel_calibrated must be ({t.size}, 3), got {u.shape}, "
                         f"{f.shape}")
    ivs = sorted((int(a[2]), int(a[3])) for a in intervals)
    p = 9 if model == "full" else 3
    if len(ivs) - 1 < (p + 2) // 2 + 1:
        raise InputError(f"model {model!r} has {p} unknowns: needs >= {(p + 2) // 2 + 2} "
                         f"static intervals ({2} equations per transition), got {len(ivs)}")
    dt = np.diff(t)
    stat = np.concatenate([np.arange(a, b) for a, b in ivs])
    # bias from all static samples (vertical Earth rate removed)
    corr = np.zeros((stat.size, 3))
    om = None
    if lat is not None:
        om = RATE if earth_rate is None else float(earth_rate)
        fs = f[stat]
        corr = om * np.sin(lat) * fs / np.linalg.norm(fs, axis=1, keepdims=True)
    bias = (u[stat] - corr).mean(axis=0)
    var_b = _static_mean_variance(u, ivs, float(np.median(dt)))
    if om is not None:
        var_b = var_b + (om * np.cos(lat)) ** 2 / 3
    # transitions: from the end of interval k to the start of k+1
    seg = [(ivs[k][1] - 1, ivs[k + 1][0]) for k in range(len(ivs) - 1)]
    L = max(b - a for a, b in seg)
    m_tr = len(seg)
    idx = np.zeros((m_tr, L), int)
    valid = np.zeros((m_tr, L), bool)
    for k, (a, b) in enumerate(seg):
        idx[k, :b - a] = np.arange(a, b)
        valid[k, :b - a] = True
    d_to = np.array([f[a:b].mean(0) / np.linalg.norm(f[a:b].mean(0)) for a, b in ivs[1:]])
    P = _basis(d_to)

    def kmat(x):
        return x.reshape(3, 3) if model == "full" else np.diag(x)

    lo = np.concatenate([np.full(b - a, a) for a, b in ivs])      # per static sample
    hi = np.concatenate([np.full(b - a, b - 1) for a, b in ivs])
    starts = np.cumsum(np.r_[0, [b - a for a, b in ivs[:-1]]])
    f_st = f[stat]

    def group_dir(x):
        m = np.add.reduceat(x, starts, axis=0)
        return m / np.linalg.norm(m, axis=1, keepdims=True)

    def resid(x):
        w = np.linalg.solve(kmat(x), (u - bias).T).T
        th = _increments(w, dt)                                # (n-1, 3)
        c = np.cumsum(np.r_[np.zeros((1, 3)), th], axis=0)     # rotation from sample 0
        # static samples rotated to their interval's end (C^T f) or start (C f)
        to_end = np.einsum("nji,nj->ni", rot.mat_from_rotvec(c[hi] - c[stat]), f_st)
        to_start = np.einsum("nij,nj->ni", rot.mat_from_rotvec(c[stat] - c[lo]), f_st)
        d_a, d_b = group_dir(to_end)[:-1], group_dir(to_start)[1:]
        q = rot.quat_from_rotvec(th[idx]) * valid[..., None] + np.array([1.0, 0, 0, 0]) * ~valid[..., None]
        C = rot.mat_from_quat(_qprod(q))
        pred = np.einsum("mji,mj->mi", C, d_a)
        return np.einsum("mai,mi->ma", P, pred - d_b)

    x0 = np.eye(3).ravel() if model == "full" else np.ones(3)
    active = np.ones(m_tr, bool)
    rejected = []
    p_tail = stats.norm.sf(outlier_threshold)
    while True:
        sol = optimize.least_squares(lambda x: resid(x)[active].ravel(), x0,
                                     method="lm", x_scale=1.0, xtol=1e-12, ftol=1e-12)
        x = sol.x
        r = resid(x)
        J = np.empty((2 * m_tr, p))
        hstep = 1e-6
        for j in range(p):
            e = np.zeros(p)
            e[j] = hstep
            J[:, j] = (resid(x + e) - resid(x - e)).ravel() / (2 * hstep)
        Ja = J.reshape(m_tr, 2, p)[active].reshape(-1, p)
        sv = np.linalg.svd(Ja, compute_uv=False)
        if sv[-1] < 1e-8 * sv[0]:
            raise AlgorithmError(f"the transitions do not determine the {p} gyro parameters "
                                 f"(condition {sv[0] / max(sv[-1], 1e-300):.1e}): rotate "
                                 f"about more than one axis")
        Ninv = np.linalg.inv(Ja.T @ Ja)
        dof = 2 * int(active.sum()) - p
        rss = float(np.sum(r[active] ** 2))
        s2 = rss / dof if dof > 0 else np.nan
        e2 = np.sum(r ** 2, axis=1)
        loo = np.where(active, (rss - e2) / max(dof - 2, 1), s2)
        chi = e2 / np.clip(loo, 1e-300, None)
        thr = float(stats.chi2.isf(p_tail, 2))
        ca = np.where(active, chi, -np.inf)
        worst = int(np.argmax(ca))
        if ca[worst] <= thr or int(active.sum()) - 1 < (p + 1) // 2 + 2:
            break
        active[worst] = False
        rejected.append((worst, f"direction residual {np.rad2deg(np.sqrt(e2[worst])):.3g} deg, "
                                f"|r|^2/s^2 {chi[worst]:.1f} exceeds chi2(2) {thr:.1f}"))
        x0 = x
    cov = np.zeros((12, 12))
    kidx = np.arange(9) if model == "full" else np.array([0, 4, 8])
    cov[np.ix_(kidx, kidx)] = Ninv * s2
    cov[9:, 9:] = np.diag(var_b)
    info = dict(method="gyro-between-poses", model=model, rejected=rejected,
                frame="axes of the calibrated accelerometer",
                earth_rate_removed=om is not None)
    cal = TriadCalibration("gyro", kmat(x), bias, covariance=cov, info=info)
    return GyroPosesResult(cal, r, np.sqrt(e2 / s2), rejected,
                           np.flatnonzero(active).tolist(), float(np.sqrt(s2)), dof, model,
                           dict(n_transitions=m_tr, nfev=int(sol.nfev)))
