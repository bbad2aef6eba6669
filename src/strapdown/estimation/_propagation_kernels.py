"""Numba kernels of the error-covariance propagation of the integration (re-exported by
:mod:`._integration_kernels`).

- :func:`_fill_F_nb`: the phi-angle error model ``F`` (n, n), the
  equations of the :mod:`.error_model` notes (Groves 2nd ed. eq. 14.63-14.71 with the
  sign of ``phi`` reversed, Titterton & Weston 2nd ed. ch. 12), assembled from
  :func:`_fill_nav_block` and the sensor-state layout :func:`_sensor_state`.
- :func:`_propagate_nb`: per covariance interval ``Phi = I + F T + (F T)^2 / 2``,
  ``Q <- Phi (Q + D/2) Phi^T + D/2`` (trapezoid, ``D = diag(qdiag) T``),
  ``Phi_tot <- Phi Phi_tot``, on the block structure below (:func:`_phi_nav_rows`,
  :func:`_nav_cov_rows`, :func:`_cov_update`, :func:`_phi_tot_update`): about 0.75 µs
  per interval for 21 states and for 15 (1.0 / 0.9 µs with ``Phi_tot``), against 2.2
  and 1.9 µs (2.7 / 2.7) for the former block kernel, on the same shared 2-core
  machine (``benchmarks/propagation.py``).
- :func:`_intervals_nb`: interval sums and navigator rows of one chunk of samples.

Structure. The states are the 9 navigation errors ``a`` (``dr_n``, ``dv_n``, ``phi``)
and ``n - 9`` sensor states ``b``. The sensor rows of ``F`` are diagonal,
``F_bb = diag(f)`` (``-1/tau`` for Gauss-Markov biases, else 0). The navigation rows
see the sensor states only through the effective sensor errors ``e = S x_b`` (6: the
gyro error ``dw = b_g + diag(w_b) s_g + M_g w_b`` and the accelerometer error
``df = b_a + diag(f_b) s_a + M_a f_b``), which enter as ``phi' = ... - C dw`` and
``dv' = ... + C df`` (``C = C_nb``):

``F = [[F_aa, U S], [0, diag(f)]]``, ``U = [[0, 0], [0, C], [-C, 0]]`` (9, 6),

and ``S`` (6, n - 9) has one entry per sensor state ``c``: ``S[k_c, c] = s_c``
(1, a rate or force component; :func:`_sensor_state`). Hence
``Phi = [[A, B], [0, diag(d)]]`` with

``A = I + F_aa T + F_aa^2 T^2/2``, ``B = F_ab T + (F_aa F_ab + F_ab F_bb) T^2/2``,
i.e. ``B[:, c] = (X[:, k_c] + f_c U[:, k_c] T^2/2) s_c``, ``X = U T + F_aa U T^2/2``,
``d = 1 + f T + f^2 T^2/2``,

and with ``Qb = Q + D/2`` (``R = S Qb_b``, the rows of the effective errors)

``M = [A B] Qb = A Qb_a + X R + T^2/2 sum_c f_c U[:, k_c] Qb_c`` (9, n),
``Q_aa' = M [A B]^T = [M_a, M_b S^T] [A X]^T (+ the f_c terms)``,
``Q_ab' = M_b diag(d)``, ``Q_bb' = diag(d) Qb_bb diag(d)``:

products of 9 x 15 (not 9 x n) by n, each symmetric block computed once. The kernel
keeps ``Q`` in a working copy whose rows are padded with zeros to a multiple of
``LANES`` doubles and writes each product as one loop over a padded row with the 15
terms in five independent 3-term partial sums (position, velocity, attitude, gyro,
accelerometer blocks): the row loops vectorise without remainder and without long
dependency chains (``fastmath`` contraction only, so the sums keep that shape). The
results equal the dense recursion to rounding (relative 1e-12, the tests); the zeros of
the structure are not skipped inside the products, so a NaN or inf in ``Q`` spreads
further than before, and the caller's finiteness check sees it either way.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._earth_kernels import RATE, normal_gravity_nb, radii_of_curvature_nb

NA = 9            # navigation states: position, velocity, attitude errors
NE = 6            # effective sensor errors: gyro (3), accelerometer (3)
LANES = 8         # working rows padded to a multiple of 8 doubles (one AVX-512 vector)
# reassociation and FMA contraction only: no nnan/ninf, so NaN and inf propagate
# (the callers check the result for finiteness)
# the propagation: contraction only, so the explicit partial sums are kept as written
_FASTMATH_PROP = {"contract"}


# --------------------------------------------------------------------------- error model F
@njit(cache=True)
def _sensor_state(c, ncore, i_mis):
    """Which effective sensor error the sensor state ``9 + c`` drives: ``(k, src)``.

    ``k``: 0-2 gyro error (x, y, z), 3-5 accelerometer error, -1 none (lever arm,
    latency); the weight ``s_c`` is 1 for ``src = -1`` (biases), else the component
    ``src`` of ``w_b`` (gyro) or ``f_b`` (accelerometer): the scale factors
    (``src`` = the axis) and the misalignments ``m_ab`` (``src = b``; order xy xz yx
    yz zx zy, 6 gyro then 6 accelerometer, from ``i_mis``).
    """
    if c < 6:
        return c, -1
    if ncore == 21 and c < 12:
        return c - 6, (c - 6) % 3
    m = NA + c - i_mis
    if i_mis >= 0 and 0 <= m < 12:
        p = m % 6
        a = p // 2
        b = p % 2
        if b >= a:
            b += 1
        return a + 3 * (m // 6), b
    return -1, -1


@njit(cache=True, inline="always")
def _sensor_weight(k, src, f_b, w_b):
    """The weight ``s_c`` of :func:`_sensor_state` for this interval's ``f_b``, ``w_b``."""
    if src < 0:
        return 1.0
    return w_b[src] if k < 3 else f_b[src]


