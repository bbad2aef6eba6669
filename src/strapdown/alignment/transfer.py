r"""Transfer alignment of a MEMS SINS from a base INS on the same moving vehicle.

A MEMS SINS whose gyros cannot sense the Earth rate (thesis 3.4, end) cannot
gyrocompass. On a vehicle that carries a better *base* (master) INS it is
aligned by *transfer*: the MEMS (slave) INS is started from the base attitude
combined with a coarse guess of the mounting, and a Kalman filter compares
the two units' outputs while the vehicle manoeuvres (Kain & Cloutier, "Rapid
transfer alignment for tactical weapon applications", AIAA GNC 1989; Groves,
*Principles of GNSS, Inertial, and Multisensor Integrated Navigation
Systems*, 2nd ed., sec. 15.1; Titterton & Weston 2nd ed., ch. 10.4).

Design (why a small dedicated filter instead of :func:`integrate`)
------------------------------------------------------------------
The base output could be turned into "GNSS-like" velocity fixes of the MEMS
point and fed to :func:`strapdown.estimation.integration.integrate` (it has a
lever-arm state). That handles velocity matching, but not the two things that
make transfer alignment what it is: (1) the *mounting misalignment* state,
(2) the *initial correlation* between the MEMS attitude error and the mounting
error (the MEMS starts from ``C_nb_base C_bm_guess``, so its attitude error
*is* the mounting guess error to first order), and (3) attitude matching.
So this module runs its own closed-loop filter, but every piece of it is the
project's: the :class:`~strapdown.mechanization.navigator.Navigator` for the
MEMS mechanization (run in chunks between matching epochs, no Python per
sample), :class:`~strapdown.estimation.error_model.ErrorModel` (``F``, ``G``,
``Qc``, discretization, ``H_position``, ``H_velocity``, navigator correction
and sensor compensation) and :class:`~strapdown.estimation.filters.KalmanFilter`
(Joseph form, χ² gate). Only the three mounting states and the attitude
matching row are added here.

States (21, all *estimated minus true*, the conventions of
:mod:`strapdown.estimation.error_model`)::

    dr_n (3)  dv_n (3)  phi (3)  b_g (3)  b_a (3)  dl_m (3)  dmu (3)

``phi`` is the MEMS attitude error, ``C_nm_est = (I - [phi x]) C_nm``;
``dl_m`` the error of the lever arm used, here the vector *from the MEMS to the
base reference point* in MEMS axes (``l_m = -C_mb l_b``; the ErrorModel
lever-arm state with the base point playing the "antenna"); ``dmu`` the
mounting error resolved in base axes, ``C_bm_est = (I - [dmu x]) C_bm``
with ``C_bm = mat_from_rph(mounting)`` (MEMS axes relative to the base axes,
the same convention as ``IntegrationConfig.vehicle_mounting``).

Dynamics: the phi-angle model of :class:`ErrorModel` (15 + lever arm) with
the lever arm and the mounting random constants (``dmu' = 0``, a rigid mount;
flexure can be added as ``mounting_noise``). Discretized once per matching
interval ``T`` (second-order series of :meth:`ErrorModel.discretize`,
``F`` at the MEMS solution at the interval end with the mean compensated
``f_m = sum dv / T``, ``w_m = sum dtheta / T``).

Initial covariance: with ``phi_0 = C_nb dmu_0 + phi_base`` (MEMS started from
the base attitude and the mounting guess)

.. math:: P_{\phi\phi} = C_{nb} P_\mu C_{nb}^T + \sigma_{b,att}^2 I,\quad
          P_{\phi\mu} = C_{nb} P_\mu .

Measurements (at every base epoch thinned to ``dt_match``, the base
interpolated to the MEMS navigator time):

- velocity matching (:meth:`ErrorModel.H_velocity`):
  ``z_v = v_m + C_nm (w_m x l_m) - w_ie x (C_nm l_m) - v_base``,
  ``H = [0, I, ([C(w x l) x] - [w_ie x][(C l) x]), -C[l x], 0, C[w x] - [w_ie x] C, 0]``;
- position matching (:meth:`ErrorModel.H_position`):
  ``z_r = p_m + C_nm l_m - p_base`` (NED metres), ``H = [I, 0, [(C l) x], 0, 0, C, 0]``;
- attitude matching (optional): with ``C_pred = C_nb,base C_bm_est``,
  ``z_a = -rotvec(C_nm C_pred^T) = phi - C_nb dmu - phi_base``,
  ``H = [0, 0, I, 0, 0, 0, -C_nb]``.

Base INS errors enter as measurement noise (``sigma_base_*``); they are in
truth slowly varying, so keep the attitude-matching σ honest (base attitude
accuracy plus flexure) and its rate low.

Observability (Groves sec. 15.1.2): velocity matching sees the tilt through
``f_n x phi``; the MEMS heading error (and hence the yaw mounting) only when
the specific force changes direction in the horizontal plane — accelerations
and turns. On a straight, constant-speed run the yaw mounting σ stays at its
initial value (the test checks this). Attitude matching observes
``phi - C dmu`` at once but separates the two only through dynamics as well.

Closed loop: after each epoch's updates the navigation part corrects the
navigator (:meth:`ErrorModel.correct_navigator`), biases are accumulated and
used to compensate the following increments, the lever arm used becomes
``l_m - dl_m``, the mounting ``C_bm_est <- R(dmu) C_bm_est``, and the filter
state is reset to zero.

The options, result and MEMS grade are in :mod:`strapdown.alignment.transfer_config`,
the health monitor (lock-out detection and recovery, degraded results) in
:mod:`strapdown.alignment.transfer_health`; the ideal increments of a second IMU at a
lever arm (to simulate the MEMS unit) are
:func:`strapdown.alignment.offset_imu.offset_imu_increments`.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from .. import earth
from .. import rotation as rot
from ..errors import InputError
from ..estimation.error_model import ErrorModel
from ..estimation.filters import KalmanFilter
from ..mechanization.navigator import Navigator, NavigatorConfig
from .transfer_config import TransferConfig, TransferResult
from .transfer_health import _Health, _report

__all__ = ["transfer_align"]


def _base_arrays(base: pd.DataFrame) -> tuple[NDArray, NDArray]:
    need = ["lat", "lon", "alt", "VN", "VE", "VD", "q_w", "q_x", "q_y", "q_z"]
    if not isinstance(base, pd.DataFrame):
        raise InputError("base must be a DataFrame")
    missing = [c for c in need if c not in base.columns]
    if missing:
        raise InputError(f"base trajectory misses columns {', '.join(missing)}", file="base",
                         column=missing[0])
    t = base["t"].to_numpy(float) if "t" in base.columns else base.index.to_numpy(float)
    x = base[need].to_numpy(float).copy()
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(t)):
        raise InputError("base trajectory has non-finite values", file="base")
    if np.any(np.diff(t) <= 0):
        raise InputError("base time stamps must increase strictly", file="base", column="t")
    x[:, :2] = np.radians(x[:, :2])
    q = x[:, 6:10]
    # quaternion sign continuity, so that componentwise interpolation is meaningful
    flip = np.cumprod(np.where(np.sum(q[1:] * q[:-1], axis=1) < 0, -1.0, 1.0))
    q[1:] *= flip[:, None]
    return t, x


def _interp_base(tb: NDArray, xb: NDArray, t: float) -> NDArray:
    """Base state ``[lat, lon, alt, v(3), q(4)]`` at ``t`` (linear; quaternion renormalized;
    adequate for base rates >= 50 Hz, the second-order error of velocity being
    ``a' dt^2 / 8``)."""
    k = int(np.clip(np.searchsorted(tb, t) - 1, 0, len(tb) - 2))
    a = (t - tb[k]) / (tb[k + 1] - tb[k])
    x = (1.0 - a) * xb[k] + a * xb[k + 1]
    x[6:10] /= np.linalg.norm(x[6:10])
    return x


def _w_ie_n(lat: float) -> NDArray:
    return earth.RATE * np.array([math.cos(lat), 0.0, -math.sin(lat)])


def _mems_pva(xb_t: NDArray, c_bm: NDArray, l_b: NDArray, w_m: NDArray
              ) -> tuple[float, float, float, NDArray, NDArray]:
    """MEMS point ``lat, lon`` [rad], ``alt``, ``v_n`` and ``C_nm`` from the base state
    ``xb_t`` (rad), the mounting ``C_bm``, the lever arm ``l_b`` (base axes) and the MEMS
    rate ``w_m`` (MEMS axes): ``v_m = v_b + C_nb ((w_ib_b - C_bn w_ie_n) x l_b)``."""
    c_nb = rot.mat_from_quat(xb_t[6:10])
    r_m, r_n = (float(v) for v in earth.radii_of_curvature(xb_t[0]))
    d_n = c_nb @ l_b
    lat = xb_t[0] + d_n[0] / (r_m + xb_t[2])
    lon = xb_t[1] + d_n[1] / ((r_n + xb_t[2]) * math.cos(xb_t[0]))
    v = xb_t[3:6] + c_nb @ np.cross(c_bm @ w_m - c_nb.T @ _w_ie_n(xb_t[0]), l_b)
    return lat, lon, xb_t[2] - d_n[2], v, c_nb @ c_bm


def _set_navigator(nav: Navigator, lat: float, lon: float, alt: float, v: NDArray,
                   c_nm: NDArray) -> None:
    """Overwrite the position, velocity and attitude of a running NED navigator (re-init)."""
    from ..mechanization import _nav_kernels as nk
    from ..mechanization._attitude_kernels import y_from_quat_nb
    s = nav._state
    new_pos = np.array([lat, lon, alt])
    s[nk.S_POS_PREV:nk.S_POS_PREV + 3] += new_pos - s[nk.S_POS:nk.S_POS + 3]
    s[nk.S_VEL_PREV:nk.S_VEL_PREV + 3] += v - s[nk.S_VEL:nk.S_VEL + 3]
    s[nk.S_POS:nk.S_POS + 3] = new_pos
    s[nk.S_VEL:nk.S_VEL + 3] = v
    q = rot.quat_from_mat(c_nm)
    s[nk.S_Q:nk.S_Q + 4] = q
    y_from_quat_nb(int(nav._opts[nk.O_REP]), np.ascontiguousarray(q, dtype=float),
                   s[nk.S_Y:nk.S_Y + 9])


def _nav_covariance(P: NDArray, ix: dict, IM: slice, c_nb: NDArray, cfg: TransferConfig
                    ) -> None:
    """(Re)build in place the covariance of position, velocity and attitude of a MEMS
    solution started from the base: ``phi = C_nb dmu + phi_base`` (module notes)."""
    for key in ("pos", "vel", "att"):
        P[ix[key], :] = 0.0
        P[:, ix[key]] = 0.0
    # cov(phi, y) = C_nb cov(mu, y) for every other state y (the base errors independent)
    ia = ix["att"]
    P[ia, :] = c_nb @ P[IM, :]
    P[:, ia] = P[ia, :].T
    P[ia, ia] = c_nb @ P[IM, IM] @ c_nb.T + np.eye(3) * cfg.sigma_base_att ** 2
    P[ix["pos"], ix["pos"]] = np.eye(3) * (cfg.sigma_base_pos ** 2 + cfg.sigma_lever_arm ** 2)
    P[ix["vel"], ix["vel"]] = np.eye(3) * cfg.sigma_vel0 ** 2


def transfer_align(imu: Any, base: pd.DataFrame, config: TransferConfig | None = None
                   ) -> TransferResult:
    """Transfer-align a MEMS INS from a base INS trajectory (see the module notes).

    Parameters
    ----------
    imu
        MEMS increments ``(t, dtheta, dv)`` (FRD MEMS axes; row 0 is the
        start time) or an increments DataFrame (``t`` index or column,
        ``dtheta_x..z``, ``dv_x..z``).
    base
        Base INS trajectory (index or column ``t``): ``lat, lon`` [deg],
        ``alt`` [m], ``VN, VE, VD`` [m/s], ``q_w, q_x, q_y, q_z`` (``q_nb``)
        at its rate (>= the matching rate; interpolated linearly); it must
        cover the MEMS start time.
    config
        :class:`TransferConfig` (lever arm and mounting guesses with σ,
        matching options, MEMS grade, lock-out handling).

    Returns
    -------
    TransferResult
        With the rejection report, the health events and the degraded flag
        (module notes, "Health monitor").

    Raises
    ------
    InputError
        Bad or non-overlapping inputs.
    """
    cfg = config or TransferConfig()
    if isinstance(imu, pd.DataFrame):
        t = imu["t"].to_numpy(float) if "t" in imu.columns else imu.index.to_numpy(float)
        gyro = imu[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(float)
        accel = imu[["dv_x", "dv_y", "dv_z"]].to_numpy(float)
    else:
        t, gyro, accel = (np.asarray(a, float) for a in imu)
    t = np.ascontiguousarray(t).reshape(-1)
    gyro = np.ascontiguousarray(gyro).reshape(-1, 3)
    accel = np.ascontiguousarray(accel).reshape(-1, 3)
    if not len(t) == len(gyro) == len(accel) or len(t) < 2 or np.any(np.diff(t) <= 0):
        raise InputError("MEMS t, dtheta, dv need the same number (>= 2) of rows, t increasing")
    tb, xb = _base_arrays(base)
    if not tb[0] <= t[0] <= tb[-1]:
        raise InputError(f"base trajectory [{tb[0]}, {tb[-1]}] s does not cover the MEMS "
                         f"start t = {t[0]} s", file="base", column="t")

    model = ErrorModel(15, "random_walk", "random_walk", lever_arm=True,
                       noise=dict(arw=cfg.arw, vrw=cfg.vrw, gyro_bias=cfg.gyro_bias_instability,
                                  accel_bias=cfg.accel_bias_instability))
    ix = model.index
    nm = model.n                     # 18: ErrorModel states incl. the lever arm
    n = nm + 3                       # + mounting
    IM = slice(nm, n)
    # process noise: ErrorModel's (G Qc G^T is resolved with C_nb below) + mounting walk
    Qc = model.Qc()

    # --- initial state -----------------------------------------------------------------
    x0 = _interp_base(tb, xb, t[0])
    c_nb0 = rot.mat_from_quat(x0[6:10])
    c_bm = rot.mat_from_rph(*np.broadcast_to(np.asarray(cfg.mounting, float), (3,)))
    l_b = np.broadcast_to(np.asarray(cfg.lever_arm, float), (3,)).copy()
    l_m = -c_bm.T @ l_b             # MEMS -> base point, MEMS axes
    lat0, lon0, alt0, v0, c_nm0 = _mems_pva(x0, c_bm, l_b, gyro[1] / (t[1] - t[0]))
    r0, p0, h0 = rot.rph_from_mat(c_nm0)
    pva0 = dict(lat=math.degrees(lat0), lon=math.degrees(lon0), alt=alt0,
                VN=v0[0], VE=v0[1], VD=v0[2], roll=math.degrees(r0), pitch=math.degrees(p0),
                heading=math.degrees(h0))
    nav = Navigator(pva0, NavigatorConfig(coning_samples=cfg.coning_samples))
    nav.process_arrays(t[:1], gyro[:1], accel[:1])

    s_mu = np.broadcast_to(np.asarray(cfg.sigma_mounting, float), (3,))
    P0 = np.zeros((n, n))
    P0[IM, IM] = np.diag(s_mu ** 2)
    P0[ix["gyro_bias"], ix["gyro_bias"]] = np.eye(3) * cfg.sigma_gyro_bias ** 2
    P0[ix["accel_bias"], ix["accel_bias"]] = np.eye(3) * cfg.sigma_accel_bias ** 2
    P0[ix["lever_arm"], ix["lever_arm"]] = np.eye(3) * cfg.sigma_lever_arm ** 2
    _nav_covariance(P0, ix, IM, c_nb0, cfg)
    filt = KalmanFilter(np.zeros(n), P0, gate_probability=cfg.gate_probability)
    health = _Health(cfg)
    events: list[tuple[float, str, str, str]] = []

    # --- matching epochs: base epochs thinned to dt_match, inside the MEMS span -------------
    t_ep = np.arange(t[0] + cfg.dt_match, min(t[-1], tb[-1]) + 1e-9, cfg.dt_match)
    k_ep = np.searchsorted(t, t_ep + 1e-9 * (t[1] - t[0]), side="right") - 1
    sens = np.zeros(nm)              # accumulated bias estimates (closed loop)
    dts = np.r_[0.0, np.diff(t)]
    R_pos = np.eye(3) * cfg.sigma_base_pos ** 2
    R_vel = np.eye(3) * cfg.sigma_base_vel ** 2
    R_att = np.eye(3) * cfg.sigma_base_att ** 2
    rows, innov = [], []
    k_done = 0
    t_prev = t[0]
    for te, k in zip(t_ep, k_ep):
        if k <= k_done:
            continue
        s, e = k_done + 1, k + 1
        gi, ai = model.compensate_arrays(gyro[s:e], accel[s:e], dts[s:e], sens)
        nav.process_arrays(t[s:e], np.ascontiguousarray(gi), np.ascontiguousarray(ai))
        k_done = k
        st = nav._state
        tn = float(st[0])
        T = tn - t_prev
        if T <= 0:
            continue
        # mean compensated rate / specific force over the samples the navigator consumed
        # in (t_prev, t_n] (it holds back the samples of an incomplete attitude update)
        ia = int(np.searchsorted(t, t_prev + 1e-12, side="right"))
        ib = int(np.searchsorted(t, tn + 1e-12, side="right"))
        w_m = gyro[ia:ib].sum(0) / T - sens[ix["gyro_bias"]]
        f_m = accel[ia:ib].sum(0) / T - sens[ix["accel_bias"]]
        t_prev = tn
        row = st[:11].copy()
        c_nm = rot.mat_from_quat(row[7:11])
        # --- time update: ErrorModel F, G, Qc, second-order series over T ---
        F = np.zeros((n, n))
        F[:nm, :nm] = model.F(row, f_m, w_m)
        G = np.zeros((n, model.n_noise + 3))
        G[:nm, :model.n_noise] = model.G(row)
        G[IM, model.n_noise:] = np.eye(3)
        Qcf = np.zeros((model.n_noise + 3,) * 2)
        Qcf[:model.n_noise, :model.n_noise] = Qc
        Qcf[model.n_noise:, model.n_noise:] = np.eye(3) * cfg.mounting_noise ** 2
        Phi, Qd = ErrorModel.discretize(F, G, Qcf, T, "series")
        filt.predict(Phi, Qd)
        # --- measurements: base at the navigator time ---
        xb_t = _interp_base(tb, xb, tn)
        c_nb = rot.mat_from_quat(xb_t[6:10])
        lat = row[1]
        upd = []
        if "position" in cfg.match:
            rm, rn = (float(v) for v in earth.radii_of_curvature(lat))
            h = row[3]
            d_ant = c_nm @ l_m
            z = np.array([(row[1] - xb_t[0]) * (rm + h), ((row[2] - xb_t[1] + np.pi) % (2 * np.pi)
                                                          - np.pi) * (rn + h) * math.cos(lat),
                          -(h - xb_t[2])]) + d_ant
            Hp = np.zeros((3, n))
            Hp[:, :nm] = model.H_position(l_m, c_nm)
            upd.append(("position", z, Hp, R_pos))
        if "velocity" in cfg.match:
            w_ie = _w_ie_n(lat)
            v_pt = row[4:7] + c_nm @ np.cross(w_m, l_m) - np.cross(w_ie, c_nm @ l_m)
            Hv = np.zeros((3, n))
            Hv[:, :nm] = model.H_velocity(l_m, c_nm, w_m, lat)
            upd.append(("velocity", v_pt - xb_t[3:6], Hv, R_vel))
        if "attitude" in cfg.match:
            c_pred = c_nb @ c_bm
            z = -rot.rotvec_from_mat(c_nm @ c_pred.T)
            Ha = np.zeros((3, n))
            Ha[:, ix["att"]] = np.eye(3)
            Ha[:, IM] = -c_nb
            upd.append(("attitude", z, Ha, R_att))
        for name, z, H, R in upd:
            rec = filt.update(z, H, R)
            innov.append((tn, name, bool(rec.accepted), float(rec.nis), int(z.size)))
            health.add(tn, name, bool(rec.accepted))
        # --- closed-loop feedback and reset ---
        dx = filt.x.copy()
        if np.any(dx):
            model.correct_navigator(nav, dx[:nm])
            sens[ix["gyro_bias"]] += dx[ix["gyro_bias"]]
            sens[ix["accel_bias"]] += dx[ix["accel_bias"]]
            l_m = l_m - dx[ix["lever_arm"]]
            # C_bm = (I + [dmu x]) C_bm_est  ->  rotate the estimate by dmu
            c_bm = rot.mat_from_rotvec(dx[IM]) @ c_bm
            filt.x[:] = 0.0
        # --- health: no lock-out ---
        trig = health.trigger(tn) if (cfg.recovery and cfg.gate_probability is not None) \
            else None
        if trig is not None:
            reason, action = trig
            if action == "inflate":
                # the navigation and sensor states; the mounting and lever arm (what the
                # alignment is for) keep their covariance, so that a glitch of the
                # reference cannot be absorbed into them
                k = np.ones(n)
                k[:ix["lever_arm"].start] = math.sqrt(cfg.inflation_factor)
                filt.P = filt.P * np.outer(k, k)
                what = (f"covariance of position, velocity, attitude and biases x "
                        f"{cfg.inflation_factor:g}")
            elif action == "inflate_all":
                filt.P = filt.P * cfg.inflation_factor
                what = f"covariance of all states x {cfg.inflation_factor:g}"
            else:
                lat_r, lon_r, alt_r, v_r, c_nm_r = _mems_pva(xb_t, c_bm, -c_bm @ l_m, w_m)
                d_v = float(np.linalg.norm(nav._state[4:7] - v_r))
                d_a = math.degrees(float(np.linalg.norm(rot.rotvec_from_mat(
                    rot.mat_from_quat(nav._state[7:11]) @ c_nm_r.T))))
                _set_navigator(nav, lat_r, lon_r, alt_r, v_r, c_nm_r)
                _nav_covariance(filt.P, ix, IM, c_nb, cfg)
                what = (f"position, velocity (changed by {d_v:.3g} m/s) and attitude (by "
                        f"{d_a:.3g} deg) from the reference; their covariance re-initialised")
            events.append((tn, reason, action, what))
        st = nav._state
        c_nm = rot.mat_from_quat(st[7:11])
        P = filt.P
        # lever arm in base axes l_b = -C_bm l_m (σ rotated; the mounting σ's share neglected)
        lb_est = -c_bm @ l_m
        Pl = c_bm @ P[ix["lever_arm"], ix["lever_arm"]] @ c_bm.T
        rows.append(np.r_[tn, np.degrees(st[1:3]), st[3:7], np.degrees(rot.rph_from_mat(c_nm)),
                          st[7:11], np.sqrt(np.diag(P)[ix["att"]]),
                          rot.rph_from_mat(c_bm), np.sqrt(np.diag(P)[IM]),
                          lb_est, np.sqrt(np.diag(Pl)),
                          sens[ix["gyro_bias"]], sens[ix["accel_bias"]],
                          np.sqrt(np.diag(P)[ix["gyro_bias"]]),
                          np.sqrt(np.diag(P)[ix["accel_bias"]])])
    if not rows:
        raise InputError("no matching epoch: the MEMS record is shorter than dt_match")
    cols = (["t", "lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading",
             "q_w", "q_x", "q_y", "q_z", "sigma_att_n", "sigma_att_e", "sigma_att_d",
             "mount_roll", "mount_pitch", "mount_yaw", "sigma_mount_x", "sigma_mount_y",
             "sigma_mount_z", "lever_x", "lever_y", "lever_z", "sigma_lever_x",
             "sigma_lever_y", "sigma_lever_z"]
            + [f"bg_{a}" for a in "xyz"] + [f"ba_{a}" for a in "xyz"]
            + [f"sigma_bg_{a}" for a in "xyz"] + [f"sigma_ba_{a}" for a in "xyz"])
    ep = pd.DataFrame(np.array(rows), columns=cols).set_index("t")
    last = ep.iloc[-1]

    def v3(prefix):
        return last[[f"{prefix}{a}" for a in "xyz"]].to_numpy(float)

    inn = pd.DataFrame(innov, columns=["t", "type", "accepted", "nis", "dof"])
    ev = pd.DataFrame(events, columns=["t", "reason", "action", "reset"])
    report, warn = _report(inn, ev, cfg)
    # consistency with the priors: an estimate many prior σ away means the prior (the MEMS
    # grade, the guesses' σ) was too optimistic, and the filter's σ are not to be trusted
    c_bm0 = rot.mat_from_rph(*np.broadcast_to(np.asarray(cfg.mounting, float), (3,)))
    l_b0 = np.broadcast_to(np.asarray(cfg.lever_arm, float), (3,))
    ratios = {"gyro bias": (np.abs(sens[ix["gyro_bias"]]) / cfg.sigma_gyro_bias, "deg/h",
                            np.degrees(sens[ix["gyro_bias"]]) * 3600),
              "accelerometer bias": (np.abs(sens[ix["accel_bias"]]) / cfg.sigma_accel_bias,
                                     "mg", sens[ix["accel_bias"]] / 9.80665e-3),
              "mounting": (np.abs(rot.rotvec_from_mat(c_bm @ c_bm0.T)) / s_mu, "deg",
                           np.degrees(rot.rotvec_from_mat(c_bm @ c_bm0.T))),
              "lever arm": (np.abs(-c_bm @ l_m - l_b0) / cfg.sigma_lever_arm, "m",
                            -c_bm @ l_m - l_b0)}
    report["prior_ratio_max"] = {k: float(v[0].max()) for k, v in ratios.items()}
    for k, (r, unit, val) in ratios.items():
        if r.max() > cfg.max_prior_ratio:
            warn.append(f"the {k} estimate ({', '.join(f'{x:.3g}' for x in val)} {unit} from "
                        f"its prior) is {r.max():.3g} prior sigma away (limit "
                        f"{cfg.max_prior_ratio:g}): its prior sigma is too optimistic "
                        "(MEMS grade or guess sigma), the result is not consistent")
    return TransferResult(
        epochs=ep,
        mounting=last[["mount_roll", "mount_pitch", "mount_yaw"]].to_numpy(float),
        sigma_mounting=v3("sigma_mount_"), lever_arm=v3("lever_"),
        sigma_lever_arm=v3("sigma_lever_"), gyro_bias=v3("bg_"), accel_bias=v3("ba_"),
        sigma_gyro_bias=v3("sigma_bg_"), sigma_accel_bias=v3("sigma_ba_"),
        covariance=filt.P.copy(), innovations=inn,
        info=dict(epochs=len(ep), rejected=int(report["rejected"]), report=report,
                  degraded=bool(warn), warnings=warn),
        events=ev)
