"""Numba kernels of the strapdown navigation computer (NED and ECI frames).

One call processes a whole number of attitude updates of ``n`` sensor samples
each, from a packed state vector that it updates in place, and writes one
output row per attitude update. The layout of the state vector is given by
the ``S_*`` indices below; :mod:`strapdown.mechanization.navigator` owns it.

Equations (Savage, *Strapdown Analytics*, 2nd ed., ch. 7; Groves 2nd ed.,
sec. 5.3 and 5.5; thesis eq. 2.8-2.22), for an attitude update interval
``T = n * dt`` with body increments ``dtheta_m, dv_m``, ``m = 1..n``:

- rotation vector with ``n``-sample coning correction
  ``phi = alpha + (sum_{m<n} k_m dtheta_m) x dtheta_n``, ``alpha = sum dtheta_m``;
- body velocity increment with rotation and ``n``-sample sculling correction
  ``dv_b = nu + 1/2 alpha x nu + sum_{m<n} k_m (dtheta_m x dv_n + dv_m x dtheta_n)``;
- NED: ``q_nb+ = q(-zeta) ⊗ q_nb ⊗ q(phi)``, ``zeta = w_in_n T``;
  ``v_n+ = v_n + (I - 1/2 [zeta x]) mat_nb dv_b + (g_n - (2 w_ie_n + w_en_n) x v_n) T``
  with Earth rate, transport rate, Coriolis and gravity at the interval's
  middle; position on the curvilinear coordinates by the third-order
  integral of the velocity parabola through the last three updates;
- ECI: ``q_ib+ = q_ib ⊗ q(phi)``, ``v_i+ = v_i + mat_ib dv_b + gamma_i(r_mid) T``,
  ``r_i+`` likewise by the velocity parabola. The gravitation ``gamma_i`` is
  chosen by ``O_GRAVITY`` as in the NED frame: ``GRAV_SOMIGLIANA`` (default)
  is the gravitation that reproduces normal gravity,
  ``gamma_e = mat_en [0, 0, g(lat, h)] - RATE^2 [x, y, 0]`` at the geodetic
  coordinates of ``r_mid`` (rotated to ECEF at the interval's middle and the
  result back to ECI), so that the same IMU record gives the same trajectory
  in both frames; ``GRAV_J2`` the J2 gravitation (Groves eq. 2.142).

Damped horizontal channels (NED only, thesis 2.5, option ``O_HDAMP``), with
the external NED horizontal velocity ``v_ref`` and ``dv = v_n - v_ref``:

- feedback around the first integrator (thesis Fig. 2.15):
  ``v_n+ -= k_v dv_mid T`` (``dv`` at the interval's middle), the
  velocity-error equation becomes ``dv' = -g beta - k_v dv + b``;
- forward link around the first integrator (thesis Fig. 2.16): the velocity
  passed to the platform-rate (transport-rate) channel is the integrator's
  output plus ``k_f`` times its input, ``v + k_f dv'``; the extra transport
  rate ``k_f (Delta dv / T_nav) / R`` is applied over the next navigation
  interval (one interval late, which is negligible against ``w_0 T``).
"""
import numpy as np
from numba import njit

from .._earth_kernels import (A, E2, F, GE, K_SOMIGLIANA, M_RATIO, RATE,
                              ecef_to_lla_nb, gravitation_ecef_nb, lla_to_ecef_nb, mat_en_nb,
                              normal_gravitation_ecef_nb)
from .._rotation_kernels import cross_t as _cross
from .._rotation_kernels import quat_from_mat_nb
from .._rotation_kernels import quat_from_rotvec_t as _qrv
from .._rotation_kernels import quat_mult_t as _qmul
from ._attitude_kernels import attitude_update_nb, quat_from_y_nb

# --- option indices (int64 array) --------------------------------------------
O_REP, O_METHOD, O_N, O_ALT_MODE, O_GRAVITY, O_NSUB, O_NAV_EVERY, O_RATES, O_HDAMP = range(9)
REP_ROTVEC = 3
METHOD_CONING = 10
ALT_FREE, ALT_FIXED, ALT_DAMPED = 0, 1, 2
GRAV_SOMIGLIANA, GRAV_J2 = 0, 1
HDAMP_OFF, HDAMP_FEEDBACK, HDAMP_FORWARD = 0, 1, 2

