"""Numba kernels of :mod:`strapdown.motion.profile` (model evaluation, position
integration, exact ideal IMU synthesis).

A compiled profile is a set of contiguous float64/int64 arrays:

``pt`` (P + 1,)
    Piece boundaries [s]. Inside a piece every channel is one polynomial.
``pc`` (P, NCH, NCOEF)
    Channel polynomials in ``x = (t - pt[k]) / (pt[k+1] - pt[k])`` in [0, 1]:
    horizontal speed ``u``, track heading ``psi`` (its derivative is the turn
    rate), vertical speed ``w`` (up), roll and pitch manoeuvre angles.
``pev`` (P, MAX_EV) int64, ``ev`` (E, EV_SIZE)
    Vibration events active in each piece (-1: none) and their parameters.
``opt`` (2,)
    ``[coordinated bank (1.0 or 0.0), g used for the bank angle]``.
``ct`` (C + 1,), ``cs`` (C, 3), ``cc`` (C, 3, NCHEB), ``cn`` (C, 3) int64
    Position cells (inside pieces): start values (lat, lon, alt) and
    Chebyshev coefficients (in ``2 (t - ct[c]) / (ct[c+1] - ct[c]) - 1``) of
    the change from the start value; only the first ``cn[c, j]`` coefficients
    are summed (the others are below 1e-3 ulp of the value, most are zero).

Evaluation cost. The kernels evaluate the model at single times (no Python per
sample; :func:`increments` in parallel over blocks of samples, the others serial,
which compiles faster); the IMU kernels spend their time per quadrature node (2 to
8 per sample) in the trigonometric functions. So:

- sines and cosines of the attitude angles and the bank and flight-path angles
  are memoized in the scratch array (:func:`_sincos`): recomputed only when the
  angle changes, so constant roll, pitch or heading (cruise, steady turns,
  climbs) costs nothing, with bit-identical results;
- the latitude's sine and cosine come from those of the cell's start latitude
  and the Taylor series of the small change (:func:`_sincos_near`; within an ulp);
- :func:`_kin` reads the current piece from a record in the scratch array
  (:func:`load_piece`) instead of taking the model arrays: a call with two
  arguments, not some fifty (numba passes each array as its fields), and
  :func:`_imu_at` is inlined;
- the Chebyshev sums stop at ``cn`` terms;
- the blocks are visited in a scattered order (:func:`spread_stride`) so that
  the threads share the expensive (vibration) parts of a flight.

Equations (Savage, *Strapdown Analytics* 2nd ed., sec. 4.1-4.4; Groves 2nd ed.,
eq. 2.111, 5.44, 5.54) are given in :mod:`strapdown.motion.profile`.
"""
import numpy as np
from numba import njit, prange

from .._earth_kernels import A, E2, F, GE, GM, J2, K_SOMIGLIANA, M_RATIO, RATE

NCH = 5
NCOEF = 7
CH_U, CH_PSI, CH_W, CH_PHI, CH_THE = 0, 1, 2, 3, 4
MAX_EV = 3
EV_SIZE = 16
EV_T0, EV_T1, EV_RAMP, EV_OMEGA, EV_ANG, EV_ANG_PH, EV_LIN, EV_LIN_PH = 0, 1, 2, 3, 4, 7, 10, 13
OPT_COORDINATED, OPT_G = 0, 1
GRAV_SOMIGLIANA, GRAV_J2 = 0, 1
# scratch array of _kin (see scratch()): outputs v_n (0:3), dv_n/dt (3:6), mat_nb row-major
# (6:15), w_nb_b (15:18), roll, pitch, yaw (18:21); memo (21:38): argument(s) then value(s)
# for roll, pitch, yaw, the bank angle, the flight-path angle and the latitude at the
# start of the cell (_imu_at); the record of the current piece (load_piece): its index,
# start time, 1 / length, the options, the number of vibration events, the channel
# coefficients and the events' parameters
MEMO_ROLL, MEMO_PITCH, MEMO_YAW, MEMO_BANK, MEMO_FPA, MEMO_LAT = 21, 24, 27, 30, 32, 35
REC_K, REC_T0, REC_IL, REC_COORD, REC_G, REC_NEV = 38, 39, 40, 41, 42, 43
REC_PC = 44                              # NCH * NCOEF coefficients, channel-major
REC_EV = REC_PC + NCH * NCOEF            # MAX_EV * EV_SIZE event parameters
SCRATCH = REC_EV + MAX_EV * EV_SIZE
NEAR = 1e-3    # |d| [rad] up to which _sincos_near uses the Taylor series of sin d, cos d
NAV_COLS = 13  # lat, lon [deg], alt, VN, VE, VD, roll, pitch, heading [deg], q_nb (4)
BLOCK = 4096   # samples per parallel work item
_R2D = 180.0 / np.pi  # as numpy's degrees()