@njit(cache=True)
def _sensor_diag(f, tau_g, tau_a):
    """Sensor diagonal ``f`` (n - 9,) of ``F``: ``-1/tau`` for the Gauss-Markov biases
    (``tau > 0``), else 0 (random constants and walks)."""
    for j in range(f.shape[0]):
        f[j] = 0.0
    if tau_g > 0:
        for i in range(3):
            f[i] = -1.0 / tau_g
    if tau_a > 0:
        for i in range(3):
            f[3 + i] = -1.0 / tau_a


@njit(cache=True)
def _fill_nav_block(F, lat, h, vn, ve, vd, q0, q1, q2, q3, fx, fy, fz):
    """``F[:9, :15] = [F_aa U]`` in place (the columns of the biases are those of ``U``).

    Navigator latitude, height, NED velocity, quaternion ``q_nb`` (normalised here) and
    the specific force ``f_b = (fx, fy, fz)`` of the interval, as scalars (no array
    views in the kernel loop). With ``f_n = C f_b``, ``w_in = w_ie + w_en``,
    ``E = 2 dw_ie/dr + dw_en/dr``, ``V = dw_en/dv`` (the :mod:`.error_model` notes)::

        dr' = F_rr dr + dv
        dv' = ([v x] E + dg/dr) dr + ([v x] V - [(2 w_ie + w_en) x]) dv + [f_n x] phi + C df
        phi' = (dw_ie/dr + dw_en/dr) dr + V dv - [w_in x] phi - C dw

    Written term by term in the order of the former 3x3-matrix form (the values are the
    same to the last bit).
    """
    nq = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    q0, q1, q2, q3 = q0 / nq, q1 / nq, q2 / nq, q3 / nq
    c00 = 1 - 2 * (q2 * q2 + q3 * q3)
    c01 = 2 * (q1 * q2 - q0 * q3)
    c02 = 2 * (q1 * q3 + q0 * q2)
    c10 = 2 * (q1 * q2 + q0 * q3)
    c11 = 1 - 2 * (q1 * q1 + q3 * q3)
    c12 = 2 * (q2 * q3 - q0 * q1)
    c20 = 2 * (q1 * q3 - q0 * q2)
    c21 = 2 * (q2 * q3 + q0 * q1)
    c22 = 1 - 2 * (q1 * q1 + q2 * q2)
    r_m, r_n = radii_of_curvature_nb(lat)
    rm, rn = r_m + h, r_n + h
    sl, cl = math.sin(lat), math.cos(lat)
    tl = sl / cl
    om = RATE
    # 2 w_ie + w_en (velocity rows) and w_in = w_ie + w_en (attitude rows); w_ie[1] = 0
    wie_n, wie_d = om * cl, -om * sl
    wen_n, wen_e, wen_d = ve / rn, -vn / rm, -ve * tl / rn
    wx, wy, wz = 2.0 * wie_n + wen_n, 0.0 + wen_e, 2.0 * wie_d + wen_d
    ax, ay, az = wie_n + wen_n, 0.0 + wen_e, wie_d + wen_d
    fn0 = c00 * fx + c01 * fy + c02 * fz
    fn1 = c10 * fx + c11 * fy + c12 * fz
    fn2 = c20 * fx + c21 * fy + c22 * fz
    # dw_ie/dr (nonzero: [0, 0], [2, 0]), dw_en/dr ([0, 2], [1, 2], [2, 0], [2, 2]),
    # V = dw_en/dv ([0, 1], [1, 0], [2, 1])
    die00, die20 = -om * sl / rm, -om * cl / rm
    dre02, dre12 = ve / rn ** 2, -vn / rm ** 2
    dre20, dre22 = -ve / (rn * cl ** 2) / rm, -ve * tl / rn ** 2
    v01, v10, v21 = 1.0 / rn, -1.0 / rm, -tl / rn
    e00, e20 = 2.0 * die00, 2.0 * die20 + dre20          # E = 2 dw_ie + dw_en (dr)
    # normal-gravity gradient by central differences (the navigator's gravity)
    g_h = (normal_gravity_nb(lat, h + 1.0) - normal_gravity_nb(lat, h - 1.0)) / 2
    dl = 1e-6
    g_lat = (normal_gravity_nb(lat + dl, h) - normal_gravity_nb(lat - dl, h)) / (2 * dl)
    for i in range(NA):
        for j in range(NA):
            F[i, j] = 0.0
    # position: F_rr, F_rv = I
    F[0, 0] = -vd / rm
    F[0, 2] = vn / rm
    F[1, 0] = ve * tl / rm
    F[1, 1] = -(vd / rn + vn * tl / rm)
    F[1, 2] = ve / rn
    F[0, 3] = 1.0
    F[1, 4] = 1.0
    F[2, 5] = 1.0
    # velocity: F_vr = [v x] E + dg, [v x] = [[0, -vd, ve], [vd, 0, -vn], [-ve, vn, 0]]
    F[3, 0] = ve * e20
    F[3, 2] = -vd * dre12 + ve * dre22
    F[4, 0] = vd * e00 - vn * e20
    F[4, 2] = vd * dre02 - vn * dre22
    F[5, 0] = -ve * e00 + g_lat / rm
    F[5, 2] = (-ve * dre02 + vn * dre12) - g_h
    # F_vv = [v x] V - [(2 w_ie + w_en) x]
    F[3, 3] = -vd * v10
    F[3, 4] = ve * v21 + wz
    F[3, 5] = -wy
    F[4, 3] = -wz
    F[4, 4] = vd * v01 - vn * v21
    F[4, 5] = wx
    F[5, 3] = vn * v10 + wy
    F[5, 4] = -ve * v01 - wx
    # F_vp = [f_n x]
    F[3, 7] = -fn2
    F[3, 8] = fn1
    F[4, 6] = fn2
    F[4, 8] = -fn0
    F[5, 6] = -fn1
    F[5, 7] = fn0
    # attitude: F_pr = dw_ie + dw_en (dr), F_pv = V, F_pp = -[w_in x]
    F[6, 0] = die00
    F[6, 2] = dre02
    F[7, 2] = dre12
    F[8, 0] = die20 + dre20
    F[8, 2] = dre22
    F[6, 4] = v01
    F[7, 3] = v10
    F[8, 4] = v21
    F[6, 7] = az
    F[6, 8] = -ay
    F[7, 6] = -az
    F[7, 8] = ax
    F[8, 6] = ay
    F[8, 7] = -ax
    # U: phi' -= C dw (columns 9-11, attitude rows), dv' += C df (12-14, velocity rows)
    c = ((c00, c01, c02), (c10, c11, c12), (c20, c21, c22))
    for i in range(NA):
        for k in range(NE):
            F[i, NA + k] = 0.0
    for i in range(3):
        for j in range(3):
            F[6 + i, NA + j] = -c[i][j]
            F[3 + i, NA + 3 + j] = c[i][j]