# --- parameter indices (float64 array) ---------------------------------------
P_H_REF, P_K1, P_K2, P_KV, P_KF = range(5)  # P_KV [1/s], P_KF [s]: horizontal damping

# --- state indices (float64 array) -------------------------------------------
S_T = 0
S_POS = 1        # NED: lat, lon, alt;  ECI: r_i (3)
S_VEL = 4        # NED: v_n;  ECI: v_i
S_Q = 7          # q_nb (NED) or q_ib (ECI)
S_Y = 11         # attitude parameters of the selected representation (9)
S_POS_PREV = 20  # position at the previous update (mid-interval extrapolation)
S_VEL_PREV = 23
S_HAVE_PREV = 26
S_W_PREV = 27    # last rate sample (rate input)
S_ACC_DV = 30    # accumulated specific-force velocity increment (slow navigation)
S_ACC_T = 33
S_ACC_COUNT = 34
S_T0 = 35        # ECI epoch (ECI coincides with ECEF at this time)
S_NHIST = 36
S_HIST = 37      # 4 x 9 derivative history of predictor-corrector methods
S_WIN = 73       # w_ie_n[0], w_ie_n[2], w_in_n (3): held over a slow navigation interval
S_F_PREV = 78    # last specific-force sample (rate input)
S_DT_PREV = 81   # length of the previous navigation interval
S_HEXT_PREV = 82  # external height at the previous update (NaN: none yet)
# appended for the damped horizontal channels (earlier indices are fixed: other modules use them)
S_VEXT_PREV = 83  # external VN, VE at the previous update (NaN: none yet)
S_DVERR_PREV = 85  # VN, VE error against the reference at the previous navigation update
S_WDAMP = 87     # forward-link correction of the frame rate, north and east components [rad/s]
STATE_SIZE = S_WDAMP + 2


@njit(cache=True)
def _rot(q0, q1, q2, q3, x, y, z):
    """``mat_from_quat(q) @ [x, y, z]`` without forming the matrix."""
    # v + 2 w (u x v) + 2 u x (u x v), u the vector part
    tx, ty, tz = _cross(q1, q2, q3, x, y, z)
    tx, ty, tz = 2.0 * tx, 2.0 * ty, 2.0 * tz
    ux, uy, uz = _cross(q1, q2, q3, tx, ty, tz)
    return x + q0 * tx + ux, y + q0 * ty + uy, z + q0 * tz + uz


@njit(cache=True)
def _normal_gravity(sl2, alt):
    g0 = GE * (1.0 + K_SOMIGLIANA * sl2) / np.sqrt(1.0 - E2 * sl2)
    return g0 * (1.0 - 2.0 / A * (1.0 + F + M_RATIO - 2.0 * F * sl2) * alt
                 + 3.0 * alt * alt / (A * A))


@njit(cache=True)
def _position_weights(h, h0, have_prev):
    """Weights of ``v_k, v_{k-1}, v_{k-2}`` in ``int v dt`` over the last interval.

    The integral of the parabola through the velocities at the ends of the
    last two intervals (lengths ``h0``, ``h``): third-order (Adams-Moulton
    form, ``h (5 v_k + 8 v_{k-1} - v_{k-2}) / 12`` for equal steps); the
    trapezoid rule until a previous interval exists.
    """
    if not have_prev or h0 <= 0.0:
        return 0.5 * h, 0.5 * h, 0.0
    return (h * (2.0 * h + 3.0 * h0) / (6.0 * (h + h0)), h * (h + 3.0 * h0) / (6.0 * h0),
            -h * h * h / (6.0 * h0 * (h + h0)))


@njit(cache=True)
def _external_height_mid(state, he):
    """External height at the middle of the update interval (mean of its ends).

    ``he`` is the height at the interval's end (NaN: none); the previous one is
    kept in the state. Without a previous value the end value is used.
    """
    prev = state[S_HEXT_PREV]
    state[S_HEXT_PREV] = he
    if he == he and prev == prev:
        return 0.5 * (he + prev)
    return he