@njit(cache=True, inline="always")
def _poly(s, ch, x):
    """Value, first and second x-derivative of channel ``ch`` of the piece record in the
    scratch ``s`` (Horner)."""
    o = REC_PC + ch * NCOEF
    p = s[o + NCOEF - 1]
    d = 0.0
    e = 0.0
    for j in range(NCOEF - 2, -1, -1):
        e = e * x + d
        d = d * x + p
        p = p * x + s[o + j]
    return p, d, 2.0 * e


@njit(cache=True, inline="always")
def _smooth(y):
    """Quintic smoothstep ``s(y) = 10 y^3 - 15 y^4 + 6 y^5`` and ``s'(y)`` on [0, 1]."""
    if y <= 0.0:
        return 0.0, 0.0
    if y >= 1.0:
        return 1.0, 0.0
    y2 = y * y
    return y2 * y * (10.0 + y * (-15.0 + 6.0 * y)), 30.0 * y2 * (1.0 - y) * (1.0 - y)


@njit(cache=True, inline="always")
def find(edges, t):
    """Index ``k`` with ``edges[k] <= t < edges[k+1]``, clipped to ``[0, len - 2]``."""
    k = np.searchsorted(edges, t, side="right") - 1
    if k < 0:
        k = 0
    if k > edges.shape[0] - 2:
        k = edges.shape[0] - 2
    return k


@njit(cache=True, inline="always")
def find_from(edges, t, k):
    """:func:`find` with the guess ``k`` (the same result; no search when it is right)."""
    last = edges.shape[0] - 2
    if (k == 0 or edges[k] <= t) and (k == last or t < edges[k + 1]):
        return k
    return find(edges, t)


@njit(cache=True)
def step_range(t):
    """Shortest and longest step ``t[i+1] - t[i]`` (``inf, 0`` for fewer than two times)."""
    lo = np.inf
    hi = 0.0
    for i in range(t.shape[0] - 1):
        d = t[i + 1] - t[i]
        if d < lo:
            lo = d
        if d > hi:
            hi = d
    return lo, hi


@njit(cache=True)
def spread_stride(n):
    """Stride ``q`` coprime with ``n`` near ``0.618 n``: ``(i * q) % n`` is a bijection of
    ``range(n)`` that scatters consecutive ``i``. The kernels visit their blocks in this
    order, so that the contiguous share of the blocks that the static schedule of
    ``prange`` gives each thread spans the whole flight (blocks of vibration cost about
    three times more nodes than the others)."""
    q = max(1, int(0.6180339887498949 * n))
    while True:
        a, b = q, n
        while b:
            a, b = b, a % b
        if a == 1:
            return q
        q += 1


@njit(cache=True)
def scratch():
    """Scratch array of :func:`_kin` with an empty memo (NaN arguments) and no piece."""
    s = np.empty(SCRATCH)
    s[:] = np.nan
    s[REC_K] = -1.0
    return s


@njit(cache=True, inline="always")
def load_piece(k, pt, pc, pev, ev, opt, s):
    """Copy what :func:`_kin` needs of piece ``k`` into the scratch ``s`` (unless it is
    there): a few scalars to pass instead of the model arrays."""
    if s[REC_K] == k:
        return
    s[REC_K] = k
    s[REC_T0] = pt[k]
    s[REC_IL] = 1.0 / (pt[k + 1] - pt[k])
    s[REC_COORD] = opt[OPT_COORDINATED]
    s[REC_G] = opt[OPT_G]
    for ch in range(NCH):
        for j in range(NCOEF):
            s[REC_PC + ch * NCOEF + j] = pc[k, ch, j]
    n = 0
    for j in range(MAX_EV):
        e = pev[k, j]
        if e < 0:
            break
        for m in range(EV_SIZE):
            s[REC_EV + j * EV_SIZE + m] = ev[e, m]
        n += 1
    s[REC_NEV] = n


@njit(cache=True, inline="always")
def _sincos(a, s, j):
    """``sin(a), cos(a)``, memoized in ``s[j:j+3]`` (argument, sine, cosine)."""
    if a != s[j]:
        s[j] = a
        s[j + 1] = np.sin(a)
        s[j + 2] = np.cos(a)
    return s[j + 1], s[j + 2]