@njit(cache=True)
def _fill_F_nb(F, row, f_b, w_b, ncore, i_mis, tau_g, tau_a):
    """Phi-angle error model ``F`` (n, n) in place (:mod:`.error_model` notes):
    ``F = [[F_aa, U S], [0, diag(f)]]`` (module notes).

    ``ncore``: 15 or 21 (with scale factors); ``i_mis``: index of the first of the
    12 sensor-misalignment states (6 gyro, 6 accelerometer), -1 if absent; further
    states (lever arm, latency) are random constants that enter no row of ``F``.
    """
    n = F.shape[0]
    _fill_nav_block(F, row[1], row[3], row[4], row[5], row[6], row[7], row[8], row[9],
                    row[10], f_b[0], f_b[1], f_b[2])
    for c in range(NE, n - NA):              # beyond the biases: U[:, k_c] s_c
        k, src = _sensor_state(c, ncore, i_mis)
        for i in range(NA):
            F[i, NA + c] = 0.0
        if k >= 0:
            s = _sensor_weight(k, src, f_b, w_b)
            r0 = 6 if k < 3 else 3          # U's nonzero rows: attitude (gyro), velocity
            for i in range(r0, r0 + 3):
                F[i, NA + c] = F[i, NA + k] * s
    for i in range(NA, n):
        for j in range(n):
            F[i, j] = 0.0
    if tau_g > 0:
        for i in range(3):
            F[9 + i, 9 + i] = -1.0 / tau_g
    if tau_a > 0:
        for i in range(3):
            F[12 + i, 12 + i] = -1.0 / tau_a