@njit(cache=True)
def _external_velocity_mid(state, vn_e, ve_e):
    """External NED horizontal velocity at the interval's middle (as :func:`_external_height_mid`)."""
    pn, pe = state[S_VEXT_PREV], state[S_VEXT_PREV + 1]
    state[S_VEXT_PREV], state[S_VEXT_PREV + 1] = vn_e, ve_e
    if vn_e == vn_e and pn == pn:
        return 0.5 * (vn_e + pn), 0.5 * (ve_e + pe)
    return vn_e, ve_e


@njit(cache=True)
def _increments(dth, dv, base, n, coeffs):
    """Rotation vector and body velocity increment of one attitude update."""
    ax = ay = az = 0.0
    nx = ny = nz = 0.0
    cx = cy = cz = 0.0
    sx = sy = sz = 0.0
    for m in range(n):
        ax += dth[base + m, 0]
        ay += dth[base + m, 1]
        az += dth[base + m, 2]
        nx += dv[base + m, 0]
        ny += dv[base + m, 1]
        nz += dv[base + m, 2]
        if m < n - 1:
            k = coeffs[m]
            cx += k * dth[base + m, 0]
            cy += k * dth[base + m, 1]
            cz += k * dth[base + m, 2]
            sx += k * dv[base + m, 0]
            sy += k * dv[base + m, 1]
            sz += k * dv[base + m, 2]
    lt0, lt1, lt2 = dth[base + n - 1, 0], dth[base + n - 1, 1], dth[base + n - 1, 2]
    lv0, lv1, lv2 = dv[base + n - 1, 0], dv[base + n - 1, 1], dv[base + n - 1, 2]
    c0, c1, c2 = _cross(cx, cy, cz, lt0, lt1, lt2)
    phi0, phi1, phi2 = ax + c0, ay + c1, az + c2
    r0, r1, r2 = _cross(ax, ay, az, nx, ny, nz)
    s0, s1, s2 = _cross(cx, cy, cz, lv0, lv1, lv2)
    u0, u1, u2 = _cross(sx, sy, sz, lt0, lt1, lt2)
    # rotation compensation in the form exact for constant rate and specific force:
    # (1 - cos a)/a^2 alpha x nu + (a - sin a)/a^3 alpha x (alpha x nu), by series
    a2 = ax * ax + ay * ay + az * az
    k1 = 0.5 - a2 / 24.0 + a2 * a2 / 720.0
    k2 = 1.0 / 6.0 - a2 / 120.0 + a2 * a2 / 5040.0
    rr0, rr1, rr2 = _cross(ax, ay, az, r0, r1, r2)
    dvb0 = nx + k1 * r0 + k2 * rr0 + s0 + u0
    dvb1 = ny + k1 * r1 + k2 * rr1 + s1 + u1
    dvb2 = nz + k1 * r2 + k2 * rr2 + s2 + u2
    return phi0, phi1, phi2, dvb0, dvb1, dvb2


@njit(cache=True)
def _rotvec_attitude(state, phi0, phi1, phi2, z0, z1, z2):
    """``q+ = q(-zeta) ⊗ q ⊗ q(phi)``, normalized (Savage eq. 7.1.2-6 in quaternion form)."""
    a0, a1, a2, a3 = _qrv(phi0, phi1, phi2)
    p0, p1, p2, p3 = _qmul(state[S_Q], state[S_Q + 1], state[S_Q + 2], state[S_Q + 3],
                           a0, a1, a2, a3)
    if z0 != 0.0 or z1 != 0.0 or z2 != 0.0:
        b0, b1, b2, b3 = _qrv(-z0, -z1, -z2)
        p0, p1, p2, p3 = _qmul(b0, b1, b2, b3, p0, p1, p2, p3)
    nq = 1.0 / np.sqrt(p0 * p0 + p1 * p1 + p2 * p2 + p3 * p3)
    state[S_Q] = p0 * nq
    state[S_Q + 1] = p1 * nq
    state[S_Q + 2] = p2 * nq
    state[S_Q + 3] = p3 * nq