@njit(cache=True, inline="always")
def _sincos_near(a, d, s, j):
    """``sin(a + d), cos(a + d)`` for a small ``d``, with ``sin a, cos a`` memoized in
    ``s[j:j+3]``: the angle-sum formulas with the Taylor series of ``sin d`` and
    ``cos d - 1`` (truncation below 3e-25 for ``|d| <= NEAR``; beyond, ``sin``, ``cos``
    of ``a + d``). One sine-cosine per cell instead of one per point."""
    if abs(d) > NEAR:
        return np.sin(a + d), np.cos(a + d)
    sa, ca = _sincos(a, s, j)
    d2 = d * d
    sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0))
    cm = -0.5 * d2 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0))
    return sa + (sa * cm + ca * sd), ca + (ca * cm - sa * sd)


@njit(cache=True)
def _kin(t, s):
    """Kinematics at ``t`` in the piece loaded in ``s`` (:func:`load_piece`): NED velocity
    and its rate, attitude, body rate, into ``s`` (layout above)."""
    il = s[REC_IL]
    x = (t - s[REC_T0]) * il
    u, du, _ = _poly(s, CH_U, x)
    psi, r, ddpsi = _poly(s, CH_PSI, x)
    w, dw, _ = _poly(s, CH_W, x)
    phm, dphm, _ = _poly(s, CH_PHI, x)
    thm, dthm, _ = _poly(s, CH_THE, x)
    du *= il
    r *= il
    dr = ddpsi * il * il
    dw *= il
    dphm *= il
    dthm *= il
    # roll: coordinated bank atan(u r / g) plus the manoeuvre angle
    if s[REC_COORD] > 0.0:
        g = s[REC_G]
        q = u * r / g
        if q != s[MEMO_BANK]:
            s[MEMO_BANK] = q
            s[MEMO_BANK + 1] = np.arctan(q) if q != 0.0 else 0.0
        phi = s[MEMO_BANK + 1] + phm
        dphi = (du * r + u * dr) / (g * (1.0 + q * q)) + dphm
    else:
        phi = phm
        dphi = dphm
    # pitch: flight-path angle atan2(w, u) plus the manoeuvre angle
    uw = u * u + w * w
    if uw > 0.0:
        if w != s[MEMO_FPA] or u != s[MEMO_FPA + 1]:
            s[MEMO_FPA] = w
            s[MEMO_FPA + 1] = u
            s[MEMO_FPA + 2] = np.arctan2(w, u) if w != 0.0 else 0.0
        th = s[MEMO_FPA + 2] + thm
        dth = (dw * u - w * du) / uw + dthm
    else:
        th = thm
        dth = dthm
    yaw = psi
    dyaw = r
    n0 = n1 = n2 = 0.0
    m0 = m1 = m2 = 0.0
    lin = False
    for j in range(int(s[REC_NEV])):
        e = REC_EV + j * EV_SIZE
        tau = t - s[e + EV_T0]
        dur = s[e + EV_T1] - s[e + EV_T0]
        ramp = s[e + EV_RAMP]
        if tau < ramp:
            env, denv = _smooth(tau / ramp)
            denv /= ramp
        elif tau > dur - ramp:
            env, denv = _smooth((dur - tau) / ramp)
            denv = -denv / ramp
        else:
            env, denv = 1.0, 0.0
        om = s[e + EV_OMEGA]
        for a in range(3):
            amp = s[e + EV_ANG + a]
            if amp != 0.0:
                arg = om * tau + s[e + EV_ANG_PH + a]
                sa, ca = np.sin(arg), np.cos(arg)
                ang = amp * env * sa
                rate = amp * (denv * sa + env * om * ca)
                if a == 0:
                    phi += ang
                    dphi += rate
                elif a == 1:
                    th += ang
                    dth += rate
                else:
                    yaw += ang
                    dyaw += rate
            amp = s[e + EV_LIN + a]
            if amp != 0.0:
                lin = True
                arg = om * tau + s[e + EV_LIN_PH + a]
                sa, ca = np.sin(arg), np.cos(arg)
                # velocity -(B/W) env cos(arg): acceleration B env sin(arg) + ramp term
                nv = -(amp / om) * env * ca
                nd = -(amp / om) * denv * ca + amp * env * sa
                if a == 0:
                    n0 += nv
                    m0 += nd
                elif a == 1:
                    n1 += nv
                    m1 += nd
                else:
                    n2 += nv
                    m2 += nd
    sf, cf = _sincos(phi, s, MEMO_ROLL)
    st, ct = _sincos(th, s, MEMO_PITCH)
    sy, cy = _sincos(yaw, s, MEMO_YAW)
    # mat_nb = Rz(yaw) Ry(pitch) Rx(roll)
    c00 = ct * cy
    c01 = -cf * sy + sf * st * cy
    c02 = sf * sy + cf * st * cy
    c10 = ct * sy
    c11 = cf * cy + sf * st * sy
    c12 = -sf * cy + cf * st * sy
    c20 = -st
    c21 = sf * ct
    c22 = cf * ct
    # body rate from Euler-angle rates (Titterton & Weston eq. 3.52)
    w0 = dphi - dyaw * st
    w1 = dth * cf + dyaw * sf * ct
    w2 = -dth * sf + dyaw * cf * ct
    if yaw != psi:
        sp, cp = np.sin(psi), np.cos(psi)
    else:
        sp, cp = sy, cy
    vn = u * cp
    ve = u * sp
    vd = -w
    an = du * cp - u * r * sp
    ae = du * sp + u * r * cp
    ad = -dw
    if lin:
        # v += mat_nb nu_b;  dv/dt += mat_nb (w_nb_b x nu_b + dnu_b/dt)
        vn += c00 * n0 + c01 * n1 + c02 * n2
        ve += c10 * n0 + c11 * n1 + c12 * n2
        vd += c20 * n0 + c21 * n1 + c22 * n2
        x0 = w1 * n2 - w2 * n1 + m0
        x1 = w2 * n0 - w0 * n2 + m1
        x2 = w0 * n1 - w1 * n0 + m2
        an += c00 * x0 + c01 * x1 + c02 * x2
        ae += c10 * x0 + c11 * x1 + c12 * x2
        ad += c20 * x0 + c21 * x1 + c22 * x2
    s[0], s[1], s[2] = vn, ve, vd
    s[3], s[4], s[5] = an, ae, ad
    s[6], s[7], s[8] = c00, c01, c02
    s[9], s[10], s[11] = c10, c11, c12
    s[12], s[13], s[14] = c20, c21, c22
    s[15], s[16], s[17] = w0, w1, w2
    s[18], s[19], s[20] = phi, th, yaw