# --------------------------------------------------------------------------- propagation
@njit(cache=True, inline="always")
def _dot3(C, i, m0, X, r0, j):
    """``C[i, m0:m0+3] . X[r0:r0+3, j]``: one 3-state block of a row-times-matrix product."""
    return C[i, m0] * X[r0, j] + C[i, m0 + 1] * X[r0 + 1, j] + C[i, m0 + 2] * X[r0 + 2, j]


@njit(cache=True, inline="always")
def _pad(n):
    """``n`` rounded up to a multiple of :data:`LANES`."""
    return (n + LANES - 1) // LANES * LANES


@njit(cache=True, inline="always")
def _phi_nav_rows(G, Eye, T, Y, YT):
    """``Y = [A X] = [I 0] + G T + F_aa G T^2/2`` (9, 15 + pad) and ``YT = Y^T``.

    ``G = [F_aa U]`` (:func:`_fill_nav_block`), ``Eye``: ``[I 0]``.
    """
    w = G.shape[1]
    h = 0.5 * T * T
    for i in range(NA):
        for j in range(w):
            s = (_dot3(G, i, 0, G, 0, j) + _dot3(G, i, 3, G, 3, j)) + _dot3(G, i, 6, G, 6, j)
            Y[i, j] = Eye[i, j] + G[i, j] * T + h * s
    for m in range(NA + NE):
        for i in range(NA):
            YT[m, i] = Y[i, m]


@njit(cache=True, inline="always")
def _gm_rows(G, f, h, Yg, YgT):
    """Gauss-Markov part of the bias columns of ``B``: ``Yg = U diag(f_bias) T^2/2`` (9, 6)."""
    for i in range(NA):
        for c in range(NE):
            v = h * f[c] * G[i, NA + c]
            Yg[i, c] = v
            YgT[c, i] = v


@njit(cache=True, inline="always")
def _nav_cov_rows(Y, Yg, gm, ks, wt, Q, R, M):
    """``M = [A B] Q = A Q_a + X R`` (9, n + pad), ``R = S Q_b`` (6, n + pad).

    ``R[k]``: the bias row of effective error ``k`` plus the rows of its scale-factor and
    misalignment states weighted by ``s_c`` (``ks``, ``wt``); with Gauss-Markov biases
    (``gm``) ``M += Yg Q_bias``.
    """
    n, w = Q.shape[0], Q.shape[1]
    for k in range(NE):
        for j in range(w):
            R[k, j] = Q[NA + k, j]
    for c in range(NE, n - NA):
        k = ks[c]
        if k >= 0:
            s = wt[c]
            for j in range(w):
                R[k, j] += s * Q[NA + c, j]
    for i in range(NA):
        for j in range(w):
            sa = (_dot3(Y, i, 0, Q, 0, j) + _dot3(Y, i, 3, Q, 3, j)) + _dot3(Y, i, 6, Q, 6, j)
            sb = _dot3(Y, i, 9, R, 0, j) + _dot3(Y, i, 12, R, 3, j)
            M[i, j] = sa + sb
    if gm:
        for i in range(NA):
            for j in range(w):
                M[i, j] += _dot3(Yg, i, 0, Q, NA, j) + _dot3(Yg, i, 3, Q, NA + 3, j)