@njit(cache=True)
def _rate_poly(poly, dth, wr, base, n, state, dt, mat_inc, mat_rate, use_rates):
    """Body-rate polynomial over the update interval (coefficients of tau^j).

    ``mat_inc``/``mat_rate`` are the unit-step (dt = 1) matrices mapping the
    ``n`` increments, or the ``n + 1`` rate samples, to the coefficients.
    """
    if use_rates:
        deg1 = n + 1
        for j in range(deg1):
            sc = dt ** j
            for c in range(3):
                acc = mat_rate[j, 0] * state[S_W_PREV + c]
                for m in range(n):
                    acc += mat_rate[j, m + 1] * wr[base + m, c]
                poly[j, c] = acc / sc
    else:
        deg1 = n
        for j in range(deg1):
            sc = dt ** (j + 1)
            for c in range(3):
                acc = 0.0
                for m in range(n):
                    acc += mat_inc[j, m] * dth[base + m, c]
                poly[j, c] = acc / sc
    for j in range(deg1, poly.shape[0]):
        for c in range(3):
            poly[j, c] = 0.0


@njit(cache=True)
def _attitude_general(state, opts, dth, wr, base, n, coeffs, T, w_ref, poly, block, mat_inc,
                      mat_rate, tab_c, tab_a, tab_b):
    """Attitude update by the selected representation and integrator."""
    _rate_poly(poly, dth, wr, base, n, state, T / n, mat_inc, mat_rate, opts[O_RATES] == 1)
    for m in range(n):
        for c in range(3):
            block[m, c] = dth[base + m, c]
    y = state[S_Y:S_Y + 9]
    hist = state[S_HIST:S_HIST + 36].reshape((4, 9))
    nh = attitude_update_nb(opts[O_REP], opts[O_METHOD], y, hist, int(state[S_NHIST]),
                            poly, block[:n], coeffs, w_ref, T, opts[O_NSUB], tab_c, tab_a,
                            tab_b)
    if nh < 0:
        return False
    state[S_NHIST] = nh
    q = quat_from_y_nb(opts[O_REP], y)
    for c in range(4):
        state[S_Q + c] = q[c]
    return True