@njit(cache=True, inline="always")
def _cheb(cc, cn, c, j, x):
    """Clenshaw sum of the Chebyshev series ``cc[c, j, :cn[c, j]]`` at ``x`` in [-1, 1]."""
    b1 = 0.0
    b2 = 0.0
    x2 = 2.0 * x
    for m in range(cn[c, j] - 1, 0, -1):
        b0 = cc[c, j, m] + x2 * b1 - b2
        b2 = b1
        b1 = b0
    return cc[c, j, 0] + x * b1 - b2


@njit(cache=True, inline="always")
def _cell_x(ct, c, t):
    return 2.0 * (t - ct[c]) / (ct[c + 1] - ct[c]) - 1.0


@njit(cache=True, inline="always")
def _imu_at(t, c, ct, cs, cc, cn, grav, s):
    """Ideal ``w_ib_b`` and ``f_b`` at ``t`` (piece loaded in ``s``, cell ``c``).

    ``w_ib_b = w_nb_b + mat_bn (w_ie_n + w_en_n)``,
    ``f_b = mat_bn (dv_n/dt + (2 w_ie_n + w_en_n) x v_n - g_n)``.
    """
    _kin(t, s)
    x = _cell_x(ct, c, t)
    sl, cl = _sincos_near(cs[c, 0], _cheb(cc, cn, c, 0, x), s, MEMO_LAT)
    h = cs[c, 2] + _cheb(cc, cn, c, 2, x)
    sl2 = sl * sl
    q = 1.0 - E2 * sl2
    rn = A / np.sqrt(q)
    rm = rn * (1.0 - E2) / q
    vn, ve, vd = s[0], s[1], s[2]
    ie0 = RATE * cl
    ie2 = -RATE * sl
    en0 = ve / (rn + h)
    en1 = -vn / (rm + h)
    en2 = -en0 * sl / cl
    in0 = ie0 + en0
    in1 = en1
    in2 = ie2 + en2
    # (2 w_ie + w_en) x v = (w_ie + w_in) x v
    k0 = ie0 + in0
    k2 = ie2 + in2
    cor0 = in1 * vd - k2 * ve
    cor1 = k2 * vn - k0 * vd
    cor2 = k0 * ve - in1 * vn
    if grav == GRAV_SOMIGLIANA:
        g0 = 0.0
        g2 = GE * (1.0 + K_SOMIGLIANA * sl2) / np.sqrt(q) * (
            1.0 - 2.0 / A * (1.0 + F + M_RATIO - 2.0 * F * sl2) * h + 3.0 * h * h / (A * A))
    else:
        # J2 gravitation plus centrifugal at longitude 0 (the field is symmetric about z)
        xe = (rn + h) * cl
        ze = (rn * (1.0 - E2) + h) * sl
        r2 = xe * xe + ze * ze
        cj = 1.5 * J2 * A * A / r2
        zz = 5.0 * ze * ze / r2
        kk = -GM / (r2 * np.sqrt(r2))
        gx = kk * xe * (1.0 + cj * (1.0 - zz)) + RATE * RATE * xe
        gz = kk * ze * (1.0 + cj * (3.0 - zz))
        g0 = -sl * gx + cl * gz
        g2 = -cl * gx - sl * gz
    f0 = s[3] + cor0 - g0
    f1 = s[4] + cor1
    f2 = s[5] + cor2 - g2
    wx = s[15] + s[6] * in0 + s[9] * in1 + s[12] * in2
    wy = s[16] + s[7] * in0 + s[10] * in1 + s[13] * in2
    wz = s[17] + s[8] * in0 + s[11] * in1 + s[14] * in2
    fx = s[6] * f0 + s[9] * f1 + s[12] * f2
    fy = s[7] * f0 + s[10] * f1 + s[13] * f2
    fz = s[8] * f0 + s[11] * f1 + s[14] * f2
    return wx, wy, wz, fx, fy, fz


