r"""Calibration of a used SINS against a more accurate reference SINS on the same vehicle.

Thesis 3.5 and conclusions: the used (less accurate) SINS and a reference SINS are
rigidly mounted at different points and in different orientations on one moving
vehicle; comparing their information gives *algebraic equations* for the
coefficients of the used sensors' error models, and the calibration error when the
reference is not ideal follows from the same equations (Titterton & Weston 2nd ed.,
ch. 8.9 / 15 (in-flight and transfer calibration); Groves 2nd ed., ch. 15.1).

Equations
---------
With the reference's angular rate ``w = w_ib_r`` and specific force ``f_r`` at its
point (reference axes), the lever arm ``l`` of the used unit (reference axes) and the
mounting ``C_ur`` (projects reference-axis vectors onto the used axes), the rigid-body
relations give the ideal inputs of the used triads::

    w_u = C_ur w,     f_u = C_ur (f_r + w' x l + w x (w x l))

(gravitation difference over ``|l|`` neglected, ~3e-6 m/s^2 per metre). The used
outputs follow the calibration model of :mod:`strapdown.calibration.model`::

    u_g = K_g w_u + b_g + G f_u,      u_a = K_a f_u + b_a.

Averaged over windows ``k`` of length ``T`` (to beat the sensor noise; the average of a
linear model is the model of the averages)::

    ubar_g,k = A_g wbar_k + b_g + G' y_k                              (1)
    ubar_a,k = A_a (fbar_k + L_k l) + b_a                             (2)
    A_g = K_g C_ur,  A_a = K_a C_ur,  G' = G C_ur,  y_k = fbar_k + L_k l
    L_k = [wdotbar_k x] + mean_k([w x]^2),  [w x]^2 = w w^T - |w|^2 I

``wdotbar_k = (w(t_end) - w(t_start)) / T`` is exact for the mean angular
acceleration; the boundary rates are taken from the two adjacent increments. (1) is
linear; (2) is bilinear in ``(A_a, l)`` when the lever arm is unknown and is solved by
Gauss-Newton from the linear solution at the initial lever arm. Each axis residual is
weighted by its own variance (estimated from the residuals), and the covariance of the
parameters is ``(J^T W J)^-1`` (Gauss-Markov), propagated to the reported quantities
by the (finite-difference) Jacobian of the map below.

Mounting versus sensitivity matrix
----------------------------------
From the outputs alone only the products ``A = K C_ur`` are observable: a constant
rotation of the mounting is indistinguishable from a rotation in ``K``. Two ways to fix
the split are offered:

* ``mounting`` given (mechanical survey, previous transfer alignment): ``K = A C_ur^T``;
* ``mounting=None``: the used unit's axes are *defined* by its gyro triad through the
  polar decomposition ``A_g = (U S U^T)(U V^T)`` (SVD ``A_g = U S V^T``):
  ``C_ur = U V^T`` is the orthogonal part and ``K_g = U S U^T`` is symmetric. The
  antisymmetric (rotation) part of the true gyro misalignment then appears in the
  mounting, not in ``K_g``; the accelerometers' misalignment *relative to the gyros*
  (``K_a = A_a C_ur^T``) remains fully determined. Navigation with the corrected outputs
  and this mounting is unaffected by the choice.

Observability
-------------
All 12 (+9) coefficients of a triad need the regressors ``[x_k, 1]`` to be linearly
independent over the windows: rotation about every axis for the gyros (turns, roll and
pitch manoeuvres), and varied specific force directions for the accelerometers (pitch
and roll attitudes tilt gravity; accelerations and turns add horizontal force); the
lever arm needs angular rate and acceleration. A numerically rank-deficient design, or a
reported σ of a matrix entry above ``max_matrix_sigma`` (e.g. rotation about one axis
only from the Earth rate) raises :class:`ObservabilityError` naming the parameters.

Non-ideal reference
-------------------
If the reference measures ``w~ = (I + S_g) w + b_g + n_g`` and
``f~ = (I + S_a) f + b_a + n_a``, the window data change by ``dwbar = S_g wbar + b_g``,
``dfbar = S_a fbar + b_a`` and (first order) ``dL_k = [(S_g wdotbar) x] +
mean([w x][dw x] + [dw x][w x])``, so the model predictions change by
``dh = dh/d(reference) . d(reference)`` and the estimates by the LS sensitivity

    dp = -(J^T W J)^-1 J^T W dh,       dq = (dq/dp) dp,

(to first order, the estimate absorbs the reference error: e.g. ``dA_g = -A_g S_g``,
``db_g = -A_g b_g``). White reference noise of root-PSD ``N`` adds
``cov(dh_k) = A A^T N^2 / T`` per window; its effect through ``L_k`` (multiplied by
``|l| / T``) is neglected. :func:`reference_error_propagation` reports both.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotation as rot
from .model import ImuCalibration, TriadCalibration

__all__ = ["ObservabilityError", "WindowData", "window_averages", "ReferenceCalibration",
           "calibrate_against_reference", "ReferenceErrors", "ReferencePropagation",
           "reference_error_propagation", "ERROR_NAMES"]

_AX = "xyz"
_MAT = [f"K_{a}{b}" for a in _AX for b in _AX]
_G = [f"G_{a}{b}" for a in _AX for b in _AX]


class ObservabilityError(ValueError):
    """The manoeuvre does not determine some parameters (named in :attr:`parameters`)."""

    def __init__(self, message: str, parameters: list[str]) -> None:
        super().__init__(message)
        self.parameters = parameters


@dataclass
class WindowData:
    """Window averages of the reference and the used unit (module notes).

    ``t0, t1`` (N,) window limits [s]; ``w`` (N, 3) mean reference rate [rad/s];
    ``f`` (N, 3) mean reference specific force [m/s^2]; ``wdot`` (N, 3) mean angular
    acceleration [rad/s^2]; ``ww`` (N, 3, 3) mean of ``w w^T``; ``u_gyro, u_accel``
    (N, 3) mean used outputs [rad/s, m/s^2].
    """

    t0: NDArray
    t1: NDArray
    w: NDArray
    f: NDArray
    wdot: NDArray
    ww: NDArray
    u_gyro: NDArray
    u_accel: NDArray

    @property
    def duration(self) -> NDArray:
        return self.t1 - self.t0

    @property
    def lever(self) -> NDArray:
        """``L_k`` (N, 3, 3): ``f_u = C_ur (f + L_k l)``."""
        tr = np.trace(self.ww, axis1=1, axis2=2)
        return rot.skew(self.wdot) + self.ww - tr[:, None, None] * np.eye(3)


def window_averages(t: ArrayLike, ref_dtheta: ArrayLike, ref_dv: ArrayLike,
                    used_dtheta: ArrayLike, used_dv: ArrayLike, window: float = 1.0
                    ) -> WindowData:
    """Average the increments of both units over windows of about ``window`` seconds.

    Parameters
    ----------
    t
        Common sample times (n,) [s] (both units synchronized, increments over
        ``(t_{k-1}, t_k]``, row 0 unused; strapdown increment convention).
    ref_dtheta, ref_dv
        Reference increments (n, 3) [rad, m/s].
    used_dtheta, used_dv
        Used-unit increments (n, 3).
    window
        Window length [s]; whole samples, the first and last sample are dropped so that
        boundary rates exist (they come from the two adjacent increments).

    Returns
    -------
    WindowData
    """
    t = np.asarray(t, float)
    n = t.size
    arrs = [np.asarray(a, float).reshape(n, 3) for a in (ref_dtheta, ref_dv, used_dtheta,
                                                         used_dv)]
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError("t must increase strictly")
    m = max(1, int(round(window / np.median(dt))))
    nw = (n - 2) // m
    if nw < 4:
        raise ValueError("record too short for the window length")
    # boundary sample indices j_k = 1 + k m; increments of window k are j_k+1 .. j_{k+1}
    jb = 1 + m * np.arange(nw + 1)
    starts = jb[:-1] + 1
    T = t[jb[1:]] - t[jb[:-1]]
    sums = [np.add.reduceat(a[1:jb[-1] + 1], starts - 1, axis=0) for a in arrs]
    wi = arrs[0][1:] / dt[:, None]                      # rate over each interval
    ww = np.add.reduceat((wi[:, :, None] * wi[:, None, :] * dt[:, None, None])[:jb[-1]],
                         starts - 1, axis=0) / T[:, None, None]
    # rate at a sample time from the two adjacent increments (error O(dt^2 w''))
    wb = (arrs[0][jb] + arrs[0][jb + 1]) / (t[jb + 1] - t[jb - 1])[:, None]
    wdot = (wb[1:] - wb[:-1]) / T[:, None]
    return WindowData(t[jb[:-1]], t[jb[1:]], sums[0] / T[:, None], sums[1] / T[:, None],
                      wdot, ww, sums[2] / T[:, None], sums[3] / T[:, None])


# -- least squares of one triad --------------------------------------------------------
@dataclass
class _Fit:
    """One triad's fit: parameters ``p = [A(9), b(3), (G'(9)), (l(3))]``."""

    p: NDArray
    cov: NDArray
    names: list[str]
    sens: NDArray            # (P, 3N) whitened LS sensitivity (J^T W J)^-1 J^T W
    s: NDArray               # per-axis residual σ
    rms: NDArray
    has_g: bool
    has_l: bool


def _unpack(p: NDArray, has_g: bool, has_l: bool) -> tuple[NDArray, NDArray, NDArray | None,
                                                           NDArray | None]:
    A, b = p[:9].reshape(3, 3), p[9:12]
    off = 12
    G = None
    if has_g:
        G, off = p[off:off + 9].reshape(3, 3), off + 9
    lv = p[off:off + 3] if has_l else None
    return A, b, G, lv


def _model(p, X0, L, Y, has_g, has_l, l_fixed):
    A, b, G, lv = _unpack(p, has_g, has_l)
    lv = l_fixed if lv is None else lv
    X = X0 if L is None else X0 + L @ lv
    h = X @ A.T + b
    if has_g:
        h = h + Y @ G.T
    N = len(X0)
    J = np.zeros((N, 3, p.size))
    for i in range(3):                                  # 3 axes, not per sample
        J[:, i, 3 * i:3 * i + 3] = X
        J[:, i, 9 + i] = 1.0
        if has_g:
            J[:, i, 12 + 3 * i:15 + 3 * i] = Y
    if has_l:
        J[:, :, -3:] = np.einsum("ij,kjm->kim", A, L)
    return h, J


def _fit(u: NDArray, X0: NDArray, L: NDArray | None, Y: NDArray | None, prefix: str,
         l0: NDArray, has_l: bool, rcond: float, iterations: int = 20) -> _Fit:
    has_g = Y is not None
    names = [f"{prefix}.A_{a}{b}" for a in _AX for b in _AX] + [f"{prefix}.b_{a}" for a in _AX]
    if has_g:
        names += [f"{prefix}.G_{a}{b}" for a in _AX for b in _AX]
    if has_l:
        names += [f"lever_arm.{a}" for a in _AX]
    P = len(names)
    p = np.zeros(P)
    p[:9] = np.eye(3).ravel()
    if has_l:
        p[-3:] = l0
    s = np.ones(3)
    N = len(u)
    for it in range(iterations):
        h, J = _model(p, X0, L, Y, has_g, has_l, l0)
        r = u - h
        if it > 0:                 # per-axis noise level from the residuals (dof-corrected)
            s = np.sqrt(np.sum(r ** 2, axis=0) * 3.0 / max(3 * N - P, 1))
            s = np.where(s > 0, s, 1.0)
        Jw = (J / s[None, :, None]).reshape(3 * N, P)
        rw = (r / s).ravel()
        step = np.linalg.lstsq(Jw, rw, rcond=None)[0]
        p = p + step
        if it > 1 and np.all(np.abs(step) <= 1e-12 * np.maximum(np.abs(p), 1e-3)):
            break
    h, J = _model(p, X0, L, Y, has_g, has_l, l0)
    r = u - h
    s = np.sqrt(np.sum(r ** 2, axis=0) * 3.0 / max(3 * N - P, 1))
    s = np.where(s > 0, s, np.finfo(float).tiny)
    Jw = (J / s[None, :, None]).reshape(3 * N, P)
    # rank test on the column-equilibrated design (scale-free), naming null-space members
    c = np.linalg.norm(Jw, axis=0)
    c = np.where(c > 0, c, 1.0)
    _, sv, vt = np.linalg.svd(Jw / c, full_matrices=False)
    bad = sv < rcond * sv[0]
    if bad.any():
        idx = sorted({int(j) for v in vt[bad] for j in np.flatnonzero(np.abs(v) > 0.2)})
        lst = [names[j] for j in idx]
        raise ObservabilityError(
            f"the manoeuvre does not determine {', '.join(lst)} (rank deficient by "
            f"{int(bad.sum())}; needs rotation about all axes and varied specific force)", lst)
    vs = vt.T / sv
    cov = (vs @ vs.T) / np.outer(c, c)
    sens = cov @ Jw.T                                  # maps whitened dh to dp
    return _Fit(p, cov, names, sens, s, np.sqrt(np.mean(r ** 2, axis=0)), has_g, has_l)


# -- result -----------------------------------------------------------------------------
@dataclass
class ReferenceCalibration:
    """Result of :func:`calibrate_against_reference`.

    Attributes
    ----------
    calibration
        :class:`ImuCalibration` of the used unit (gyro, accel; covariances in
        :data:`~strapdown.calibration.model.PARAMETER_NAMES` order).
    mounting
        Roll, pitch, yaw [rad] of the used axes relative to the reference axes
        (``C_ru = mat_from_rph(*mounting)``, the convention of
        :func:`strapdown.alignment.offset_imu.offset_imu_increments`).
    mat_ur
        ``C_ur = C_ru^T``.
    lever_arm
        Used-unit position in reference axes [m].
    names, estimate, covariance
        The reported vector ``q`` (``gyro.K_xx .. gyro.b_z [.. gyro.G_zz], accel.K_xx ..
        accel.b_z, mounting.roll/pitch/yaw, lever_arm.x/y/z``) and its covariance.
    windows
        The :class:`WindowData` used.
    info
        Residual RMS per triad and axis, window count, how the mounting was fixed.
    """

    calibration: ImuCalibration
    mounting: NDArray
    mat_ur: NDArray
    lever_arm: NDArray
    names: list[str]
    estimate: NDArray
    covariance: NDArray
    windows: WindowData
    info: dict = field(default_factory=dict)
    _fits: tuple = field(default=(), repr=False)
    _mount_known: NDArray | None = field(default=None, repr=False)

    @property
    def sigma(self) -> dict[str, float]:
        """1σ of every reported quantity."""
        sd = np.sqrt(np.clip(np.diagonal(self.covariance), 0, None))
        return dict(zip(self.names, sd.tolist()))


def _report(pg: NDArray, pa: NDArray, fg: _Fit, fa: _Fit, mount: NDArray | None,
            l_fixed: NDArray) -> NDArray:
    """Map the fit parameters to ``q`` (module notes: mounting split)."""
    Ag, bg, Gp, _ = _unpack(pg, fg.has_g, False)
    Aa, ba, _, lv = _unpack(pa, False, fa.has_l)
    if mount is None:
        U, _, Vt = np.linalg.svd(Ag)
        C = U @ Vt                                      # orthogonal polar factor of A_g
    else:
        C = rot.mat_from_rph(*mount).T
    q = [(Ag @ C.T).ravel(), bg]
    if Gp is not None:
        q.append((Gp @ C.T).ravel())
    q += [(Aa @ C.T).ravel(), ba, np.array(rot.rph_from_mat(C.T), float),
          l_fixed if lv is None else lv]
    return np.concatenate(q)


def _report_jacobian(fg: _Fit, fa: _Fit, mount, l_fixed) -> NDArray:
    p = np.r_[fg.p, fa.p]
    ng = fg.p.size
    q0 = _report(fg.p, fa.p, fg, fa, mount, l_fixed)
    J = np.empty((q0.size, p.size))
    for j in range(p.size):                  # <= 36 parameters: cheap central differences
        h = 1e-6 * max(abs(p[j]), 1e-2)
        pp, pm = p.copy(), p.copy()
        pp[j] += h
        pm[j] -= h
        J[:, j] = (_report(pp[:ng], pp[ng:], fg, fa, mount, l_fixed)
                   - _report(pm[:ng], pm[ng:], fg, fa, mount, l_fixed)) / (2 * h)
    return J


def _q_names(has_g: bool) -> list[str]:
    n = [f"gyro.{x}" for x in _MAT] + [f"gyro.b_{a}" for a in _AX]
    if has_g:
        n += [f"gyro.{x}" for x in _G]
    return (n + [f"accel.{x}" for x in _MAT] + [f"accel.b_{a}" for a in _AX]
            + ["mounting.roll", "mounting.pitch", "mounting.yaw"]
            + [f"lever_arm.{a}" for a in _AX])


def calibrate_against_reference(t: ArrayLike, ref_dtheta: ArrayLike, ref_dv: ArrayLike,
                                used_dtheta: ArrayLike, used_dv: ArrayLike, *,
                                window: float = 1.0, lever_arm: ArrayLike | None = None,
                                lever_arm_guess: ArrayLike = (0.0, 0.0, 0.0),
                                mounting: ArrayLike | None = None,
                                g_sensitivity: bool = False, max_matrix_sigma: float = 1e-2,
                                rcond: float = 1e-9) -> ReferenceCalibration:
    r"""Estimate the used unit's ``K_g, b_g, (G), K_a, b_a``, mounting and lever arm.

    Solves (1) and (2) of the module notes by (weighted, Gauss-Newton) least squares
    over window averages (thesis 3.5 and conclusions; Titterton & Weston ch. 15;
    Groves ch. 15.1).

    Parameters
    ----------
    t, ref_dtheta, ref_dv, used_dtheta, used_dv
        Synchronized increments of the reference and the used unit
        (:func:`window_averages`); the reference's may be corrected by its own
        calibration beforehand.
    window
        Averaging window [s].
    lever_arm
        Known lever arm [m] (reference axes), or None to estimate it (Gauss-Newton from
        ``lever_arm_guess``).
    mounting
        Known roll, pitch, yaw [rad] of the used axes relative to the reference, or None:
        the used axes are then defined by the gyro triad (polar decomposition, module
        notes) and ``K_g`` is symmetric.
    g_sensitivity
        Also estimate the gyro g-sensitivity ``G``.
    max_matrix_sigma
        Largest acceptable 1σ of a ``K`` entry; above it the entry is reported as
        unobservable.
    rcond
        Relative singular-value threshold of the rank test.

    Returns
    -------
    ReferenceCalibration

    Raises
    ------
    ObservabilityError
        Rank-deficient design or σ above ``max_matrix_sigma``; names the parameters.
    """
    wd = window_averages(t, ref_dtheta, ref_dv, used_dtheta, used_dv, window)
    has_l = lever_arm is None
    l_fixed = np.asarray(lever_arm_guess if has_l else lever_arm, float).reshape(3)
    L = wd.lever
    fa = _fit(wd.u_accel, wd.f, L, None, "accel", l_fixed, has_l, rcond)
    l_hat = fa.p[-3:] if has_l else l_fixed
    Y = wd.f + L @ l_hat if g_sensitivity else None
    fg = _fit(wd.u_gyro, wd.w, None, Y, "gyro", l_fixed, False, rcond)
    mount = None if mounting is None else np.asarray(mounting, float).reshape(3)
    q = _report(fg.p, fa.p, fg, fa, mount, l_fixed)
    Jq = _report_jacobian(fg, fa, mount, l_fixed)
    ng = fg.p.size
    cp = np.zeros((Jq.shape[1],) * 2)
    cp[:ng, :ng], cp[ng:, ng:] = fg.cov, fa.cov   # independent triad fits (G' <- l_hat ignored)
    cq = Jq @ cp @ Jq.T
    names = _q_names(g_sensitivity)
    sd = np.sqrt(np.clip(np.diagonal(cq), 0, None))
    bad = [nm for nm, v in zip(names, sd) if ".K_" in nm and v > max_matrix_sigma]
    if bad:
        raise ObservabilityError(
            f"the manoeuvre does not determine {', '.join(bad)} (1σ above "
            f"{max_matrix_sigma:g}; needs rotation about all axes and varied specific "
            "force)", bad)
    ig = list(range(12 + (9 if g_sensitivity else 0)))
    ia = [names.index(f"accel.{x}") for x in _MAT] + [names.index(f"accel.b_{a}") for a in _AX]
    ngq = len(ig)
    gyro = TriadCalibration("gyro", q[:9].reshape(3, 3), q[9:12],
                            q[12:21].reshape(3, 3) if g_sensitivity else None,
                            cq[np.ix_(ig, ig)], {"method": "reference SINS"})
    accel = TriadCalibration("accel", q[ngq:ngq + 9].reshape(3, 3), q[ngq + 9:ngq + 12],
                             None, cq[np.ix_(ia, ia)], {"method": "reference SINS"})
    m = q[ngq + 12:ngq + 15]
    info = {"windows": len(wd.t0), "window": float(np.mean(wd.duration)),
            "residual_rms_gyro": fg.rms.tolist(), "residual_rms_accel": fa.rms.tolist(),
            "mounting": "given" if mount is not None else "polar part of A_g (K_g symmetric)",
            "lever_arm": "estimated" if has_l else "given"}
    return ReferenceCalibration(ImuCalibration(gyro, accel, {"source": "reference SINS"}), m,
                                rot.mat_from_rph(*m).T, q[-3:].copy(), names, q, cq, wd,
                                info, (fg, fa, Jq), mount)


# -- non-ideal reference --------------------------------------------------------------------
def _mat_arg(x: Any) -> NDArray:
    a = np.asarray(x, float)
    if a.ndim == 0 or a.shape == (3,):
        return np.diag(np.broadcast_to(a, (3,)).astype(float))
    return a.reshape(3, 3)


@dataclass
class ReferenceErrors:
    r"""Errors of the reference SINS: ``w~ = (I + S_g) w + b_g + n_g``,
    ``f~ = (I + S_a) f + b_a + n_a``.

    ``gyro_matrix``/``accel_matrix``: ``S`` (3x3), or a scalar / (3,) scale-factor error
    on the diagonal [-]; biases (3,) [rad/s, m/s^2]; ``gyro_noise`` the ARW
    [rad/sqrt(s)], ``accel_noise`` the VRW [m/s/sqrt(s)] (white, root-PSD).
    """

    gyro_bias: Any = 0.0
    gyro_matrix: Any = 0.0
    accel_bias: Any = 0.0
    accel_matrix: Any = 0.0
    gyro_noise: float = 0.0
    accel_noise: float = 0.0

    def vector(self) -> NDArray:
        """``[S_g (9), b_g (3), S_a (9), b_a (3)]``."""
        return np.r_[_mat_arg(self.gyro_matrix).ravel(), np.broadcast_to(self.gyro_bias, 3),
                     _mat_arg(self.accel_matrix).ravel(), np.broadcast_to(self.accel_bias, 3)]


ERROR_NAMES = ([f"ref.gyro.S_{a}{b}" for a in _AX for b in _AX]
               + [f"ref.gyro.b_{a}" for a in _AX]
               + [f"ref.accel.S_{a}{b}" for a in _AX for b in _AX]
               + [f"ref.accel.b_{a}" for a in _AX])


@dataclass
class ReferencePropagation:
    """Result of :func:`reference_error_propagation` (names as
    :attr:`ReferenceCalibration.names`).

    ``sensitivity`` (n_q, 24): ``dq / d[S_g, b_g, S_a, b_a]`` (:data:`ERROR_NAMES`);
    ``delta`` the first-order estimate error for the given (signed) errors;
    ``rss`` the 1σ if the given values are independent zero-mean 1σ magnitudes;
    ``noise_sigma`` the 1σ due to the reference noise; ``total_sigma`` the RSS of
    ``rss`` and ``noise_sigma``.
    """

    names: list[str]
    sensitivity: NDArray
    delta: dict[str, float]
    rss: dict[str, float]
    noise_sigma: dict[str, float]
    total_sigma: dict[str, float]


def _dh(res: ReferenceCalibration, e: NDArray) -> tuple[NDArray, NDArray]:
    """First-order change of the model predictions (gyro, accel fits) for reference
    error vector ``e``."""
    fg, fa, _ = res._fits
    wd = res.windows
    Sg, bg = e[:9].reshape(3, 3), e[9:12]
    Sa, ba = e[12:21].reshape(3, 3), e[21:24]
    Ag, _, Gp, _ = _unpack(fg.p, fg.has_g, False)
    Aa = fa.p[:9].reshape(3, 3)
    lv = res.lever_arm
    dw = wd.w @ Sg.T + bg
    df = wd.f @ Sa.T + ba
    # d mean([w x]^2) with dw_i = S w_i + b: mean(dw w^T) = S ww + b wbar^T
    M = np.einsum("ij,kjm->kim", Sg, wd.ww) + bg[None, :, None] * wd.w[:, None, :]
    tr = np.trace(M, axis1=1, axis2=2)
    dL = rot.skew(wd.wdot @ Sg.T) + M + np.swapaxes(M, 1, 2) - 2 * tr[:, None, None] * np.eye(3)
    dxa = df + dL @ lv
    dha = dxa @ Aa.T
    dhg = dw @ Ag.T
    if Gp is not None:
        dhg = dhg + dxa @ Gp.T
    return dhg, dha


def reference_error_propagation(result: ReferenceCalibration, errors: ReferenceErrors
                                ) -> ReferencePropagation:
    r"""First-order calibration error caused by a non-ideal reference (module notes).

    ``dq = -(dq/dp) (J^T W J)^-1 J^T W dh(e)`` for the reference errors ``e``, the
    sensitivity computed for unit errors one at a time (24 columns); the white noise of
    the reference adds ``cov(dh_k) = A A^T N^2 / T`` per window (thesis conclusions: the
    calibration error when the more accurate SINS cannot be considered ideal).

    Parameters
    ----------
    result
        A :class:`ReferenceCalibration` (the linearization point).
    errors
        :class:`ReferenceErrors`.

    Returns
    -------
    ReferencePropagation
    """
    fg, fa, Jq = result._fits
    ng = fg.p.size

    def dq(e: NDArray) -> NDArray:
        dhg, dha = _dh(result, e)
        # the fit restores the predictions: J dp = -dh (the used outputs are unchanged)
        dpg = -fg.sens @ (dhg / fg.s).ravel()
        dpa = -fa.sens @ (dha / fa.s).ravel()
        return Jq @ np.r_[dpg, dpa]

    sens = np.column_stack([dq(c) for c in np.eye(24)])      # 24 unit errors
    ev = errors.vector()
    names = result.names
    delta = sens @ ev
    rss = np.sqrt((sens ** 2) @ (ev ** 2))
    # reference white noise: window means have cov N^2/T per axis
    T = result.windows.duration
    Ag = fg.p[:9].reshape(3, 3)
    Aa = fa.p[:9].reshape(3, 3)
    cp = np.zeros((Jq.shape[1],) * 2)
    for f, A, nz, sl in ((fg, Ag, errors.gyro_noise, slice(0, ng)),
                         (fa, Aa, errors.accel_noise, slice(ng, None))):
        if nz > 0:
            Sw = f.sens.reshape(f.p.size, len(T), 3) / f.s        # (P, N, 3) on unwhitened dh
            B = np.einsum("pni,ij->pnj", Sw, A)                    # dp per unit dref_k
            cp[sl, sl] = nz ** 2 * np.einsum("pnj,qnj,n->pq", B, B, 1.0 / T)
    noise = np.sqrt(np.clip(np.diagonal(Jq @ cp @ Jq.T), 0, None))
    tot = np.hypot(rss, noise)

    def d(x: NDArray) -> dict[str, float]:
        return dict(zip(names, np.asarray(x, float).tolist()))

    return ReferencePropagation(names, sens, d(delta), d(rss), d(noise), d(tot))
