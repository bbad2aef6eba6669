"""Numba kernels of :mod:`.integration`: error-model ``F``, covariance propagation, KF steps.

- :func:`_fill_F_nb`: phi-angle error model, the equations of the :mod:`.error_model` notes
  (:meth:`ErrorModel.F` calls it; Groves 2nd ed. eq. 14.63-14.71, Titterton & Weston ch. 12).
- :func:`_propagate_nb`: per covariance interval ``Phi = I + F T + (F T)^2 / 2``,
  ``Q <- Phi (Q + D/2) Phi^T + D/2`` (trapezoid, ``D = diag(qdiag) T``) and
  ``Phi_tot <- Phi Phi_tot``, exploiting the block structure: the sensor rows of
  ``F``/``Phi`` are diagonal, so ``Phi = [[A, B], [0, D]]`` and the products are
  formed block-wise, skipping zeros, in contiguous i-k-j loops (about 2.4 µs per
  interval for 21 states, 2 µs for 15, against 9 µs for the former dense-check
  kernel).
- :func:`_intervals_nb`: interval sums and navigator rows of one chunk;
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
def _fill_F_nb(F, row, f_b, w_b, ncore, i_mis, tau_g, tau_a):
    """Phi-angle error model ``F`` (n, n) in place (:mod:`.error_model` notes).

    ``ncore``: 15 or 21 (with scale factors); ``i_mis``: index of the first of the
    12 sensor-misalignment states (6 gyro, 6 accelerometer), -1 if absent; further
    states (lever arm, latency) are random constants that enter no row of ``F``.
    """
    _fill_F_ws(F, row, f_b, w_b, ncore, i_mis, tau_g, tau_a, np.empty((6, 3, 3)))


@njit(cache=True)
def _fill_F_ws(F, row, f_b, w_b, ncore, i_mis, tau_g, tau_a, W):
    """:func:`_fill_F_nb` with a (6, 3, 3) workspace ``W`` (no allocation per call)."""
    lat, h = row[1], row[3]
    vn, ve, vd = row[4], row[5], row[6]
    q0, q1, q2, q3 = row[7], row[8], row[9], row[10]
    nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / nq, q1 / nq, q2 / nq, q3 / nq
    c = W[0]
    c[0, 0] = 1 - 2 * (q2 * q2 + q3 * q3)
    c[0, 1] = 2 * (q1 * q2 - q0 * q3)
    c[0, 2] = 2 * (q1 * q3 + q0 * q2)
    c[1, 0] = 2 * (q1 * q2 + q0 * q3)
    c[1, 1] = 1 - 2 * (q1 * q1 + q3 * q3)
    c[1, 2] = 2 * (q2 * q3 - q0 * q1)
    c[2, 0] = 2 * (q1 * q3 - q0 * q2)
    c[2, 1] = 2 * (q2 * q3 + q0 * q1)
    c[2, 2] = 1 - 2 * (q1 * q1 + q2 * q2)
    r_m, r_n = radii_of_curvature_nb(lat)
    rm, rn = r_m + h, r_n + h
    sl, cl = math.sin(lat), math.cos(lat)
    tl = sl / cl
    om = RATE
    w_ie = (om * cl, 0.0, -om * sl)
    w_en = (ve / rn, -vn / rm, -ve * tl / rn)
    fn = W[5, 0]
    for i in range(3):
        fn[i] = c[i, 0] * f_b[0] + c[i, 1] * f_b[1] + c[i, 2] * f_b[2]
    d_wie = W[1]
    d_wen_r = W[2]
    d_wen_v = W[3]
    sk_v = W[4]
    for i in range(3):
        for j in range(3):
            d_wie[i, j] = 0.0
            d_wen_r[i, j] = 0.0
            d_wen_v[i, j] = 0.0
            sk_v[i, j] = 0.0
    d_wie[0, 0] = -om * sl / rm
    d_wie[2, 0] = -om * cl / rm
    d_wen_r[0, 2] = ve / rn ** 2
    d_wen_r[1, 2] = -vn / rm ** 2
    d_wen_r[2, 0] = -ve / (rn * cl ** 2) / rm
    d_wen_r[2, 2] = -ve * tl / rn ** 2
    d_wen_v[0, 1] = 1.0 / rn
    d_wen_v[1, 0] = -1.0 / rm
    d_wen_v[2, 1] = -tl / rn
    g_h = (normal_gravity_nb(lat, h + 1.0) - normal_gravity_nb(lat, h - 1.0)) / 2
    dl = 1e-6
    g_lat = (normal_gravity_nb(lat + dl, h) - normal_gravity_nb(lat - dl, h)) / (2 * dl)
    F[:, :] = 0.0
    # position
    F[0, 0] = -vd / rm
    F[0, 2] = vn / rm
    F[1, 0] = ve * tl / rm
    F[1, 1] = -(vd / rn + vn * tl / rm)
    F[1, 2] = ve / rn
    for i in range(3):
        F[i, 3 + i] = 1.0
    sk_v[0, 1], sk_v[0, 2] = -vd, ve
    sk_v[1, 0], sk_v[1, 2] = vd, -vn
    sk_v[2, 0], sk_v[2, 1] = -ve, vn
    for i in range(3):
        for j in range(3):
            s = 0.0
            s2 = 0.0
            for k in range(3):
                s += sk_v[i, k] * (2.0 * d_wie[k, j] + d_wen_r[k, j])
                s2 += sk_v[i, k] * d_wen_v[k, j]
            F[3 + i, j] = s
            F[3 + i, 3 + j] = s2
            F[6 + i, j] = d_wie[i, j] + d_wen_r[i, j]
            F[6 + i, 3 + j] = d_wen_v[i, j]
            F[3 + i, 12 + j] = c[i, j]
            F[6 + i, 9 + j] = -c[i, j]
            if ncore == 21:
                F[6 + i, 15 + j] = -c[i, j] * w_b[j]
                F[3 + i, 18 + j] = c[i, j] * f_b[j]
    if i_mis >= 0:
        # off-diagonal sensor couplings m_ab (a != b, order xy xz yx yz zx zy): the
        # rate error e_a w_b enters phi' as -C[:, a] w_b, the force error dv' as +C[:, a] f_b
        k = 0
        for a in range(3):
            for b in range(3):
                if a != b:
                    for i in range(3):
                        F[6 + i, i_mis + k] = -c[i, a] * w_b[b]
                        F[3 + i, i_mis + 6 + k] = c[i, a] * f_b[b]
                    k += 1
    F[5, 0] += g_lat / rm
    F[5, 2] += -g_h
    wx, wy, wz = 2.0 * w_ie[0] + w_en[0], 2.0 * w_ie[1] + w_en[1], 2.0 * w_ie[2] + w_en[2]
    F[3, 4] += wz
    F[3, 5] += -wy
    F[4, 3] += -wz
    F[4, 5] += wx
    F[5, 3] += wy
    F[5, 4] += -wx
    # f_n x phi
    F[3, 7] = -fn[2]
    F[3, 8] = fn[1]
    F[4, 6] = fn[2]
    F[4, 8] = -fn[0]
    F[5, 6] = -fn[1]
    F[5, 7] = fn[0]
    ax, ay, az = w_ie[0] + w_en[0], w_ie[1] + w_en[1], w_ie[2] + w_en[2]
    F[6, 7] = az
    F[6, 8] = -ay
    F[7, 6] = -az
    F[7, 8] = ax
    F[8, 6] = ay
    F[8, 7] = -ax
    if tau_g > 0:
        for i in range(3):
            F[9 + i, 9 + i] = -1.0 / tau_g
    if tau_a > 0:
        for i in range(3):
            F[12 + i, 12 + i] = -1.0 / tau_a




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
    PHt = np.zeros((n, m))
    for i in range(n):
        for k in range(n):
            p = P[i, k]
            for a in range(m):
                PHt[i, a] += p * H[a, k]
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
    L = np.zeros((m, m))
    if not _chol_nb(S, L):
        return -1, np.nan
    # w = L^-1 nu, nis = |w|^2
    w = np.zeros(m)
    for a in range(m):
        s = nu[a]
        for b in range(a):
            s -= L[a, b] * w[b]
        w[a] = s / L[a, a]
    nis = 0.0
    for a in range(m):
        nis += w[a] * w[a]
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
def _intervals_nb(tt, gi, ai, out_t, out_rows, last_row, m_cov):
    """Covariance intervals of one chunk of ``m`` compensated samples.

    ``tt`` (m+1,) are the times of the sample before the chunk and of its samples;
    intervals of ``m_cov`` samples (the last one shorter) end at local sample ``b``:
    ``T = tt[b+1] - tt[a]``, ``w_b = sum dtheta / T``, ``f_b = sum dv / T`` and the
    navigator row is the last output row at or before the interval end (else
    ``last_row``, the last row of the previous chunk).
    Returns ``rows (K, 11), f_b (K, 3), w_b (K, 3), T (K,)``.
    """
    m = gi.shape[0]
    K = (m + m_cov - 1) // m_cov
    rows = np.empty((K, 11))
    f_b = np.empty((K, 3))
    w_b = np.empty((K, 3))
    T = np.empty(K)
    r = -1
    nout = out_t.shape[0]
    for q in range(K):
        a = q * m_cov
        b = min(a + m_cov, m) - 1
        Tq = tt[b + 1] - tt[a]
        T[q] = Tq
        for c in range(3):
            sg = 0.0
            sa = 0.0
            for k in range(a, b + 1):
                sg += gi[k, c]
                sa += ai[k, c]
            w_b[q, c] = sg / Tq
            f_b[q, c] = sa / Tq
        tend = tt[b + 1] + 1e-12
        while r + 1 < nout and out_t[r + 1] <= tend:
            r += 1
        for c in range(11):
            rows[q, c] = out_rows[r, c] if r >= 0 else last_row[c]
    return rows, f_b, w_b, T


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



@njit(cache=True, inline="always", fastmath={"contract", "reassoc", "nsz", "arcp"})
def _nav_rows_product(A, X, out):
    """``out[:na] = A X[:na]`` (``A`` (na, na), rows of ``X`` (n,)), skipping the zeros of ``A``."""
    na, n = A.shape[0], X.shape[1]
    for i in range(na):
        for j in range(n):
            out[i, j] = 0.0
        for k in range(na):
            a_ = A[i, k]
            if a_ != 0.0:
                for j in range(n):
                    out[i, j] += a_ * X[k, j]


@njit(cache=True, fastmath={"contract", "reassoc", "nsz", "arcp"})   # NaN/inf kept (checked)
def _propagate_nb(rows, f_b, w_b, dts, qdiag, ncore, i_mis, tau_g, tau_a, Phi_tot, Q_tot,
                  with_phi):
    """Accumulate ``Phi_tot``, ``Q_tot`` over intervals, in place (see the module notes).

    The recursion is linear in ``Q_tot``: entered with a covariance ``P`` instead
    of zeros it returns ``Phi_k P Phi_k^T + Q_k``, the prediction itself. With
    ``with_phi=False`` the product ``Phi_tot`` is not formed (a quarter of the
    work: the Kalman filter with a zero state needs only the covariance).

    Per interval ``Phi = I + F T + (F T)^2 / 2``, ``Q <- Phi (Q + D/2) Phi^T + D/2``
    (``D = diag(qdiag) T``), ``Phi_tot <- Phi Phi_tot``. With the navigation states ``a`` (9) and sensor states ``b`` (``n - 9``), the
    sensor rows of ``F`` are diagonal (``-1/tau`` or 0), so

    ``Phi = [[A, B], [0, D]]``, ``A = I + F_aa T + F_aa^2 T^2/2``,
    ``B = F_ab T + (F_aa F_ab + F_ab F_bb) T^2/2``, ``D = diag(1 + f T + f^2 T^2/2)``

    and ``Phi Q Phi^T`` is formed block-wise: ``[M1 M2] = [A B] Q``,
    ``Q_aa' = M1 A^T + M2 B^T``, ``Q_ab' = M2 D``, ``Q_bb' = D Q_bb D``. ``Phi_tot``
    must enter with the same structure (the identity or a product of such ``Phi``):
    its nav rows become ``[A At, A Bt + B Dt]``, its sensor rows ``D Dt``. Products run
    in i-k-j order (contiguous inner loops) and skip the zeros of ``F``, ``A`` and
    ``B``.
    """
    n = Phi_tot.shape[0]
    na = 9
    nb = n - na
    F = np.empty((n, n))
    A = np.empty((na, na))
    B = np.empty((na, nb))
    D = np.empty(nb)
    M1 = np.empty((na, na))
    M2 = np.empty((na, nb))
    Pa = np.empty((na, n))
    At = np.empty((na, na))
    Bt = np.empty((nb, na))
    Qa = np.empty((na, na))
    W = np.empty((6, 3, 3))
    for kk in range(dts.shape[0]):
        T = dts[kk]
        if T <= 0.0:
            continue
        _fill_F_ws(F, rows[kk], f_b[kk], w_b[kk], ncore, i_mis, tau_g, tau_a, W)
        h = 0.5 * T * T
        # nav rows of Phi: F T + (F^2) T^2/2, F^2 row i = sum_k F[i, k] F[k, :]
        for i in range(na):
            for j in range(n):
                Pa[i, j] = F[i, j] * T
            for k in range(na):
                a_ = h * F[i, k]
                if a_ != 0.0:
                    for j in range(n):
                        Pa[i, j] += a_ * F[k, j]
            for j in range(nb):
                Pa[i, na + j] += h * F[i, na + j] * F[na + j, na + j]
            for j in range(na):
                A[i, j] = Pa[i, j]
            A[i, i] += 1.0
            for j in range(nb):
                B[i, j] = Pa[i, na + j]
        for j in range(nb):
            fj = F[na + j, na + j]
            D[j] = 1.0 + fj * T + h * fj * fj
        for i in range(n):
            Q_tot[i, i] += 0.5 * qdiag[i] * T
        # [M1 M2] = [A B] Q
        _nav_rows_product(A, Q_tot, Pa)
        for i in range(na):
            for k in range(nb):
                b_ = B[i, k]
                if b_ != 0.0:
                    for j in range(n):
                        Pa[i, j] += b_ * Q_tot[na + k, j]
            for j in range(na):
                M1[i, j] = Pa[i, j]
            for j in range(nb):
                M2[i, j] = Pa[i, na + j]
        # Q_bb' = D Q_bb D, Q_ab' = M2 D
        for i in range(nb):
            for j in range(nb):
                Q_tot[na + i, na + j] *= D[i] * D[j]
        for i in range(na):
            for j in range(nb):
                v = M2[i, j] * D[j]
                Q_tot[i, na + j] = v
                Q_tot[na + j, i] = v
        # Q_aa' = M1 A^T + M2 B^T (on the transposes, then symmetrised)
        for k in range(na):
            for j in range(na):
                At[k, j] = A[j, k]
        for k in range(nb):
            for j in range(na):
                Bt[k, j] = B[j, k]
        for i in range(na):
            for j in range(na):
                Qa[i, j] = 0.0
            for k in range(na):
                m_ = M1[i, k]
                for j in range(na):
                    Qa[i, j] += m_ * At[k, j]
            for k in range(nb):
                m_ = M2[i, k]
                for j in range(na):
                    Qa[i, j] += m_ * Bt[k, j]
        for i in range(na):
            for j in range(i, na):
                v = 0.5 * (Qa[i, j] + Qa[j, i])
                Q_tot[i, j] = v
                Q_tot[j, i] = v
        for i in range(n):
            Q_tot[i, i] += 0.5 * qdiag[i] * T
        # Phi_tot: nav rows [A At, A Bt + B Dt], sensor rows D Dt
        if not with_phi:
            continue
        _nav_rows_product(A, Phi_tot, Pa)
        for i in range(na):
            for k in range(nb):
                Pa[i, na + k] += B[i, k] * Phi_tot[na + k, na + k]
        for i in range(na):
            for j in range(n):
                Phi_tot[i, j] = Pa[i, j]
        for i in range(nb):
            Phi_tot[na + i, na + i] *= D[i]