@njit(cache=True)
def _increments_block(jb, stride, nblocks, t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn,
                      rule_n, rule_m, glx, glw, grav):
    """The samples of block ``jb`` of :func:`increments` (a serial kernel of its own:
    the parallel loop only calls it, so its parfor compile stays small)."""
    n = t.shape[0]
    last_piece = pt.shape[0] - 2
    last_cell = ct.shape[0] - 2
    s = scratch()
    i0 = (jb * stride) % nblocks * BLOCK
    i1 = min(n - 1, i0 + BLOCK)
    k = find(pt, t[i0])
    c = find(ct, t[i0])
    for i in range(i0, i1):
        ta = t[i]
        tb = t[i + 1]
        a0 = a1 = a2 = a3 = a4 = a5 = 0.0
        a = ta
        while True:
            while k < last_piece and pt[k + 1] <= a:
                k += 1
            if k < last_piece and pt[k + 1] < tb:
                b = pt[k + 1]
            else:
                b = tb
            load_piece(k, pt, pc, pev, ev, opt, s)
            nn = rule_n[k]
            mm = rule_m[k]
            hs = (b - a) / mm
            for jm in range(mm):
                for q in range(nn):
                    tq = a + hs * (jm + glx[nn, q])
                    while c < last_cell and ct[c + 1] <= tq:
                        c += 1
                    wq = hs * glw[nn, q]
                    wx, wy, wz, fx, fy, fz = _imu_at(tq, c, ct, cs, cc, cn, grav, s)
                    a0 += wq * wx
                    a1 += wq * wy
                    a2 += wq * wz
                    a3 += wq * fx
                    a4 += wq * fy
                    a5 += wq * fz
            if b >= tb:
                break
            a = b
        out[i + 1, 0] = a0
        out[i + 1, 1] = a1
        out[i + 1, 2] = a2
        out[i + 1, 3] = a3
        out[i + 1, 4] = a4
        out[i + 1, 5] = a5


@njit(cache=True, parallel=True)
def increments(t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn, rule_n, rule_m, glx, glw,
               grav):
    """Exact increments over ``(t[i-1], t[i]]`` into ``out[i, :6]``; ``out[0] = 0``.

    Each sample interval is split at the piece boundaries inside it; each part
    is integrated by composite Gauss-Legendre quadrature with the rule of its
    piece (``rule_m[k]`` sub-intervals of ``rule_n[k]`` nodes; ``glx``/``glw``
    nodes in (0, 1) and weights summing to 1 by node count). The blocks of
    :data:`BLOCK` samples run in parallel (:func:`_increments_block`).
    """
    n = t.shape[0]
    for j in range(6):
        out[0, j] = 0.0
    nblocks = (n - 1 + BLOCK - 1) // BLOCK
    stride = spread_stride(nblocks)
    for jb in prange(nblocks):
        # int64 either way: the parallel loop's index is uint64, its typing pass int64
        _increments_block(np.int64(jb), stride, nblocks, t, out, pt, pc, pev, ev, opt, ct,
                          cs, cc, cn, rule_n, rule_m, glx, glw, grav)