@njit(cache=True, inline="always")
def _cov_update(YT, YgT, gm, ks, wt, d, M, Z, W, Q):
    """``Q <- Phi Q Phi^T`` in place from ``M = [A B] Q`` (module notes).

    ``Z = M_b S^T`` (9, 6); ``Q_aa = [M_a Z] [A X]^T (+ M_bias Yg^T)`` (upper triangle,
    mirrored), ``Q_ab = M_b diag(d)``, ``Q_bb = diag(d) Q_bb diag(d)`` (only with
    Gauss-Markov biases, ``gm``; else ``d = 1``).
    """
    n = Q.shape[0]
    nb = n - NA
    w = W.shape[1]
    if gm:
        for i in range(nb):
            di = d[i]
            for j in range(nb):
                Q[NA + i, NA + j] *= di * d[j]
    for i in range(NA):
        for j in range(nb):
            v = M[i, NA + j] * d[j]
            Q[i, NA + j] = v
            Q[NA + j, i] = v
    for i in range(NA):
        for k in range(NE):
            Z[i, k] = M[i, NA + k]
    for c in range(NE, nb):
        k = ks[c]
        if k >= 0:
            s = wt[c]
            for i in range(NA):
                Z[i, k] += s * M[i, NA + c]
    for i in range(NA):
        for j in range(w):
            sa = (_dot3(M, i, 0, YT, 0, j) + _dot3(M, i, 3, YT, 3, j)) + _dot3(M, i, 6, YT, 6, j)
            sb = _dot3(Z, i, 0, YT, 9, j) + _dot3(Z, i, 3, YT, 12, j)
            W[i, j] = sa + sb
        if gm:
            for j in range(w):
                W[i, j] += _dot3(M, i, NA, YgT, 0, j) + _dot3(M, i, NA + 3, YgT, 3, j)
    for i in range(NA):
        for j in range(i, NA):
            v = W[i, j]
            Q[i, j] = v
            Q[j, i] = v


@njit(cache=True, inline="always")
def _phi_tot_update(Y, G, f, ks, wt, h, d, B, M, Pw, Dt):
    """``Phi_tot <- Phi Phi_tot`` on its nav rows ``Pw`` (9, n + pad) and sensor diagonal
    ``Dt``: ``Pw <- A Pw + [0, B diag(Dt)]``, ``Dt <- d Dt``, with
    ``B[:, c] = (X[:, k_c] + f_c U[:, k_c] T^2/2) s_c`` (``M``: workspace)."""
    nb = B.shape[1]
    w = Pw.shape[1]
    for i in range(NA):
        for c in range(nb):
            k = ks[c]
            B[i, c] = (Y[i, NA + k] + h * f[c] * G[i, NA + k]) * wt[c] if k >= 0 else 0.0
    for i in range(NA):
        for j in range(w):
            M[i, j] = (_dot3(Y, i, 0, Pw, 0, j) + _dot3(Y, i, 3, Pw, 3, j)) + _dot3(Y, i, 6, Pw, 6, j)
        for c in range(nb):
            M[i, NA + c] += B[i, c] * Dt[c]
    for i in range(NA):
        for j in range(w):
            Pw[i, j] = M[i, j]
    for c in range(nb):
        Dt[c] *= d[c]


