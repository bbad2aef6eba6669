r"""Numba kernels of the attitude update (private; see :mod:`strapdown.mechanization.attitude`).

Attitude of the body frame b relative to a reference frame r that rotates at the
constant rate ``w_ref = ω_ir^r`` over the update interval (r = NED: ``ω_in^n``;
r = inertial: 0). The body rate relative to inertial space over the interval is the
polynomial ``ω_ib^b(τ) = Σ_j poly[j] τ^j``, ``τ ∈ [0, h]``.

Representations (``rep``) and their kinematic equations (Savage, *Strapdown
Analytics* 2nd ed., sec. 3; Titterton & Weston sec. 3.6; thesis sec. 2.3):

``EULER = 0``, ``y = [roll, pitch, yaw]`` (``mat_rb = Rz(yaw) Ry(pitch) Rx(roll)``)
    with ``[p, q, r] = ω_rb^b = ω_ib^b - mat_rb^T ω_ir^r``:
    ``roll' = p + (q sin roll + r cos roll) tan pitch``,
    ``pitch' = q cos roll - r sin roll``,
    ``yaw' = (q sin roll + r cos roll) / cos pitch``; singular at ``|cos pitch| < 1e-6``
    at an evaluation or when pitch crosses ±90° within a step.
``DCM = 1``, ``y = mat_rb`` row-major (9)
    Poisson equation ``C' = C [ω_ib^b×] - [ω_ir^r×] C``; re-orthonormalized after each
    step by two iterations of ``C ← 1.5 C - 0.5 C Cᵀ C`` (polar decomposition).
``QUAT = 2``, ``y = q_rb`` (4)
    ``q' = ½ q ⊗ ω_ib^b - ½ ω_ir^r ⊗ q``; normalized after each step.
``ROTVEC = 3``, ``y = q_rb`` (4)
    Bortz equation for the body rotation vector over the interval, from φ(0) = 0,
    ``φ' = ω + ½ φ×ω + (1/φ²)(1 - φ sinφ / (2(1 - cosφ))) φ×(φ×ω)`` (Bortz 1971;
    Savage eq. 7.1.1-17; coefficient by series ``1/12 + φ²/720 + φ⁴/30240`` below
    φ = 0.01), then ``q_rb ← q(-ω_ir^r h) ⊗ q_rb ⊗ q(φ)``.

Methods (``method``): ids of :mod:`strapdown.mechanization.integrators`. Runge–Kutta
methods use the tableau ``tab_c, tab_a, tab_b`` (at most 4 stages); predictor–corrector
methods (7 ``pc2``, 8 ``abm3``, 9 ``abm4``) keep a derivative history in ``hist`` and
start with the passed tableau (``rk4``) until it holds enough nodes; 10 ``coning`` uses
``φ = ΣΔθ_m + (Σ k_i Δθ_i) × Δθ_N`` from the increments (ROTVEC only).

History layout (``hist``, shape (4, 9), row 0 the newest node, ``n_hist`` valid rows)
    EULER/DCM/QUAT: row j = derivative ``Z`` at node ``k-j`` (first n entries); for
    ``pc2`` row 1 holds the state ``y_{k-1}`` instead. ROTVEC: row j =
    ``[φ_j (3), ω_j (3), Z_j (3)]`` where ``φ_j`` is the rotation vector of the body at
    node j relative to the body at the start of the next call, so that the history stays
    valid across calls (it is re-based at the end of each call).

The per-step code works on tuples of scalars and allocates nothing.
"""
import numpy as np
from numba import njit

from strapdown._rotation_kernels import (mat_from_quat_nb, mat_from_rph_nb, quat_from_mat_nb,
                                         rph_from_mat_nb)
from strapdown._rotation_kernels import quat_from_rotvec_t as _q_from_rv
from strapdown._rotation_kernels import quat_mult_t as _qmul
from strapdown._rotation_kernels import rotvec_from_quat_t as _rv_from_q