@njit(cache=True)
def run_ned(state, opts, params, t, dth, dv, wr, h_ext, v_ext, coeffs, mat_inc, mat_rate,
            tab_c, tab_a, tab_b, out):
    """Process ``len(t) // n`` attitude updates in the NED frame.

    ``h_ext`` (per sample) is the external height of the damped vertical
    channel, ``v_ext`` (per sample, 2 columns VN, VE) the external velocity of
    the damped horizontal channels; both NaN where none, empty when unused.

    Returns the number of rows written, or ``-(k + 1)`` if update ``k``
    failed (Euler-angle singularity).
    """
    n = opts[O_N]
    n_up = t.shape[0] // n
    fast = opts[O_REP] == REP_ROTVEC and opts[O_METHOD] == METHOD_CONING
    poly = np.zeros((8, 3))
    block = np.zeros((8, 3))
    w_ref = np.zeros(3)
    nav_every = opts[O_NAV_EVERY]
    alt_mode = opts[O_ALT_MODE]
    j2 = opts[O_GRAVITY] == GRAV_J2
    h_ref, k1, k2 = params[P_H_REF], params[P_K1], params[P_K2]
    hdamp = opts[O_HDAMP]
    kv, kf = params[P_KV], params[P_KF]
    for k in range(n_up):
        base = k * n
        te = t[base + n - 1]
        T = te - state[S_T]
        lat, lon, alt = state[S_POS], state[S_POS + 1], state[S_POS + 2]
        vn, ve, vd = state[S_VEL], state[S_VEL + 1], state[S_VEL + 2]
        # mid-interval values by linear extrapolation from the previous update
        if state[S_HAVE_PREV] > 0.0:
            lat_m = lat + 0.5 * (lat - state[S_POS_PREV])
            alt_m = alt + 0.5 * (alt - state[S_POS_PREV + 2])
            vn_m = vn + 0.5 * (vn - state[S_VEL_PREV])
            ve_m = ve + 0.5 * (ve - state[S_VEL_PREV + 1])
            vd_m = vd + 0.5 * (vd - state[S_VEL_PREV + 2])
        else:
            lat_m, alt_m, vn_m, ve_m, vd_m = lat, alt, vn, ve, vd
        sl = np.sin(lat_m)
        cl = np.cos(lat_m)
        sl2 = sl * sl
        w = np.sqrt(1.0 - E2 * sl2)
        r_n = A / w
        r_m = r_n * (1.0 - E2) / (w * w)
        if int(state[S_ACC_COUNT]) == 0:
            # Earth and transport rate, held over a slow navigation interval
            state[S_WIN] = RATE * cl
            state[S_WIN + 1] = -RATE * sl
            state[S_WIN + 2] = state[S_WIN] + ve_m / (r_n + alt_m)
            state[S_WIN + 3] = -vn_m / (r_m + alt_m)
            state[S_WIN + 4] = state[S_WIN + 1] - ve_m * sl / cl / (r_n + alt_m)
        wie0, wie2 = state[S_WIN], state[S_WIN + 1]
        win0, win1, win2 = state[S_WIN + 2], state[S_WIN + 3], state[S_WIN + 4]
        phi0, phi1, phi2, dvb0, dvb1, dvb2 = _increments(dth, dv, base, n, coeffs)
        # specific-force velocity increment in n(k-1), with frame rotation term
        q0, q1, q2, q3 = state[S_Q], state[S_Q + 1], state[S_Q + 2], state[S_Q + 3]
        u0, u1, u2 = _rot(q0, q1, q2, q3, dvb0, dvb1, dvb2)
        z0, z1, z2 = win0 * T, win1 * T, win2 * T
        c0, c1, c2 = _cross(z0, z1, z2, u0, u1, u2)
        state[S_ACC_DV] += u0 - 0.5 * c0
        state[S_ACC_DV + 1] += u1 - 0.5 * c1
        state[S_ACC_DV + 2] += u2 - 0.5 * c2
        state[S_ACC_T] += T
        state[S_ACC_COUNT] += 1.0
        # attitude
        wa0, wa1 = win0, win1
        if hdamp == HDAMP_FORWARD:
            # forward link: the platform (frame) rate sees v + k_f dv' (thesis Fig. 2.16);
            # Coriolis and the frame-rotation term of the velocity keep the plain rate
            wa0 += state[S_WDAMP]
            wa1 += state[S_WDAMP + 1]
        if fast:
            _rotvec_attitude(state, phi0, phi1, phi2, wa0 * T, wa1 * T, z2)
        else:
            w_ref[0], w_ref[1], w_ref[2] = wa0, wa1, win2
            if not _attitude_general(state, opts, dth, wr, base, n, coeffs, T, w_ref, poly,
                                     block, mat_inc, mat_rate, tab_c, tab_a, tab_b):
                return -(k + 1)
        if opts[O_RATES] == 1:
            for c in range(3):
                state[S_W_PREV + c] = wr[base + n - 1, c]
        # velocity and position (every nav_every attitude updates)
        if int(state[S_ACC_COUNT]) >= nav_every:
            Tn = state[S_ACC_T]
            if j2:
                r_e = lla_to_ecef_nb(lat_m, lon, alt_m)
                gam = gravitation_ecef_nb(r_e)
                gam[0] += RATE * RATE * r_e[0]
                gam[1] += RATE * RATE * r_e[1]
                men = mat_en_nb(lat_m, lon)
                g0 = men[0, 0] * gam[0] + men[1, 0] * gam[1] + men[2, 0] * gam[2]
                g1 = men[0, 1] * gam[0] + men[1, 1] * gam[1] + men[2, 1] * gam[2]
                g2 = men[0, 2] * gam[0] + men[1, 2] * gam[1] + men[2, 2] * gam[2]
            else:
                g0 = 0.0
                g1 = 0.0
                g2 = _normal_gravity(sl2, alt_m)
            # Coriolis and centripetal: (2 w_ie + w_en) x v = (w_ie + w_in) x v
            cr0, cr1, cr2 = _cross(wie0 + win0, win1, wie2 + win2, vn_m, ve_m, vd_m)
            vn_new = vn + state[S_ACC_DV] + (g0 - cr0) * Tn
            ve_new = ve + state[S_ACC_DV + 1] + (g1 - cr1) * Tn
            vd_new = vd + state[S_ACC_DV + 2] + (g2 - cr2) * Tn
            w1, w0, wm = _position_weights(Tn, state[S_DT_PREV], state[S_HAVE_PREV] > 0.0)
            alt_new = alt - (w1 * vd_new + w0 * vd + wm * state[S_VEL_PREV + 2])
            if alt_mode == ALT_FIXED:
                alt_new = h_ref
                vd_new = 0.0
            elif alt_mode == ALT_DAMPED:
                he = _external_height_mid(state, h_ext[base + n - 1])
                if he == he:  # not NaN: an external height is available
                    # height error at the interval's middle, where gravity is taken,
                    # so that the loop's steady state is exactly -b / w_v^2
                    dh = alt_m - he
                    alt_new -= k1 * dh * Tn
                    vd_new += k2 * dh * Tn
            if hdamp != HDAMP_OFF:
                vr_n, vr_e = _external_velocity_mid(state, v_ext[base + n - 1, 0],
                                                    v_ext[base + n - 1, 1])
                if vr_n == vr_n:  # not NaN: a reference velocity is available
                    if hdamp == HDAMP_FEEDBACK:
                        # error at the interval's middle, where the tilt-driven
                        # acceleration is taken: steady state exactly as the closed form
                        vn_new -= kv * (vn_m - vr_n) * Tn
                        ve_new -= kv * (ve_m - vr_e) * Tn
                    else:
                        en = vn_new - v_ext[base + n - 1, 0]
                        ee = ve_new - v_ext[base + n - 1, 1]
                        pn = state[S_DVERR_PREV]
                        if pn == pn:
                            # transport rate of v + k_f dv': east comp. -dvN/R_M, north +dvE/R_N
                            state[S_WDAMP] = kf * (ee - state[S_DVERR_PREV + 1]) / Tn / (
                                r_n + alt_m)
                            state[S_WDAMP + 1] = -kf * (en - pn) / Tn / (r_m + alt_m)
                        state[S_DVERR_PREV], state[S_DVERR_PREV + 1] = en, ee
                elif hdamp == HDAMP_FORWARD:
                    # reference lost: stop the forward link and restart it on the next sample
                    state[S_WDAMP] = state[S_WDAMP + 1] = 0.0
                    state[S_DVERR_PREV] = np.nan
            alt_mid = 0.5 * (alt + alt_new)
            lat_new = lat + (w1 * vn_new + w0 * vn + wm * state[S_VEL_PREV]) / (r_m + alt_mid)
            lat_mid = 0.5 * (lat + lat_new)
            r_n2 = A / np.sqrt(1.0 - E2 * np.sin(lat_mid) ** 2)
            lon_new = lon + ((w1 * ve_new + w0 * ve + wm * state[S_VEL_PREV + 1])
                             / ((r_n2 + alt_mid) * np.cos(lat_mid)))
            state[S_DT_PREV] = Tn
            state[S_POS_PREV], state[S_POS_PREV + 1], state[S_POS_PREV + 2] = lat, lon, alt
            state[S_VEL_PREV], state[S_VEL_PREV + 1], state[S_VEL_PREV + 2] = vn, ve, vd
            state[S_HAVE_PREV] = 1.0
            state[S_POS], state[S_POS + 1], state[S_POS + 2] = lat_new, lon_new, alt_new
            state[S_VEL], state[S_VEL + 1], state[S_VEL + 2] = vn_new, ve_new, vd_new
            state[S_ACC_DV] = state[S_ACC_DV + 1] = state[S_ACC_DV + 2] = 0.0
            state[S_ACC_T] = 0.0
            state[S_ACC_COUNT] = 0.0
        state[S_T] = te
        _write_row(out, k, state, state[S_POS], state[S_POS + 1], state[S_POS + 2],
                   state[S_VEL], state[S_VEL + 1], state[S_VEL + 2],
                   state[S_Q], state[S_Q + 1], state[S_Q + 2], state[S_Q + 3])
    return n_up


