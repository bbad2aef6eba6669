"""Numba kernels of :mod:`.integration`: measurements, corrections and the KF steps.

(The error model ``F`` and the covariance propagation are in :mod:`._propagation_kernels`.)

- :func:`_acceleration_n_nb`: the INS acceleration ``C_nb f_b + g_n``;
  :func:`_gnss_meas_nb`: GNSS position/velocity ``z`` and ``H``;
  :func:`_correct_nb`: closed-loop navigation correction.
- :func:`_kf_predict_nb`, :func:`_kf_update_nb`: the Kalman filter steps of
  :class:`~.filters.KalmanFilter` (predict ``P = Phi P Phi^T + Q``; Joseph-form
  update with a Cholesky solve of ``S`` and a χ² gate; Jazwinski 1970 ch. 7) on
  small dense arrays, so an epoch costs no scipy/numpy dispatch.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._earth_kernels import RATE, normal_gravity_nb, radii_of_curvature_nb
from .._rotation_kernels import (mat_from_quat_nb, quat_from_rotvec_nb, quat_mult_nb,
                                quat_normalize_nb)
from ..mechanization._attitude_kernels import y_from_quat_nb


@njit(cache=True)
def _kf_predict_nb(x, P, Phi, Q):
    """``x <- Phi x``, ``P <- Phi P Phi^T + Q`` (symmetrised) in place, zeros of Phi skipped."""
    n = x.shape[0]
    y = np.zeros(n)
    M = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            p = Phi[i, k]
            if p != 0.0:
                y[i] += p * x[k]
                for j in range(n):
                    M[i, j] += p * P[k, j]
    for i in range(n):
        x[i] = y[i]
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(n):
                p = Phi[j, k]
                if p != 0.0:
                    s += M[i, k] * p
            P[i, j] = s + 0.5 * (Q[i, j] + Q[j, i])
    for i in range(n):
        for j in range(i):
            P[i, j] = P[j, i]


@njit(cache=True)
def _chol_nb(A, L):
    """Lower Cholesky factor of a small SPD ``A`` into ``L``; False if not positive definite."""
    m = A.shape[0]
    for j in range(m):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        L[j, j] = math.sqrt(s)
        for i in range(j + 1, m):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(cache=True)
def _innovation_nb(x, P, z, H, R, nu, S, L, PHt):
    """``nu = z - H x``, ``PHt = P H^T``, ``S = sym(H P H^T + R)``, Cholesky ``S = L L^T``;
    returns the NIS ``nu^T S^-1 nu``.

    Returns ``-1.0`` if ``S`` is not positive definite (the NIS is never negative).
    """
    n = x.shape[0]
    m = z.shape[0]
    PHt[:, :] = 0.0
    for a in range(m):
        for k in range(n):
            h = H[a, k]
            if h != 0.0:
                for i in range(n):
                    PHt[i, a] += P[i, k] * h
    for a in range(m):
        s = z[a]
        for k in range(n):
            s -= H[a, k] * x[k]
        nu[a] = s
        for b in range(m):
            t = 0.0
            for k in range(n):
                t += H[a, k] * PHt[k, b]
            S[a, b] = t
    for a in range(m):
        for b in range(a):
            v = 0.5 * (S[a, b] + S[b, a]) + 0.5 * (R[a, b] + R[b, a])
            S[a, b] = v
            S[b, a] = v
        S[a, a] += R[a, a]
    if not _chol_nb(S, L):
        return -1.0
    nis = 0.0
    w = np.zeros(m)
    for a in range(m):
        s = nu[a]
        for b in range(a):
            s -= L[a, b] * w[b]
        w[a] = s / L[a, a]
        nis += w[a] * w[a]
    return nis


@njit(cache=True)
def _kf_update_nb(x, P, z, H, R, thr, nu, S):
    """Joseph-form Kalman update in place (same equations as :meth:`KalmanFilter.update`).

    ``nu = z - H x``, ``S = H P H^T + R``, ``nis = nu^T S^-1 nu``; if ``thr >= 0``
    and ``nis > thr`` nothing changes (rejected). Otherwise ``K = P H^T S^-1``,
    ``x += K nu``, ``P = (I - K H) P (I - K H)^T + K R K^T`` (symmetrised).
    Returns ``(status, nis)``: 1 accepted, 0 rejected, -1 ``S`` not positive
    definite, -2 the updated ``P`` is not positive definite (left for the caller
    to repair).
    """
    n = x.shape[0]
    m = z.shape[0]
    PHt = np.empty((n, m))
    L = np.zeros((m, m))
    nis = _innovation_nb(x, P, z, H, R, nu, S, L, PHt)
    if nis < 0.0:
        return -1, np.nan
    if thr >= 0.0 and nis > thr:
        return 0, nis
    # K^T = S^-1 (P H^T)^T: solve L L^T K^T = PHt^T
    K = np.zeros((n, m))
    y = np.zeros(m)
    for i in range(n):
        for a in range(m):
            s = PHt[i, a]
            for b in range(a):
                s -= L[a, b] * y[b]
            y[a] = s / L[a, a]
        for a in range(m - 1, -1, -1):
            s = y[a]
            for b in range(a + 1, m):
                s -= L[b, a] * K[i, b]
            K[i, a] = s / L[a, a]
    # x += K nu
    for i in range(n):
        s = 0.0
        for a in range(m):
            s += K[i, a] * nu[a]
        x[i] += s
    # A = I - K H; P = A P A^T + K R K^T
    A = np.zeros((n, n))
    for i in range(n):
        A[i, i] = 1.0
        for a in range(m):
            ka = K[i, a]
            if ka != 0.0:
                for j in range(n):
                    A[i, j] -= ka * H[a, j]
    M = np.zeros((n, n))
    for i in range(n):
        for k in range(n):
            a_ = A[i, k]
            if a_ != 0.0:
                for j in range(n):
                    M[i, j] += a_ * P[k, j]
    KR = np.zeros((n, m))
    for i in range(n):
        for a in range(m):
            s = 0.0
            for b in range(m):
                s += K[i, b] * R[b, a]
            KR[i, a] = s
    for i in range(n):
        for j in range(i, n):
            s = 0.0
            for k in range(n):
                s += M[i, k] * A[j, k]
            for a in range(m):
                s += KR[i, a] * K[j, a]
            P[i, j] = s
    for i in range(n):
        for j in range(i):
            P[i, j] = P[j, i]
    # positive-definiteness check of the result (the caller repairs it if needed)
    Lp = np.zeros((n, n))
    if not _chol_nb(P, Lp):
        return -2, nis
    return 1, nis


@njit(cache=True)
def _skew_into(v, H, r0, c0, sign):
    """``H[r0:r0+3, c0:c0+3] += sign [v x]``."""
    H[r0 + 0, c0 + 1] += -sign * v[2]
    H[r0 + 0, c0 + 2] += sign * v[1]
    H[r0 + 1, c0 + 0] += sign * v[2]
    H[r0 + 1, c0 + 2] += -sign * v[0]
    H[r0 + 2, c0 + 0] += -sign * v[1]
    H[r0 + 2, c0 + 1] += sign * v[0]


@njit(cache=True)
def _cross(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def _quat_mat(q):
    """``C_nb`` of the normalised ``q`` (4,)."""
    return mat_from_quat_nb(quat_normalize_nb(q))


@njit(cache=True)
def _acceleration_n_nb(s, f_b):
    """NED acceleration ``C_nb f_b + g_n`` at the navigator state ``s`` (Coriolis and transport
    terms, below 3e-3 m/s^2 at 20 m/s, neglected: it carries the INS over < 0.2 s to a fix)."""
    a = _quat_mat(s[7:11]) @ f_b
    a[2] += normal_gravity_nb(s[1], s[3])
    return a


@njit(cache=True)
def _gnss_meas_nb(s, lever, w_b, gnss, dt_al, n, ncore, has_vel):
    """GNSS position and velocity measurements of the integration (Groves 2nd ed. ch. 14).

    ``s``: navigator state (``t, lat, lon, h, v_n, q_nb``); ``gnss``:
    ``[lat, lon, alt (rad, rad, m), VN, VE, VD]``. Position
    ``z_r = p_ins - p_gnss`` (NED metres at the INS point) ``+ C_nb l_b + v dt_al``,
    ``H_r = [I, 0, [(C l) x], 0...]``; velocity
    ``z_v = v + C (w x l) - w_ie x (C l) - v_gnss``,
    ``H_v = [0, I, [(C (w x l)) x] - [w_ie x][(C l) x], -C [l x], 0, -C [l x] diag(w) (21), 0]``
    (same matrices as :meth:`ErrorModel.H_position` / :meth:`ErrorModel.H_velocity`).
    """
    lat, lon, h = s[1], s[2], s[3]
    c = _quat_mat(s[7:11])
    la = c @ lever
    r_m, r_n = radii_of_curvature_nb(lat)
    dlon = lon - gnss[1] + math.pi
    dlon = dlon - 2 * math.pi * math.floor(dlon / (2 * math.pi)) - math.pi
    zr = np.empty(3)
    zr[0] = (lat - gnss[0]) * (r_m + h) + la[0] + s[4] * dt_al
    zr[1] = dlon * (r_n + h) * math.cos(lat) + la[1] + s[5] * dt_al
    zr[2] = -(h - gnss[2]) + la[2] + s[6] * dt_al
    Hr = np.zeros((3, n))
    for i in range(3):
        Hr[i, i] = 1.0
    _skew_into(la, Hr, 0, 6, 1.0)
    zv = np.empty(3)
    Hv = np.zeros((3, n))
    if has_vel:
        w_ie = np.empty(3)
        w_ie[0] = RATE * math.cos(lat)
        w_ie[1] = 0.0
        w_ie[2] = -RATE * math.sin(lat)
        cwl = c @ _cross(w_b, lever)
        wl = _cross(w_ie, la)
        for i in range(3):
            zv[i] = s[4 + i] + cwl[i] - wl[i] - gnss[3 + i]
            Hv[i, 3 + i] = 1.0
        _skew_into(cwl, Hv, 0, 6, 1.0)
        # - [w_ie x][(C l) x]
        for i in range(3):
            for j in range(3):
                e = np.zeros(3)
                e[j] = 1.0
                col = _cross(w_ie, _cross(la, e))
                Hv[i, 6 + j] -= col[i]
        # -C [l x]: column j = -C (l x e_j)
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1.0
            col = c @ _cross(lever, e)
            for i in range(3):
                Hv[i, 9 + j] = -col[i]
                if ncore == 21:
                    Hv[i, 15 + j] = -col[i] * w_b[j]
    return zr, Hr, zv, Hv


@njit(cache=True)
def _correct_nb(s, dx, rep, y):
    """:meth:`ErrorModel.correct` of the navigator state ``s`` (in place) for ``dx[:9]``.

    ``lat -= dr_N/(R_M+h)``, ``h += dr_D``, ``lon -= dr_E/((R_N+h) cos lat)`` (at the
    corrected point), ``v_n -= dv_n``, ``q_nb = normalise(q(phi) ⊗ q_nb)`` (scalar part
    >= 0); returns the position and velocity changes (6,) for the caller to shift the
    previous-step values; ``y`` receives the attitude parameters of representation ``rep``
    via :func:`y_from_quat_nb`.
    """
    lat, lon, h = s[1], s[2], s[3]
    r_m, r_n = radii_of_curvature_nb(lat)
    lat_c = lat - dx[0] / (r_m + h)
    r_m, r_n = radii_of_curvature_nb(lat_c)
    h_c = h + dx[2]
    lon_c = lon - dx[1] / ((r_n + h_c) * math.cos(lat_c))
    d = np.empty(6)
    d[0], d[1], d[2] = lat_c - lat, lon_c - lon, h_c - h
    s[1], s[2], s[3] = lat_c, lon_c, h_c
    for i in range(3):
        d[3 + i] = -dx[3 + i]
        s[4 + i] -= dx[3 + i]
    qp = quat_from_rotvec_nb(dx[6:9].copy())
    q = quat_normalize_nb(quat_mult_nb(qp, s[7:11].copy()))
    for i in range(4):
        s[7 + i] = q[i]
    y_from_quat_nb(rep, q, y)
    return d