REP_EULER, REP_DCM, REP_QUAT, REP_ROTVEC = 0, 1, 2, 3
M_EULER, M_MODIFIED_EULER, M_MIDPOINT, M_KUTTA3, M_HEUN3, M_RK4, M_RK38 = range(7)
M_PC2, M_ABM3, M_ABM4, M_CONING = 7, 8, 9, 10
#: Return code of attitude_update_nb at the Euler-angle singularity.
STATUS_SINGULAR = -1
#: Return code for an invalid representation / method combination.
STATUS_INVALID = -2
_COS_PITCH_MIN = 1e-6


# --------------------------------------------------------------------------- scalar helpers
@njit(cache=True)
def _rate(poly, tau):
    """ω(τ) = Σ_j poly[j] τ^j by Horner's rule."""
    d = poly.shape[0] - 1
    wx = poly[d, 0]
    wy = poly[d, 1]
    wz = poly[d, 2]
    for j in range(d - 1, -1, -1):
        wx = wx * tau + poly[j, 0]
        wy = wy * tau + poly[j, 1]
        wz = wz * tau + poly[j, 2]
    return wx, wy, wz


@njit(cache=True)
def _bortz_coef(p2):
    """(1/φ²)(1 - φ sinφ / (2(1 - cosφ))) = (1/φ²)(1 - (φ/2) cot(φ/2)); p2 = φ²."""
    if p2 < 1e-4:
        return 1.0 / 12.0 + p2 * (1.0 / 720.0 + p2 / 30240.0)
    p = np.sqrt(p2)
    h = 0.5 * p
    return (1.0 - h * np.cos(h) / np.sin(h)) / p2


@njit(cache=True)
def _z9():
    return (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


@njit(cache=True, inline='always')
def _row(a, j):
    return (a[j, 0], a[j, 1], a[j, 2], a[j, 3], a[j, 4], a[j, 5], a[j, 6], a[j, 7], a[j, 8])


@njit(cache=True, inline='always')
def _set_row(a, j, t):
    for i in range(9):
        a[j, i] = t[i]


@njit(cache=True)
def _comb(s, h, a0, k0, a1, k1, a2, k2, a3, k3):
    """s + h (a0 k0 + a1 k1 + a2 k2 + a3 k3) for 9-tuples."""
    return (s[0] + h * (a0 * k0[0] + a1 * k1[0] + a2 * k2[0] + a3 * k3[0]),
            s[1] + h * (a0 * k0[1] + a1 * k1[1] + a2 * k2[1] + a3 * k3[1]),
            s[2] + h * (a0 * k0[2] + a1 * k1[2] + a2 * k2[2] + a3 * k3[2]),
            s[3] + h * (a0 * k0[3] + a1 * k1[3] + a2 * k2[3] + a3 * k3[3]),
            s[4] + h * (a0 * k0[4] + a1 * k1[4] + a2 * k2[4] + a3 * k3[4]),
            s[5] + h * (a0 * k0[5] + a1 * k1[5] + a2 * k2[5] + a3 * k3[5]),
            s[6] + h * (a0 * k0[6] + a1 * k1[6] + a2 * k2[6] + a3 * k3[6]),
            s[7] + h * (a0 * k0[7] + a1 * k1[7] + a2 * k2[7] + a3 * k3[7]),
            s[8] + h * (a0 * k0[8] + a1 * k1[8] + a2 * k2[8] + a3 * k3[8]))


@njit(cache=True)
def _mm3(a, b):
    """Product of two row-major 3x3 matrices held as 9-tuples."""
    return (a[0] * b[0] + a[1] * b[3] + a[2] * b[6],
            a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
            a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
            a[3] * b[0] + a[4] * b[3] + a[5] * b[6],
            a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
            a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
            a[6] * b[0] + a[7] * b[3] + a[8] * b[6],
            a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
            a[6] * b[2] + a[7] * b[5] + a[8] * b[8])


@njit(cache=True)
def _orthonormalize(c):
    for _ in range(2):
        ct = (c[0], c[3], c[6], c[1], c[4], c[7], c[2], c[5], c[8])
        m = _mm3(c, _mm3(ct, c))
        c = (1.5 * c[0] - 0.5 * m[0], 1.5 * c[1] - 0.5 * m[1], 1.5 * c[2] - 0.5 * m[2],
             1.5 * c[3] - 0.5 * m[3], 1.5 * c[4] - 0.5 * m[4], 1.5 * c[5] - 0.5 * m[5],
             1.5 * c[6] - 0.5 * m[6], 1.5 * c[7] - 0.5 * m[7], 1.5 * c[8] - 0.5 * m[8])
    return c


@njit(cache=True)
def _normalize(rep, s):
    if rep == REP_QUAT:
        n = 1.0 / np.sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2] + s[3] * s[3])
        return (s[0] * n, s[1] * n, s[2] * n, s[3] * n, 0.0, 0.0, 0.0, 0.0, 0.0)
    if rep == REP_DCM:
        return _orthonormalize(s)
    return s