@njit(cache=True)
def _write_row(out, k, state, lat, lon, alt, vn, ve, vd, q0, q1, q2, q3):
    out[k, 0] = state[S_T]
    out[k, 1] = lat
    out[k, 2] = lon
    out[k, 3] = alt
    out[k, 4] = vn
    out[k, 5] = ve
    out[k, 6] = vd
    out[k, 7] = q0
    out[k, 8] = q1
    out[k, 9] = q2
    out[k, 10] = q3
    # Euler angles of mat_nb (see strapdown.rotation.rph_from_mat)
    c20 = 2.0 * (q1 * q3 - q0 * q2)
    c21 = 2.0 * (q2 * q3 + q0 * q1)
    c22 = q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3
    c10 = 2.0 * (q1 * q2 + q0 * q3)
    c00 = q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3
    out[k, 11] = np.arctan2(c21, c22)
    out[k, 12] = np.arctan2(-c20, np.sqrt(c21 * c21 + c22 * c22))
    out[k, 13] = np.arctan2(c10, c00)


@njit(cache=True)
def eci_to_ned_nb(r_i, v_i, q_ib, t_rel):
    """Position, NED velocity and ``q_nb`` from the ECI state at ``t_rel`` after the epoch."""
    ca, sa = np.cos(RATE * t_rel), np.sin(RATE * t_rel)
    # r_e = mat_ei r_i, mat_ei = Rz(-RATE t)
    re = np.empty(3)
    re[0] = ca * r_i[0] + sa * r_i[1]
    re[1] = -sa * r_i[0] + ca * r_i[1]
    re[2] = r_i[2]
    ve0 = ca * v_i[0] + sa * v_i[1] + RATE * re[1]
    ve1 = -sa * v_i[0] + ca * v_i[1] - RATE * re[0]
    ve2 = v_i[2]
    lat, lon, alt = ecef_to_lla_nb(re)
    men = mat_en_nb(lat, lon)
    vn = men[0, 0] * ve0 + men[1, 0] * ve1 + men[2, 0] * ve2
    ve = men[0, 1] * ve0 + men[1, 1] * ve1 + men[2, 1] * ve2
    vd = men[0, 2] * ve0 + men[1, 2] * ve1 + men[2, 2] * ve2
    q_en = quat_from_mat_nb(men)
    # q_nb = q_ne ⊗ q_ei ⊗ q_ib, q_ei a rotation by -RATE t about z
    c, s = np.cos(0.5 * RATE * t_rel), np.sin(0.5 * RATE * t_rel)
    p0, p1, p2, p3 = _qmul(c, 0.0, 0.0, -s, q_ib[0], q_ib[1], q_ib[2], q_ib[3])
    p0, p1, p2, p3 = _qmul(q_en[0], -q_en[1], -q_en[2], -q_en[3], p0, p1, p2, p3)
    if p0 < 0.0:
        p0, p1, p2, p3 = -p0, -p1, -p2, -p3
    return lat, lon, alt, vn, ve, vd, p0, p1, p2, p3