@njit(cache=True)
def rates(t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn, grav):
    """Ideal ``w_ib_b`` and ``f_b`` at the times ``t`` into ``out[:, :6]``."""
    s = scratch()
    k = 0
    c = 0
    for i in range(t.shape[0]):
        k = find_from(pt, t[i], k)
        c = find_from(ct, t[i], c)
        load_piece(k, pt, pc, pev, ev, opt, s)
        out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4], out[i, 5] = _imu_at(
            t[i], c, ct, cs, cc, cn, grav, s)


@njit(cache=True)
def state(t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn):
    """Truth at ``t``: ``out[i] = lat, lon, alt, v_n (3), dv_n/dt (3), roll, pitch, yaw,
    w_nb_b (3), u, psi_dot, w`` (radians, SI; yaw not wrapped)."""
    s = scratch()
    k = 0
    c = 0
    for i in range(t.shape[0]):
        k = find_from(pt, t[i], k)
        c = find_from(ct, t[i], c)
        load_piece(k, pt, pc, pev, ev, opt, s)
        _kin(t[i], s)
        x = _cell_x(ct, c, t[i])
        for j in range(3):
            out[i, j] = cs[c, j] + _cheb(cc, cn, c, j, x)
        for j in range(6):
            out[i, 3 + j] = s[j]
        for j in range(3):
            out[i, 9 + j] = s[18 + j]
            out[i, 12 + j] = s[15 + j]
        il = s[REC_IL]
        xx = (t[i] - s[REC_T0]) * il
        out[i, 15] = _poly(s, CH_U, xx)[0]
        out[i, 16] = _poly(s, CH_PSI, xx)[1] * il
        out[i, 17] = _poly(s, CH_W, xx)[0]


@njit(cache=True, inline="always")
def _deg_mod360(a):
    """``a`` [rad] in degrees in [0, 360), as ``numpy.mod(numpy.degrees(a), 360)`` with
    360 folded to 0."""
    d = a * _R2D
    m = np.fmod(d, 360.0)
    if m != 0.0:
        if m < 0.0:
            m += 360.0
    else:
        m = 0.0
    return m - 360.0 if m >= 360.0 else m


def navigation(t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn):
    """Navigation truth at ``t`` into ``out[:NAV_COLS, i]`` (one row per column):
    ``lat, lon`` [deg], ``alt`` [m], ``VN, VE, VD`` [m/s], ``roll`` [deg, (-180, 180]],
    ``pitch`` [deg], ``heading`` [deg, [0, 360)], ``q_nb = q_z(yaw) q_y(pitch) q_x(roll)``
    (scalar first, ``q_w >= 0``).

    ``t`` is passed on as a writable contiguous float64 array (a copy only when it is not
    one), so that a read-only ``t`` does not compile :func:`_navigation_nb` a second time.
    """
    _navigation_nb(np.require(t, dtype=np.float64, requirements="CW"), out, pt, pc, pev, ev,
                   opt, ct, cs, cc, cn)


@njit(cache=True)
def _navigation_nb(t, out, pt, pc, pev, ev, opt, ct, cs, cc, cn):
    """The kernel of :func:`navigation`."""
    s = scratch()
    k = 0
    c = 0
    for i in range(t.shape[0]):
        k = find_from(pt, t[i], k)
        c = find_from(ct, t[i], c)
        load_piece(k, pt, pc, pev, ev, opt, s)
        _kin(t[i], s)
        x = _cell_x(ct, c, t[i])
        out[0, i] = (cs[c, 0] + _cheb(cc, cn, c, 0, x)) * _R2D
        out[1, i] = (cs[c, 1] + _cheb(cc, cn, c, 1, x)) * _R2D
        out[2, i] = cs[c, 2] + _cheb(cc, cn, c, 2, x)
        out[3, i] = s[0]
        out[4, i] = s[1]
        out[5, i] = s[2]
        roll, pitch, yaw = s[18], s[19], s[20]
        out[6, i] = np.arctan2(np.sin(roll), np.cos(roll)) * _R2D
        out[7, i] = pitch * _R2D
        out[8, i] = _deg_mod360(yaw)
        sr, cr = np.sin(0.5 * roll), np.cos(0.5 * roll)
        sp, cp = np.sin(0.5 * pitch), np.cos(0.5 * pitch)
        sy, cy = np.sin(0.5 * yaw), np.cos(0.5 * yaw)
        qw = cr * cp * cy + sr * sp * sy
        qx = sr * cp * cy - cr * sp * sy
        qy = cr * sp * cy + sr * cp * sy
        qz = cr * cp * sy - sr * sp * cy
        sign = -1.0 if qw < 0.0 else 1.0
        out[9, i] = sign * qw
        out[10, i] = sign * qx
        out[11, i] = sign * qy
        out[12, i] = sign * qz


