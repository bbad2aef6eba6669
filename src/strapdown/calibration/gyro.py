"""Gyro triad calibration: rate table, static positions, integrated full rotations.

Model (:mod:`strapdown.calibration.model`, thesis 3.5)::

    u = K w + b + G f + n

``u`` the gyro output [rad/s], ``w`` the true angular rate in the block axes
(table rate plus Earth rate), ``K`` the sensitivity matrix (scale factors on the
diagonal, cross-coupling ``r_ij`` off it), ``b`` the bias, ``G`` the
g-sensitivity acting on the specific force ``f`` and ``n`` the noise.

Three estimators, as in thesis 3.5 and Titterton & Weston (2004) ch. 8:

1. :func:`calibrate_gyro_rate_table` -- first stage on a rate table: ``K`` and
   ``b`` by least squares from ``N >= 2`` rates per axis, each measurement the
   average of the output over a dwell (averaging reduces the noise by
   ``1/sqrt(n_samples)``).
2. :func:`gyro_bias_g_sensitivity` -- second stage from static positions:
   ``b`` and ``G`` with ``K`` fixed, the Earth rate being the only input.
3. :func:`calibrate_gyro_rotations` -- without a rate table (Ferraris et al.
   1995): the integral of the bias-corrected output over a full turn about body
   axis ``j`` equals ``K (±2π e_j)``, which gives column ``j`` of ``K``.

References
----------
Thesis section 3.5 (calibration of the accelerometer and gyro triads).
F. Ferraris, U. Grimaldi, M. Parvis, "Procedure for effortless in-field
calibration of three-axis rate gyros and accelerometers", Sensors and
Materials 7(5), 1995, 311-330.
D. H. Titterton, J. L. Weston, *Strapdown Inertial Navigation Technology*,
2nd ed., IEE 2004, ch. 8 (testing and calibration of inertial sensors).
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .model import TriadCalibration

__all__ = ["calibrate_gyro_rate_table", "gyro_bias_g_sensitivity", "calibrate_gyro_rotations",
           "OUTLIER_THRESHOLD"]

#: Normalized (studentized) residual above which a measurement is flagged an outlier.
OUTLIER_THRESHOLD = 4.0


def _as_n3(a: ArrayLike, name: str) -> NDArray:
    x = np.asarray(a, dtype=float)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"{name} must be (n, 3), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{name} must be finite")
    return x


def _sigma_n3(sigma: ArrayLike | None, n: int) -> NDArray | None:
    if sigma is None:
        return None
    s = np.broadcast_to(np.asarray(sigma, dtype=float), (n, 3)).copy()
    if not np.all(s > 0) or not np.all(np.isfinite(s)):
        raise ValueError("sigma must be positive and finite")
    return s


def _row_lsq(H: NDArray, y: NDArray, sigma: NDArray | None
             ) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """Weighted least squares of each column of ``y`` on the common design ``H``.

    Returns ``(x (3, p), cov (3, p, p), residuals (n, 3), normalized residuals (n, 3),
    sigma0 (3,))``. Without ``sigma`` the noise of each axis is estimated from the
    residuals, ``s^2 = r^T r / (n - p)`` (the a-posteriori variance factor); with it the
    covariance is ``(H^T W H)^-1`` and ``sigma0`` is the RMS normalized residual (about 1
    if the stated noise is right).
    """
    n, p = H.shape
    if n < p or np.linalg.matrix_rank(H) < p:
        raise ValueError(f"the measurements do not determine the {p} parameters per axis "
                         f"({n} measurements, rank {np.linalg.matrix_rank(H)}): use at least "
                         "two different inputs per axis")
    x = np.empty((3, p))
    cov = np.empty((3, p, p))
    res = np.empty((n, 3))
    nres = np.empty((n, 3))
    s0 = np.empty(3)
    dof = n - p
    for i in range(3):
        w = np.ones(n) if sigma is None else 1.0 / sigma[:, i] ** 2
        Hw = H * w[:, None]
        N = H.T @ Hw
        Ninv = np.linalg.inv(N)
        x[i] = Ninv @ (Hw.T @ y[:, i])
        r = y[:, i] - H @ x[i]
        res[:, i] = r
        # leverage h_kk = w_k H_k N^-1 H_k^T: residual variance is sigma_k^2 (1 - h_kk)
        lev = np.einsum("kp,pq,kq->k", H, Ninv, Hw)
        one_minus = np.clip(1.0 - lev, 1e-12, None)
        if sigma is None:
            var = float(r @ r) / dof if dof > 0 else np.nan
            s0[i] = np.sqrt(var) if dof > 0 else np.nan
            cov[i] = (var if dof > 0 else np.nan) * Ninv
            nres[:, i] = r / np.sqrt(var * one_minus) if dof > 0 and var > 0 else 0.0
        else:
            cov[i] = Ninv
            nres[:, i] = r / (sigma[:, i] * np.sqrt(one_minus))
            s0[i] = float(np.sqrt(np.sum((r / sigma[:, i]) ** 2) / dof)) if dof > 0 else np.nan
    return x, cov, res, nres, s0


def _screened_lsq(H: NDArray, y: NDArray, sigma: NDArray | None):
    """:func:`_row_lsq` with outlier screening: the measurement with the largest
    studentized residual above :data:`OUTLIER_THRESHOLD` is excluded and the fit
    repeated (one at a time, since a gross error spreads into the residuals of the
    other measurements of that axis and would flag them too), as long as the rest
    still determines the parameters with at least one redundant measurement.

    Returns :func:`_row_lsq`'s values computed for all rows (excluded rows: residual
    against the final fit, normalized by its predicted scatter) and the excluded rows.
    """
    n, p = H.shape
    active = np.ones(n, dtype=bool)
    out: list[int] = []
    while True:
        sig_a = None if sigma is None else sigma[active]
        x, cov, _, nres_a, s0 = _row_lsq(H[active], y[active], sig_a)
        worst_val = np.max(np.abs(nres_a), axis=1)
        k = int(np.argmax(worst_val))
        trial = active.copy()
        trial[np.flatnonzero(active)[k]] = False
        if (worst_val[k] <= OUTLIER_THRESHOLD or trial.sum() <= p
                or np.linalg.matrix_rank(H[trial]) < p):
            break
        out.append(int(np.flatnonzero(active)[k]))
        active = trial
    res = y - H @ x.T
    nres = np.empty_like(res)
    nres[active] = nres_a
    if (~active).any():
        # prediction residuals of the excluded rows: variance sigma^2 (1 + h)
        for i in range(3):
            Hx = H[~active]
            h = np.einsum("kp,pq,kq->k", Hx, cov[i], Hx)
            s = (sigma[~active, i] ** 2 if sigma is not None else s0[i] ** 2) + h
            nres[~active, i] = res[~active, i] / np.sqrt(s)
    return x, cov, res, nres, s0, sorted(out)


def calibrate_gyro_rate_table(w_mean: ArrayLike, w_true: ArrayLike, *,
                              sigma: ArrayLike | None = None) -> TriadCalibration:
    r"""First-stage gyro calibration on a rate table: ``K`` and ``b`` by least squares.

    Each row ``k`` is one table setting: the output averaged over the dwell,
    ``\bar u_k``, and the true rate ``w_k`` in the block axes (table rate about
    the mounted axis plus the Earth rate). Row ``i`` of the model
    ``\bar u_k = K w_k + b`` is a linear regression with a common design::

        \bar u_{k,i} = [w_k^T, 1] [K_i1, K_i2, K_i3, b_i]^T + e_{k,i}

    so each sensor ``i`` is estimated separately (thesis 3.5: scale factor
    ``K_ii`` and cross-couplings ``r_ij = K_ij`` from ``N >= 2`` rates per
    axis; Titterton & Weston 8.5). The estimate is
    ``x_i = (H^T W_i H)^{-1} H^T W_i \bar u_i`` with ``W_i = diag(1/σ_{k,i}^2)``.

    Parameters
    ----------
    w_mean
        (n, 3) averaged gyro outputs [rad/s].
    w_true
        (n, 3) true rates in the block axes [rad/s]; at least two different rates
        about each axis (e.g. 7 rates -300 ... +300 deg/s per axis).
    sigma
        1σ of each averaged output [rad/s] (scalar, (3,) or (n, 3)), e.g.
        ``ARW / sqrt(dwell)``. Without it the noise is estimated per axis from the
        residuals (``n - 4`` degrees of freedom) -- then the covariance is itself
        an estimate.

    Returns
    -------
    TriadCalibration
        ``kind="gyro"``, ``K``, ``b``, the (12, 12) covariance over
        :data:`~strapdown.calibration.model.PARAMETER_NAMES` (sensor axes
        uncorrelated: independent noise), and ``info`` with ``method``,
        ``residuals`` (n, 3) [rad/s], ``normalized_residuals``, ``outliers``
        (rows with a studentized residual above :data:`OUTLIER_THRESHOLD`, found one
        at a time and excluded from the estimate),
        ``residual_rms`` and ``sigma0``.
    """
    u = _as_n3(w_mean, "w_mean")
    w = _as_n3(w_true, "w_true")
    if u.shape != w.shape:
        raise ValueError(f"w_mean {u.shape} and w_true {w.shape} differ in shape")
    sig = _sigma_n3(sigma, u.shape[0])
    H = np.column_stack((w, np.ones(len(w))))
    x, cov_i, res, nres, s0, outl = _screened_lsq(H, u, sig)
    cov = np.zeros((12, 12))
    for i in range(3):
        idx = [3 * i, 3 * i + 1, 3 * i + 2, 9 + i]     # K row i, then b_i
        cov[np.ix_(idx, idx)] = cov_i[i]
    info = {"method": "rate-table least squares", "n_measurements": int(len(u)),
            "residuals": res, "normalized_residuals": nres, "outliers": outl,
            "residual_rms": np.sqrt(np.mean(res ** 2, axis=0)), "sigma0": s0}
    return TriadCalibration("gyro", x[:, :3], x[:, 3], None, cov, info)


def gyro_bias_g_sensitivity(w_mean: ArrayLike, f_true: ArrayLike,
                            w_earth: ArrayLike | None = None, K: ArrayLike | None = None, *,
                            sigma: ArrayLike | None = None, g_sensitivity: bool = True,
                            k_covariance: ArrayLike | None = None) -> TriadCalibration:
    r"""Second stage: bias ``b`` and g-sensitivity ``G`` from static positions, ``K`` fixed.

    At rest in position ``k`` the only rate is the Earth rate ``Ω_k`` (block
    axes), so with ``K`` from stage 1 (or the identity)::

        \bar u_k - K Ω_k = b + G f_k + e_k

    is, per sensor ``i``, a regression on ``[1, f_k^T]`` (thesis 3.5, second
    stage; the positions must make the ``f_k`` span 3-D, e.g. the six
    axis-up/axis-down positions, which give ``G_ij = (u_{j+} - u_{j-})_i / 2g``
    and ``b = `` the mean of opposite pairs).

    Parameters
    ----------
    w_mean
        (n, 3) static gyro outputs, averaged per position [rad/s].
    f_true
        (n, 3) specific force in block axes per position [m/s^2] (axis up reads +g).
    w_earth
        (n, 3) Earth rate in block axes per position [rad/s]; None (unknown site or
        heading): zeros -- the Earth rate then goes into ``b`` and ``G`` (15 deg/h,
        negligible for MEMS gyros, not for tactical ones).
    K
        Sensitivity matrix from stage 1 (default identity).
    sigma
        1σ of each averaged output (scalar, (3,) or (n, 3)); None: from the
        residuals (needs more than 4 positions, or 1 without ``G``).
    g_sensitivity
        Estimate ``G`` (default); False: bias only (any number of positions).
    k_covariance
        (9, 9) covariance of ``K`` (stage 1) copied into the result (its small
        effect through ``K Ω_k`` is neglected).

    Returns
    -------
    TriadCalibration
        ``K`` as given, ``b``, ``G`` (or None); covariance (21, 21) with ``G``,
        else (12, 12); ``info`` with ``residuals``, ``outliers`` as in
        :func:`calibrate_gyro_rate_table`.
    """
    u = _as_n3(w_mean, "w_mean")
    f = _as_n3(f_true, "f_true")
    if f.shape != u.shape:
        raise ValueError(f"w_mean {u.shape} and f_true {f.shape} differ in shape")
    Km = np.eye(3) if K is None else np.asarray(K, dtype=float).reshape(3, 3)
    we = np.zeros_like(u) if w_earth is None else _as_n3(w_earth, "w_earth")
    y = u - we @ Km.T
    sig = _sigma_n3(sigma, len(u))
    if g_sensitivity:
        H = np.column_stack((np.ones(len(u)), f))
    else:
        H = np.ones((len(u), 1))
    if sig is None and len(u) <= H.shape[1]:
        raise ValueError(f"{len(u)} positions leave no residual to estimate the noise from: "
                         "give sigma (e.g. the sample scatter / sqrt(samples))")
    x, cov_i, res, nres, s0, outl = _screened_lsq(H, y, sig)
    npar = 21 if g_sensitivity else 12
    cov = np.zeros((npar, npar))
    if k_covariance is not None:
        cov[:9, :9] = np.asarray(k_covariance, dtype=float).reshape(9, 9)
    for i in range(3):
        idx = [9 + i] + ([12 + 3 * i, 13 + 3 * i, 14 + 3 * i] if g_sensitivity else [])
        cov[np.ix_(idx, idx)] = cov_i[i]
    G = x[:, 1:4] if g_sensitivity else None
    info = {"method": "static positions: bias" + (" and g-sensitivity" if g_sensitivity else ""),
            "n_positions": int(len(u)), "residuals": res, "normalized_residuals": nres,
            "outliers": outl, "residual_rms": np.sqrt(np.mean(res ** 2, axis=0)),
            "sigma0": s0, "earth_rate": "given" if w_earth is not None else "neglected"}
    return TriadCalibration("gyro", Km, x[:, 0], G, cov, info)


def calibrate_gyro_rotations(rotations: Sequence[ArrayLike], dt: float,
                             stage2: TriadCalibration, *,
                             axes: Sequence[int] = (0, 1, 2),
                             angles: ArrayLike | None = None,
                             f_rotation: ArrayLike | None = None,
                             earth_angle: ArrayLike | None = None,
                             noise_density: ArrayLike | None = None) -> TriadCalibration:
    r"""``K`` from integrated full rotations about each axis (Ferraris et al. 1995).

    During rotation ``j`` (samples ``u_k``, interval ``Δt``, duration
    ``T_j = n_j Δt``) about body axis ``a_j`` the model integrates to::

        S_j = Σ_k u_k Δt = K (θ_j + E_j) + b T_j + G F_j + ν_j

    with ``θ_j = ±2π e_{a_j}`` the turn (sign from the data), ``E_j`` the Earth
    rotation over the interval, ``F_j = ∫ f dt`` and ``ν_j`` the integrated noise
    (variance ``N_i^2 T_j`` per sensor for white rate noise of density
    ``N_i`` = the angle random walk). With three turns about independent
    axes ``K = A Θ^{-1}``, ``A = [S_j - b T_j - G F_j]``, ``Θ = [θ_j + E_j]``:
    for turns about the block axes, column ``a_j`` of ``K`` is
    ``(S_j - b T_j - G F_j) / (±2π)`` (to first order in ``E_j``, which is below
    ``Ω_E T_j``: 35 ppm of a 3 s turn).

    The covariance combines the integrated noise and the uncertainty of
    ``b`` and ``G`` from ``stage2`` (linear propagation through ``∂K_ij/∂b_i =
    -T_j/θ_j``, ``∂K_ij/∂G_ik = -F_jk/θ_j`` for turns about the block axes).

    Parameters
    ----------
    rotations
        Three (n_j, 3) arrays of raw gyro samples [rad/s], one per turn,
        including a little rest before and after (the integral is then the full
        turn).
    dt
        Sample interval [s].
    stage2
        Bias (and ``G``) from the static positions with their covariance
        (:func:`gyro_bias_g_sensitivity`, ``K`` identity).
    axes
        Body axis (0, 1, 2) of each turn.
    angles
        Turn angles [rad] (3,), signed; default ``±2π`` with the sign of the
        integrated output about the axis.
    f_rotation
        (3, 3) mean specific force in block axes during each turn [m/s^2] (for
        the ``G`` term; rotation about the vertical keeps it constant); default
        none (``G`` term dropped).
    earth_angle
        (3, 3) Earth rotation over each turn in block axes [rad] (row j);
        default zero.
    noise_density
        White rate noise density per sensor [rad/s/√Hz = rad/√s] (3,); default
        from ``stage2.info["noise_density"]`` if present, else required.

    Returns
    -------
    TriadCalibration
        ``K``, ``b`` and ``G`` of ``stage2``; covariance (21, 21) or (12, 12);
        ``info`` with the integrated angles and the turn-angle errors before and
        after calibration.
    """
    if len(rotations) != 3:
        raise ValueError(f"need three rotations (one about each axis), got {len(rotations)}")
    axes = [int(a) for a in axes]
    if sorted(axes) != [0, 1, 2]:
        raise ValueError(f"the rotations must be about the three axes, got axes {axes}")
    if not dt > 0:
        raise ValueError("dt must be positive")
    u = [_as_n3(r, f"rotation {j}") for j, r in enumerate(rotations)]
    S = np.array([r.sum(axis=0) * dt for r in u])          # (3 turns, 3 sensors)
    T = np.array([len(r) * dt for r in u])
    b = stage2.bias
    G = stage2.g_sensitivity
    F = np.zeros((3, 3)) if f_rotation is None else \
        np.asarray(f_rotation, dtype=float).reshape(3, 3) * T[:, None]
    E = np.zeros((3, 3)) if earth_angle is None else np.asarray(earth_angle, float).reshape(3, 3)
    A = S - T[:, None] * b                                    # row j: integral of turn j
    if G is not None:
        A = A - F @ G.T
    if angles is None:
        theta = np.array([np.sign(A[j, axes[j]]) * 2 * np.pi for j in range(3)])
    else:
        theta = np.asarray(angles, dtype=float).reshape(3)
    Theta = np.zeros((3, 3))                                  # column j: true turn j
    Theta[axes, np.arange(3)] = theta
    Theta = Theta + E.T
    K = A.T @ np.linalg.inv(Theta)
    if noise_density is None:
        noise_density = stage2.info.get("noise_density")
    if noise_density is None:
        raise ValueError("noise_density (the angle random walk) is needed for the covariance")
    N = np.broadcast_to(np.asarray(noise_density, dtype=float), (3,))

    # covariance: K_ij depends on A_i(turn m) through (Theta^-1)_{m j}; to first order the
    # Earth term is dropped and Theta^-1 is used as it is
    Ti = np.linalg.inv(Theta)                                 # K = A^T Ti
    have_g = G is not None and stage2.covariance is not None and stage2.covariance.shape[0] == 21
    nq = 12 if have_g else 3                                  # b (3) [+ G (9)]
    npar = 21 if G is not None else 12
    # d vec(K) / d(raw integral noise): K_ij = sum_m A[m, i] Ti[m, j]
    cov_K = np.zeros((9, 9))
    for i in range(3):
        # noise of A[m, i] independent over m with variance N_i^2 T_m
        cov_K[3 * i:3 * i + 3, 3 * i:3 * i + 3] = Ti.T @ np.diag(N[i] ** 2 * T) @ Ti
    J = np.zeros((9, nq))                                     # d vec(K) / d q, q = [b, G]
    for i in range(3):
        for j in range(3):
            # dA[m, i]/db_i = -T_m ; dA[m, i]/dG_ik = -F[m, k]
            J[3 * i + j, i] = -np.sum(T * Ti[:, j])
            if have_g:
                J[3 * i + j, 3 + 3 * i:6 + 3 * i] = -(Ti[:, j] @ F)
    cov = np.zeros((npar, npar))
    q_idx = list(range(9, 9 + nq))
    if stage2.covariance is not None:
        Q = stage2.covariance[np.ix_(q_idx, q_idx)]
        cov[np.ix_(q_idx, q_idx)] = Q
        cov[:9, :9] = cov_K + J @ Q @ J.T
        cross = J @ Q
        cov[:9, q_idx] = cross
        cov[q_idx, :9] = cross.T
    else:
        cov[:9, :9] = cov_K
    raw_deg = np.degrees(S[np.arange(3), axes])
    corrected = np.linalg.solve(K, A.T).T                     # turn j in block axes [rad]
    info = dict(stage2.info)
    info.update({
        "method": "integrated full rotations (Ferraris) + static bias"
                  + (" and g-sensitivity" if G is not None else ""),
        "rotation_axes": axes, "rotation_durations_s": T,
        "rotation_angles_raw_deg": raw_deg,
        "rotation_angles_calibrated_deg": np.degrees(corrected[np.arange(3), axes]),
        "rotation_angle_expected_deg": np.degrees(theta),
        "noise_density": N})
    return TriadCalibration("gyro", K, b, G, cov, info)