@njit(cache=True)
def ned_to_eci_nb(lat, lon, alt, vn, ve, vd, t_rel):
    """ECI position and velocity of a NED position/velocity at ``t_rel`` after the epoch."""
    re = lla_to_ecef_nb(lat, lon, alt)
    men = mat_en_nb(lat, lon)
    ve0 = men[0, 0] * vn + men[0, 1] * ve + men[0, 2] * vd - RATE * re[1]
    ve1 = men[1, 0] * vn + men[1, 1] * ve + men[1, 2] * vd + RATE * re[0]
    ve2 = men[2, 0] * vn + men[2, 1] * ve + men[2, 2] * vd
    ca, sa = np.cos(RATE * t_rel), np.sin(RATE * t_rel)
    r_i = np.empty(3)
    v_i = np.empty(3)
    r_i[0] = ca * re[0] - sa * re[1]
    r_i[1] = sa * re[0] + ca * re[1]
    r_i[2] = re[2]
    v_i[0] = ca * ve0 - sa * ve1
    v_i[1] = sa * ve0 + ca * ve1
    v_i[2] = ve2
    return r_i, v_i


@njit(cache=True)
def gravitation_eci_nb(r_i, t_rel, j2):
    """Gravitation [m/s^2] at the ECI position ``r_i``, ``t_rel`` [s] after the epoch.

    ``j2``: the J2 field (symmetric about z, so the ECEF formula holds in ECI).
    Otherwise the gravitation consistent with normal gravity,
    ``gamma_i = mat_ie (mat_en [0, 0, g(lat, h)] - RATE^2 [x_e, y_e, 0])`` with
    ``r_e = mat_ei r_i`` (:func:`strapdown.earth.normal_gravitation_ecef`).
    """
    if j2:
        return gravitation_ecef_nb(r_i)
    ca, sa = np.cos(RATE * t_rel), np.sin(RATE * t_rel)
    re = np.empty(3)
    re[0] = ca * r_i[0] + sa * r_i[1]
    re[1] = -sa * r_i[0] + ca * r_i[1]
    re[2] = r_i[2]
    ge = normal_gravitation_ecef_nb(re)
    out = np.empty(3)
    out[0] = ca * ge[0] - sa * ge[1]
    out[1] = sa * ge[0] + ca * ge[1]
    out[2] = ge[2]
    return out