# ------------------------------------------------------------------------------------
# position: Chebyshev-Picard integration on cells
# ------------------------------------------------------------------------------------
@njit(cache=True)
def _cell(a, b, k, lat_a, lon_a, h_a, pt, pc, pev, ev, opt, xs, v2c, integ, emat, s,
          vel, fval, coef, bcoef, lat, lon, h, out_coef, tol):
    """Integrate position over one cell ``[a, b]`` inside piece ``k``.

    Returns ``(ok, lat_b, lon_b, h_b)``; writes the Chebyshev coefficients of the
    change from ``(lat_a, lon_a, h_a)`` into ``out_coef`` (3, N + 2). ``ok`` is
    False when the integrands' Chebyshev coefficients have not decayed to ``tol``.
    """
    npt = xs.shape[0]
    nc = integ.shape[0]
    half = 0.5 * (b - a)
    load_piece(k, pt, pc, pev, ev, opt, s)
    for j in range(npt):
        tj = a + half * (xs[j] + 1.0)
        _kin(tj, s)
        vel[j, 0] = s[0]
        vel[j, 1] = s[1]
        vel[j, 2] = s[2]
    ok = True
    for comp in (2, 0, 1):          # height, then latitude (Picard), then longitude
        iters = 1 if comp != 0 else 12
        prev_change = 1.0
        for it in range(iters):
            for j in range(npt):
                if comp == 2:
                    fval[j] = -vel[j, 2]
                else:
                    sl = np.sin(lat[j]) if it > 0 or comp == 1 else np.sin(lat_a)
                    q = 1.0 - E2 * sl * sl
                    rn = A / np.sqrt(q)
                    if comp == 0:
                        rm = rn * (1.0 - E2) / q
                        fval[j] = vel[j, 0] / (rm + h[j])
                    else:
                        cl = np.cos(lat[j])
                        fval[j] = vel[j, 1] / ((rn + h[j]) * cl)
            # values -> Chebyshev coefficients -> integral coefficients
            amax = 0.0
            for m in range(npt):
                acc = 0.0
                for j in range(npt):
                    acc += v2c[m, j] * fval[j]
                coef[m] = acc
                if abs(acc) > amax:
                    amax = abs(acc)
            for m in range(nc):
                acc = 0.0
                for j in range(npt):
                    acc += integ[m, j] * coef[j]
                bcoef[m] = acc * half
            change = 0.0
            for j in range(npt):
                acc = 0.0
                for m in range(nc):
                    acc += emat[j, m] * bcoef[m]
                if comp == 2:
                    h[j] = h_a + acc
                elif comp == 0:
                    new = lat_a + acc
                    d = abs(new - lat[j]) if it > 0 else 1.0
                    if d > change:
                        change = d
                    lat[j] = new
                else:
                    lon[j] = lon_a + acc
            tail = max(abs(coef[npt - 1]), abs(coef[npt - 2]))
            scale = 1.0 if comp == 2 else 1.0 / A
            if tail > tol * amax + 1e-13 * scale:
                ok = False
            if comp == 0 and it > 0 and (change <= 1e-17 or change >= prev_change):
                break
            prev_change = change
        for m in range(nc):
            out_coef[comp, m] = bcoef[m]
    # end values: T_m(1) = 1
    ends = np.zeros(3)
    for comp in range(3):
        acc = 0.0
        for m in range(nc):
            acc += out_coef[comp, m]
        ends[comp] = acc
    return ok, lat_a + ends[0], lon_a + ends[1], h_a + ends[2]