# --------------------------------------------------------------------------- derivatives
@njit(cache=True)
def _deriv(rep, s, wx, wy, wz, rx, ry, rz):
    """Right-hand side Z(s) of the kinematic equation of ``rep``; returns (Z, ok)."""
    if rep == REP_QUAT:
        q0, q1, q2, q3 = s[0], s[1], s[2], s[3]
        a0 = -q1 * wx - q2 * wy - q3 * wz
        a1 = q0 * wx + q2 * wz - q3 * wy
        a2 = q0 * wy - q1 * wz + q3 * wx
        a3 = q0 * wz + q1 * wy - q2 * wx
        b0 = -rx * q1 - ry * q2 - rz * q3
        b1 = rx * q0 + ry * q3 - rz * q2
        b2 = ry * q0 + rz * q1 - rx * q3
        b3 = rz * q0 + rx * q2 - ry * q1
        return (0.5 * (a0 - b0), 0.5 * (a1 - b1), 0.5 * (a2 - b2), 0.5 * (a3 - b3),
                0.0, 0.0, 0.0, 0.0, 0.0), True
    if rep == REP_ROTVEC:
        px, py, pz = s[0], s[1], s[2]
        cx = py * wz - pz * wy
        cy = pz * wx - px * wz
        cz = px * wy - py * wx
        ccx = py * cz - pz * cy
        ccy = pz * cx - px * cz
        ccz = px * cy - py * cx
        f = _bortz_coef(px * px + py * py + pz * pz)
        return (wx + 0.5 * cx + f * ccx, wy + 0.5 * cy + f * ccy, wz + 0.5 * cz + f * ccz,
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0), True
    if rep == REP_DCM:
        # C [w x]: row i -> row_i x w ; [r x] C: column j -> r x col_j
        out0 = s[1] * wz - s[2] * wy - (ry * s[6] - rz * s[3])
        out1 = s[2] * wx - s[0] * wz - (ry * s[7] - rz * s[4])
        out2 = s[0] * wy - s[1] * wx - (ry * s[8] - rz * s[5])
        out3 = s[4] * wz - s[5] * wy - (rz * s[0] - rx * s[6])
        out4 = s[5] * wx - s[3] * wz - (rz * s[1] - rx * s[7])
        out5 = s[3] * wy - s[4] * wx - (rz * s[2] - rx * s[8])
        out6 = s[7] * wz - s[8] * wy - (rx * s[3] - ry * s[0])
        out7 = s[8] * wx - s[6] * wz - (rx * s[4] - ry * s[1])
        out8 = s[6] * wy - s[7] * wx - (rx * s[5] - ry * s[2])
        return (out0, out1, out2, out3, out4, out5, out6, out7, out8), True
    # REP_EULER
    sr, cr = np.sin(s[0]), np.cos(s[0])
    sp, cp = np.sin(s[1]), np.cos(s[1])
    if abs(cp) < _COS_PITCH_MIN:
        return _z9(), False
    p, q, r = wx, wy, wz
    if rx != 0.0 or ry != 0.0 or rz != 0.0:
        sh, ch = np.sin(s[2]), np.cos(s[2])
        # mat_rb^T w_ref, mat_rb = Rz(yaw) Ry(pitch) Rx(roll)
        p -= cp * ch * rx + cp * sh * ry - sp * rz
        q -= (-cr * sh + sr * sp * ch) * rx + (cr * ch + sr * sp * sh) * ry + sr * cp * rz
        r -= (sr * sh + cr * sp * ch) * rx + (-sr * ch + cr * sp * sh) * ry + cr * cp * rz
    u = q * sr + r * cr
    return (p + u * sp / cp, q * cr - r * sr, u / cp, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), True