@njit(cache=True)
def run_eci(state, opts, params, t, dth, dv, wr, h_ext, v_ext, coeffs, mat_inc, mat_rate,
            tab_c, tab_a, tab_b, out):
    """Process ``len(t) // n`` attitude updates in the ECI frame (see :func:`run_ned`).

    Velocity and position are updated at every attitude update. ``v_ext`` is
    not used (horizontal damping is a NED-frame option).
    """
    n = opts[O_N]
    n_up = t.shape[0] // n
    fast = opts[O_REP] == REP_ROTVEC and opts[O_METHOD] == METHOD_CONING
    poly = np.zeros((8, 3))
    block = np.zeros((8, 3))
    w_ref = np.zeros(3)
    rmid = np.empty(3)
    alt_mode = opts[O_ALT_MODE]
    j2 = opts[O_GRAVITY] == GRAV_J2
    h_ref, k1, k2 = params[P_H_REF], params[P_K1], params[P_K2]
    for k in range(n_up):
        base = k * n
        te = t[base + n - 1]
        T = te - state[S_T]
        t_mid = state[S_T] + 0.5 * T - state[S_T0]
        phi0, phi1, phi2, dvb0, dvb1, dvb2 = _increments(dth, dv, base, n, coeffs)
        q0, q1, q2, q3 = state[S_Q], state[S_Q + 1], state[S_Q + 2], state[S_Q + 3]
        u0, u1, u2 = _rot(q0, q1, q2, q3, dvb0, dvb1, dvb2)
        if fast:
            _rotvec_attitude(state, phi0, phi1, phi2, 0.0, 0.0, 0.0)
        elif not _attitude_general(state, opts, dth, wr, base, n, coeffs, T, w_ref, poly, block,
                                   mat_inc, mat_rate, tab_c, tab_a, tab_b):
            return -(k + 1)
        if opts[O_RATES] == 1:
            for c in range(3):
                state[S_W_PREV + c] = wr[base + n - 1, c]
        r = state[S_POS:S_POS + 3]
        v = state[S_VEL:S_VEL + 3]
        for c in range(3):
            rmid[c] = r[c] + 0.5 * v[c] * T
        gam = gravitation_eci_nb(rmid, t_mid, j2)
        w1, w0, wm = _position_weights(T, state[S_DT_PREV], state[S_HAVE_PREV] > 0.0)
        for c in range(3):
            v_new = v[c] + (u0, u1, u2)[c] + gam[c] * T
            r[c] += w1 * v_new + w0 * v[c] + wm * state[S_VEL_PREV + c]
            state[S_VEL_PREV + c] = v[c]
            v[c] = v_new
        state[S_DT_PREV] = T
        state[S_HAVE_PREV] = 1.0
        state[S_T] = te
        lat, lon, alt, vn, ve, vd, p0, p1, p2, p3 = eci_to_ned_nb(
            r, v, state[S_Q:S_Q + 4], te - state[S_T0])
        if alt_mode != ALT_FREE:
            if alt_mode == ALT_FIXED:
                alt, vd = h_ref, 0.0
            else:
                he = _external_height_mid(state, h_ext[base + n - 1])
                if he == he:
                    dh = 0.5 * (alt + state[S_POS_PREV + 2]) - he  # at mid-interval
                    alt -= k1 * dh * T
                    vd += k2 * dh * T
            r_i, v_i = ned_to_eci_nb(lat, lon, alt, vn, ve, vd, te - state[S_T0])
            for c in range(3):
                r[c] = r_i[c]
                v[c] = v_i[c]
        state[S_POS_PREV + 2] = alt
        _write_row(out, k, state, lat, lon, alt, vn, ve, vd, p0, p1, p2, p3)
    return n_up