MAX_SPLIT = 14        # halvings of an initial cell
POLE_LAT = 89.5 * np.pi / 180.0
STATUS_OK, STATUS_POLE, STATUS_UNRESOLVED = 0, 1, 2


@njit(cache=True)
def build_cells(bounds, piece, pt, pc, pev, ev, opt, bw, lat0, lon0, h0, xs, v2c, integ,
                emat, tol, min_len):
    """Integrate position over consecutive initial cells ``[bounds[i], bounds[i+1]]``
    (inside piece ``piece[i]``), halving (up to MAX_SPLIT times) any cell whose
    integrands are not resolved: last Chebyshev coefficients above ``tol`` of the
    largest, plus the noise ``4 eps W |t|`` of evaluating a function of bandwidth
    ``W = bw[piece]`` at times ``t`` rounded to float64.

    Returns ``(ct, cs, cc, status, t_status)``: the cells (see the module docstring)
    and STATUS_OK, STATUS_POLE (latitude beyond POLE_LAT at ``t_status``; the
    cells stop there) or STATUS_UNRESOLVED (a cell at the finest split still not
    resolved, first at ``t_status``).
    """
    npt = xs.shape[0]
    nc = integ.shape[0]
    cap = 2 * (bounds.shape[0] - 1) + 16
    ct = np.empty(cap + 1)
    cs = np.empty((cap, 3))
    cc = np.empty((cap, 3, nc))
    s = scratch()
    vel = np.empty((npt, 3))
    fval = np.empty(npt)
    coef = np.empty(npt)
    bcoef = np.empty(nc)
    lat = np.empty(npt)
    lon = np.empty(npt)
    h = np.empty(npt)
    ocoef = np.empty((3, nc))
    stack = np.empty((MAX_SPLIT + 2, 3))
    la, lo, ha = lat0, lon0, h0
    ncell = 0
    status = STATUS_OK
    t_status = 0.0
    ct[0] = bounds[0]
    for i in range(bounds.shape[0] - 1):
        k = piece[i]
        stack[0, 0] = bounds[i]
        stack[0, 1] = bounds[i + 1]
        stack[0, 2] = 0.0
        sp = 1
        while sp > 0:
            sp -= 1
            a = stack[sp, 0]
            b = stack[sp, 1]
            depth = stack[sp, 2]
            tol_k = tol + 4.0 * 2.220446049250313e-16 * bw[k] * max(abs(a), abs(b))
            ok, lb, ob, hb = _cell(a, b, k, la, lo, ha, pt, pc, pev, ev, opt, xs, v2c, integ,
                                   emat, s, vel, fval, coef, bcoef, lat, lon, h, ocoef, tol_k)
            if not ok:
                if b - a > min_len and depth < MAX_SPLIT:
                    mid = 0.5 * (a + b)
                    stack[sp, 0] = mid
                    stack[sp, 1] = b
                    stack[sp, 2] = depth + 1.0
                    stack[sp + 1, 0] = a
                    stack[sp + 1, 1] = mid
                    stack[sp + 1, 2] = depth + 1.0
                    sp += 2
                    continue
                if status == STATUS_OK:
                    status = STATUS_UNRESOLVED
                    t_status = a
            if ncell == cap:
                cap2 = 2 * cap
                ct2 = np.empty(cap2 + 1)
                cs2 = np.empty((cap2, 3))
                cc2 = np.empty((cap2, 3, nc))
                # element loops, not slice assignments from arrays: those make numba
                # compile its shape-mismatch error message (seconds of compile per rank)
                for i in range(ncell + 1):
                    ct2[i] = ct[i]
                for i in range(ncell):
                    for j in range(3):
                        cs2[i, j] = cs[i, j]
                        for m in range(nc):
                            cc2[i, j, m] = cc[i, j, m]
                ct, cs, cc, cap = ct2, cs2, cc2, cap2
            cs[ncell, 0] = la
            cs[ncell, 1] = lo
            cs[ncell, 2] = ha
            for j in range(3):
                for m in range(nc):
                    cc[ncell, j, m] = ocoef[j, m]
            ct[ncell + 1] = b
            ncell += 1
            la, lo, ha = lb, ob, hb
            if abs(lb) > POLE_LAT or abs(la) > POLE_LAT:
                return ct[:ncell + 1].copy(), cs[:ncell].copy(), cc[:ncell].copy(), \
                    STATUS_POLE, b
    return ct[:ncell + 1].copy(), cs[:ncell].copy(), cc[:ncell].copy(), status, t_status