# --------------------------------------------------------------------------- steps
@njit(cache=True)
def _rk_step(rep, s, k1, t0, hs, poly, rx, ry, rz, tab_c, tab_a, tab_b):
    """One explicit Runge–Kutta step (<= 4 stages) from s with k1 = Z(t0, s) given."""
    ns = tab_b.shape[0]
    z = _z9()
    k2 = z
    k3 = z
    k4 = z
    if ns >= 2:
        y2 = _comb(s, hs, tab_a[1, 0], k1, 0.0, z, 0.0, z, 0.0, z)
        wx, wy, wz = _rate(poly, t0 + tab_c[1] * hs)
        k2, ok = _deriv(rep, y2, wx, wy, wz, rx, ry, rz)
        if not ok:
            return s, False
    if ns >= 3:
        y3 = _comb(s, hs, tab_a[2, 0], k1, tab_a[2, 1], k2, 0.0, z, 0.0, z)
        wx, wy, wz = _rate(poly, t0 + tab_c[2] * hs)
        k3, ok = _deriv(rep, y3, wx, wy, wz, rx, ry, rz)
        if not ok:
            return s, False
    if ns >= 4:
        y4 = _comb(s, hs, tab_a[3, 0], k1, tab_a[3, 1], k2, tab_a[3, 2], k3, 0.0, z)
        wx, wy, wz = _rate(poly, t0 + tab_c[3] * hs)
        k4, ok = _deriv(rep, y4, wx, wy, wz, rx, ry, rz)
        if not ok:
            return s, False
    b1 = tab_b[0]
    b2 = tab_b[1] if ns >= 2 else 0.0
    b3 = tab_b[2] if ns >= 3 else 0.0
    b4 = tab_b[3] if ns >= 4 else 0.0
    return _comb(s, hs, b1, k1, b2, k2, b3, k3, b4, k4), True