@njit(cache=True, fastmath=_FASTMATH_PROP)   # contraction only: NaN/inf propagate (checked)
def _propagate_nb(rows, f_b, w_b, dts, qdiag, ncore, i_mis, tau_g, tau_a, Phi_tot, Q_tot,
                  with_phi):
    """Accumulate ``Phi_tot``, ``Q_tot`` over intervals, in place (see the module notes).

    Per interval of length ``T = dts[k] > 0`` (others are skipped) at the navigator row
    ``rows[k]`` with ``f_b[k]``, ``w_b[k]``: ``Phi = I + F T + (F T)^2 / 2``,
    ``Q <- Phi (Q + D/2) Phi^T + D/2`` (``D = diag(qdiag) T``), ``Phi_tot <- Phi Phi_tot``.

    The recursion is linear in ``Q_tot``: entered with a covariance ``P`` instead
    of zeros it returns ``Phi_k P Phi_k^T + Q_k``, the prediction itself. With
    ``with_phi=False`` the product ``Phi_tot`` is not formed (the Kalman filter with a
    zero state needs only the covariance); ``Q_tot`` is the same either way.

    ``Phi = [[A, B], [0, diag(d)]]``: ``Y = [A X]`` (:func:`_phi_nav_rows`),
    ``M = [A B] (Q + D/2)`` (:func:`_nav_cov_rows`), then ``Q_aa``, ``Q_ab``, ``Q_bb``
    (:func:`_cov_update`), and ``Phi_tot`` (:func:`_phi_tot_update`), on zero-padded
    working copies. ``Phi_tot`` must enter with the same structure (the identity or a
    product of such ``Phi``): only its nav rows and sensor diagonal are read and written.
    """
    n = Phi_tot.shape[0]
    nb = n - NA
    w15, wn = _pad(NA + NE), _pad(n)
    G = np.zeros((NA, w15))
    Eye = np.zeros((NA, w15))
    for i in range(NA):
        Eye[i, i] = 1.0
    Y = np.zeros((NA, w15))
    YT = np.zeros((NA + NE, w15))
    Yg = np.zeros((NA, NE))
    YgT = np.zeros((NE, w15))
    Z = np.empty((NA, NE))
    W = np.empty((NA, w15))
    M = np.zeros((NA, wn))
    R = np.zeros((NE, wn))
    B = np.empty((NA, nb))
    Qw = np.zeros((n, wn))                    # working copies, rows padded with zeros
    for i in range(n):
        for j in range(n):
            Qw[i, j] = Q_tot[i, j]
    Pw = np.zeros((NA, wn))                   # Phi_tot: nav rows and sensor diagonal
    Dt = np.empty(nb)
    if with_phi:
        for i in range(NA):
            for j in range(n):
                Pw[i, j] = Phi_tot[i, j]
        for c in range(nb):
            Dt[c] = Phi_tot[NA + c, NA + c]
    f = np.empty(nb)
    d = np.ones(nb)
    wt = np.zeros(nb)
    ks = np.empty(nb, np.int64)
    srcs = np.empty(nb, np.int64)
    for c in range(nb):
        ks[c], srcs[c] = _sensor_state(c, ncore, i_mis)
    _sensor_diag(f, tau_g, tau_a)
    gm = tau_g > 0 or tau_a > 0
    for kk in range(dts.shape[0]):
        T = dts[kk]
        if T <= 0.0:
            continue
        _fill_nav_block(G, rows[kk, 1], rows[kk, 3], rows[kk, 4], rows[kk, 5], rows[kk, 6],
                        rows[kk, 7], rows[kk, 8], rows[kk, 9], rows[kk, 10],
                        f_b[kk, 0], f_b[kk, 1], f_b[kk, 2])
        for c in range(nb):
            k, src = ks[c], srcs[c]
            if k >= 0:
                wt[c] = 1.0 if src < 0 else (w_b[kk, src] if k < 3 else f_b[kk, src])
        h = 0.5 * T * T
        _phi_nav_rows(G, Eye, T, Y, YT)
        if gm:
            _gm_rows(G, f, h, Yg, YgT)
            for j in range(nb):
                d[j] = 1.0 + f[j] * T + h * f[j] * f[j]
        for i in range(n):
            Qw[i, i] += 0.5 * qdiag[i] * T
        _nav_cov_rows(Y, Yg, gm, ks, wt, Qw, R, M)
        _cov_update(YT, YgT, gm, ks, wt, d, M, Z, W, Qw)
        for i in range(n):
            Qw[i, i] += 0.5 * qdiag[i] * T
        if with_phi:
            _phi_tot_update(Y, G, f, ks, wt, h, d, B, M, Pw, Dt)
    for i in range(n):
        for j in range(n):
            Q_tot[i, j] = Qw[i, j]
    if with_phi:
        for i in range(NA):
            for j in range(n):
                Phi_tot[i, j] = Pw[i, j]
        for c in range(nb):
            Phi_tot[NA + c, NA + c] = Dt[c]


# --------------------------------------------------------------------------- intervals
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
        g0 = g1 = g2 = 0.0
        a0 = a1 = a2 = 0.0
        for k in range(a, b + 1):
            g0 += gi[k, 0]
            g1 += gi[k, 1]
            g2 += gi[k, 2]
            a0 += ai[k, 0]
            a1 += ai[k, 1]
            a2 += ai[k, 2]
        w_b[q, 0], w_b[q, 1], w_b[q, 2] = g0 / Tq, g1 / Tq, g2 / Tq
        f_b[q, 0], f_b[q, 1], f_b[q, 2] = a0 / Tq, a1 / Tq, a2 / Tq
        tend = tt[b + 1] + 1e-12
        while r + 1 < nout and out_t[r + 1] <= tend:
            r += 1
        if r >= 0:
            for c in range(11):
                rows[q, c] = out_rows[r, c]
        else:
            for c in range(11):
                rows[q, c] = last_row[c]
    return rows, f_b, w_b, T