@njit(cache=True)
def _zcols(rep, t):
    """Derivative part of a history row."""
    if rep == REP_ROTVEC:
        return (t[6], t[7], t[8], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    return t


@njit(cache=True)
def _apply_rotvec(y, px, py, pz, rx, ry, rz, h):
    """q_rb <- q(-w_ref h) ⊗ q_rb ⊗ q(φ), normalized, in y[0:4]."""
    e0, e1, e2, e3 = _q_from_rv(px, py, pz)
    a0, a1, a2, a3 = _qmul(y[0], y[1], y[2], y[3], e0, e1, e2, e3)
    if rx != 0.0 or ry != 0.0 or rz != 0.0:
        r0, r1, r2, r3 = _q_from_rv(-rx * h, -ry * h, -rz * h)
        a0, a1, a2, a3 = _qmul(r0, r1, r2, r3, a0, a1, a2, a3)
    n = 1.0 / np.sqrt(a0 * a0 + a1 * a1 + a2 * a2 + a3 * a3)
    y[0] = a0 * n
    y[1] = a1 * n
    y[2] = a2 * n
    y[3] = a3 * n


@njit(cache=True)
def attitude_update_nb(rep, method, y, hist, n_hist, poly, dtheta, coeffs, w_ref, h, n_sub,
                       tab_c, tab_a, tab_b):
    """Advance the attitude state ``y`` in place over one update interval ``h``.

    Parameters
    ----------
    rep : int
        0 EULER, 1 DCM, 2 QUAT, 3 ROTVEC.
    method : int
        Method id (0-6 Runge–Kutta by tableau, 7 pc2, 8 abm3, 9 abm4, 10 coning).
    y : float64[9]
        State (first 3/9/4/4 entries used), updated in place.
    hist : float64[4, 9]
        Predictor–corrector history (module docstring), updated in place.
    n_hist : int
        Number of valid history rows; 0 to (re)start.
    poly : float64[deg+1, 3]
        ``ω_ib^b(τ) = Σ_j poly[j] τ^j`` [rad/s], τ ∈ [0, h].
    dtheta : float64[N, 3]
        Angle increments of the N sub-intervals (method ``coning`` only).
    coeffs : float64[N-1]
        Coning coefficients ``k_i`` (method ``coning`` only).
    w_ref : float64[3]
        ``ω_ir^r`` [rad/s], constant over the interval.
    h : float
        Update interval [s].
    n_sub : int
        Integration sub-steps per interval (step ``h / n_sub``).
    tab_c, tab_a, tab_b : float64 arrays
        Runge–Kutta tableau (start-up tableau for predictor–correctors).

    Returns
    -------
    int
        New ``n_hist`` (>= 0), -1 at the Euler-angle singularity (``|cos pitch| < 1e-6``
        or pitch crossing ±90° within a step; ``y`` then holds the state at the start of
        the failed sub-step), -2 for ``coning`` with a
        representation other than ROTVEC.
    """
    rx, ry, rz = w_ref[0], w_ref[1], w_ref[2]
    if method == M_CONING:
        if rep != REP_ROTVEC:
            return STATUS_INVALID
        nn = dtheta.shape[0]
        px = 0.0
        py = 0.0
        pz = 0.0
        for m in range(nn):
            px += dtheta[m, 0]
            py += dtheta[m, 1]
            pz += dtheta[m, 2]
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for i in range(min(nn - 1, coeffs.shape[0])):
            sx += coeffs[i] * dtheta[i, 0]
            sy += coeffs[i] * dtheta[i, 1]
            sz += coeffs[i] * dtheta[i, 2]
        lx, ly, lz = dtheta[nn - 1, 0], dtheta[nn - 1, 1], dtheta[nn - 1, 2]
        px += sy * lz - sz * ly
        py += sz * lx - sx * lz
        pz += sx * ly - sy * lx
        _apply_rotvec(y, px, py, pz, rx, ry, rz, h)
        return 0

    hs = h / n_sub
    if rep == REP_ROTVEC:
        s = _z9()
    else:
        s = (y[0], y[1], y[2], y[3], y[4], y[5], y[6], y[7], y[8])
    is_pc = method >= M_PC2
    need = 2 if method == M_PC2 else (3 if method == M_ABM3 else 4)
    if is_pc:
        wx, wy, wz = _rate(poly, 0.0)
        z0, ok = _deriv(rep, s, wx, wy, wz, rx, ry, rz)
        if not ok:
            return STATUS_SINGULAR
        if n_hist < 1:
            n_hist = 1
        if rep == REP_ROTVEC:
            hist[0, 0] = 0.0
            hist[0, 1] = 0.0
            hist[0, 2] = 0.0
            hist[0, 3] = wx
            hist[0, 4] = wy
            hist[0, 5] = wz
            hist[0, 6] = z0[0]
            hist[0, 7] = z0[1]
            hist[0, 8] = z0[2]
        else:
            _set_row(hist, 0, z0)

    for step in range(n_sub):
        t0 = step * hs
        if is_pc:
            k1 = _zcols(rep, _row(hist, 0))
        else:
            wx, wy, wz = _rate(poly, t0)
            k1, ok = _deriv(rep, s, wx, wy, wz, rx, ry, rz)
            if not ok:
                _store(rep, y, s, step)
                return STATUS_SINGULAR
        if is_pc and n_hist >= need:
            z = _z9()
            if method == M_PC2:
                r1 = _row(hist, 1)
                yp = _comb(r1, 2.0 * hs, 1.0, k1, 0.0, z, 0.0, z, 0.0, z)
                if rep == REP_ROTVEC:
                    yp = (yp[0], yp[1], yp[2], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            elif method == M_ABM3:
                z1 = _zcols(rep, _row(hist, 1))
                z2 = _zcols(rep, _row(hist, 2))
                yp = _comb(s, hs / 12.0, 23.0, k1, -16.0, z1, 5.0, z2, 0.0, z)
            else:
                z1 = _zcols(rep, _row(hist, 1))
                z2 = _zcols(rep, _row(hist, 2))
                z3 = _zcols(rep, _row(hist, 3))
                yp = _comb(s, hs / 24.0, 55.0, k1, -59.0, z1, 37.0, z2, -9.0, z3)
            wx, wy, wz = _rate(poly, t0 + hs)
            zp, ok = _deriv(rep, yp, wx, wy, wz, rx, ry, rz)
            if not ok:
                _store(rep, y, s, step)
                return STATUS_SINGULAR
            if method == M_PC2:
                s_new = _comb(s, 0.5 * hs, 1.0, zp, 1.0, k1, 0.0, z, 0.0, z)
            elif method == M_ABM3:
                s_new = _comb(s, hs / 12.0, 5.0, zp, 8.0, k1, -1.0, z1, 0.0, z)
            else:
                s_new = _comb(s, hs / 24.0, 9.0, zp, 19.0, k1, -5.0, z1, 1.0, z2)
        else:
            s_new, ok = _rk_step(rep, s, k1, t0, hs, poly, rx, ry, rz, tab_c, tab_a, tab_b)
            if not ok:
                _store(rep, y, s, step)
                return STATUS_SINGULAR
        s_new = _normalize(rep, s_new)
        if rep == REP_EULER and np.cos(s[1]) * np.cos(s_new[1]) <= 0.0:
            # pitch crossed +-90 deg within the step: the Euler angles went through the
            # singularity (their rates are unbounded there)
            _store(rep, y, s, step)
            return STATUS_SINGULAR
        if is_pc:
            wx, wy, wz = _rate(poly, t0 + hs)
            last = step == n_sub - 1
            if last:
                zn = _z9()
            else:
                zn, ok = _deriv(rep, s_new, wx, wy, wz, rx, ry, rz)
                if not ok:
                    _store(rep, y, s_new, step + 1)
                    return STATUS_SINGULAR
            if rep == REP_ROTVEC:
                for j in range(3, 0, -1):
                    for i in range(9):
                        hist[j, i] = hist[j - 1, i]
                hist[0, 0] = s_new[0]
                hist[0, 1] = s_new[1]
                hist[0, 2] = s_new[2]
                hist[0, 3] = wx
                hist[0, 4] = wy
                hist[0, 5] = wz
                hist[0, 6] = zn[0]
                hist[0, 7] = zn[1]
                hist[0, 8] = zn[2]
            elif method == M_PC2:
                _set_row(hist, 1, s)
                _set_row(hist, 0, zn)
            else:
                for j in range(3, 0, -1):
                    for i in range(9):
                        hist[j, i] = hist[j - 1, i]
                _set_row(hist, 0, zn)
            n_hist = min(n_hist + 1, 4)
        s = s_new

    if rep == REP_ROTVEC:
        px, py, pz = s[0], s[1], s[2]
        if is_pc:
            _rebase(rep, hist, n_hist, px, py, pz)
        _apply_rotvec(y, px, py, pz, rx, ry, rz, h)
    else:
        for i in range(9):
            y[i] = s[i]
    return n_hist if is_pc else 0


@njit(cache=True)
def _store(rep, y, s, step):
    """On failure: write the last good state (EULER/DCM/QUAT) back to y."""
    if rep != REP_ROTVEC:
        for i in range(9):
            y[i] = s[i]


@njit(cache=True)
def _rebase(rep, hist, n_hist, px, py, pz):
    """Re-express the ROTVEC history relative to the body at the end of the interval.

    ``rep`` is ``REP_ROTVEC`` (the only caller's branch): passed on to :func:`_deriv` as the
    run-time integer, so that ``_deriv`` is compiled once, not a second time for the
    literal constant."""
    e0, e1, e2, e3 = _q_from_rv(px, py, pz)
    hist[0, 0] = 0.0
    hist[0, 1] = 0.0
    hist[0, 2] = 0.0
    for j in range(1, n_hist):
        a0, a1, a2, a3 = _q_from_rv(hist[j, 0], hist[j, 1], hist[j, 2])
        b0, b1, b2, b3 = _qmul(e0, -e1, -e2, -e3, a0, a1, a2, a3)
        qx, qy, qz = _rv_from_q(b0, b1, b2, b3)
        s = (qx, qy, qz, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        zj, ok = _deriv(rep, s, hist[j, 3], hist[j, 4], hist[j, 5], 0.0, 0.0, 0.0)
        hist[j, 0] = qx
        hist[j, 1] = qy
        hist[j, 2] = qz
        hist[j, 6] = zj[0]
        hist[j, 7] = zj[1]
        hist[j, 8] = zj[2]


# --------------------------------------------------------------------------- conversions
@njit(cache=True)
def y_from_quat_nb(rep, q, y):
    """Fill the state ``y`` (9,) of representation ``rep`` from the unit quaternion ``q_rb``."""
    for i in range(9):
        y[i] = 0.0
    n = np.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    if rep == REP_QUAT or rep == REP_ROTVEC:
        for i in range(4):
            y[i] = q[i] / n
    elif rep == REP_DCM:
        qq = np.empty(4)
        for i in range(4):
            qq[i] = q[i] / n
        m = mat_from_quat_nb(qq)
        for i in range(3):
            for j in range(3):
                y[3 * i + j] = m[i, j]
    else:
        qq = np.empty(4)
        for i in range(4):
            qq[i] = q[i] / n
        roll, pitch, yaw = rph_from_mat_nb(mat_from_quat_nb(qq))
        y[0] = roll
        y[1] = pitch
        y[2] = yaw


@njit(cache=True)
def quat_from_y_nb(rep, y):
    """Unit quaternion ``q_rb`` (w >= 0) of the state ``y`` of representation ``rep``."""
    if rep == REP_QUAT or rep == REP_ROTVEC:
        n = np.sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2] + y[3] * y[3])
        sg = 1.0 if y[0] >= 0.0 else -1.0
        q = np.empty(4)
        for i in range(4):
            q[i] = sg * y[i] / n
        return q
    if rep == REP_DCM:
        m = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                m[i, j] = y[3 * i + j]
        return quat_from_mat_nb(m)
    return quat_from_mat_nb(mat_from_rph_nb(y[0], y[1], y[2]))


@njit(cache=True)
def poly_from_data_nb(mat, data, poly):
    """``poly = mat @ data`` without allocation (mat (m, k), data (k, 3), poly (m, 3))."""
    for j in range(mat.shape[0]):
        a0 = 0.0
        a1 = 0.0
        a2 = 0.0
        for m in range(mat.shape[1]):
            c = mat[j, m]
            a0 += c * data[m, 0]
            a1 += c * data[m, 1]
            a2 += c * data[m, 2]
        poly[j, 0] = a0
        poly[j, 1] = a1
        poly[j, 2] = a2


# --------------------------------------------------------------------------- driver
@njit(cache=True)
def integrate_loop_nb(rep, method, y, hist, n_hist, polys, dthetas, coeffs, w_ref, h, n_sub,
                      tab_c, tab_a, tab_b, q_out):
    """Run ``attitude_update_nb`` over ``polys.shape[0]`` intervals; ``q_out[k]`` is
    ``q_rb`` after update k. Returns ``(n_hist, k_fail)`` with ``k_fail = -1`` when all
    updates succeeded, otherwise the index of the failed update."""
    n_upd = polys.shape[0]
    for k in range(n_upd):
        st = attitude_update_nb(rep, method, y, hist, n_hist, polys[k], dthetas[k], coeffs,
                                w_ref, h, n_sub, tab_c, tab_a, tab_b)
        if st < 0:
            return n_hist, k
        n_hist = st
        q = quat_from_y_nb(rep, y)
        for i in range(4):
            q_out[k, i] = q[i]
    return n_hist, -1
