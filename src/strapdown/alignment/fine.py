r"""Fine alignment by Kalman filter on a stationary base (one- and two-position).

Thesis section 2.4 (initial alignment) and chapter 3 (optimal filtering);
Groves 2nd ed. sec. 14.4.1 ("fine alignment": zero-velocity and zero-
displacement updates of the INS error filter); Titterton & Weston 2nd ed.
sec. 10.3.3-10.3.5 (Kalman-filter alignment, multi-position alignment).

Method
------
The INS (:class:`strapdown.mechanization.navigator.Navigator`, one numba call
over the whole record) is started from the analytic (coarse) alignment of
:mod:`.analytic` and navigates freely; an open-loop (feed-forward) error filter
(:class:`strapdown.estimation.filters.KalmanFilter` with the 15-state phi-angle
model of :class:`strapdown.estimation.error_model.ErrorModel`: position,
velocity, attitude, gyro and accelerometer biases as random constants;
``Phi, Q`` by Van Loan) is updated at ``update_rate`` with

* zero velocity: ``z = v_n_INS``, ``R = zupt_sigma^2 I`` (ZUPT), and
* zero displacement: ``z = p_INS - p_site`` (NED metres), ``R =
  position_sigma^2 I``,

and the attitude is corrected at the end, ``C_true = R(phi_hat) C_INS``.
:func:`strapdown.estimation.integration.integrate` with a ``zupt`` frame does
the same closed-loop, but evaluates the error model at the *measured* specific
force, which on a stationary MEMS record made its heading σ ~20 % optimistic
(see :func:`_open_loop_filter`); the open-loop form is linear enough here
(heading errors of a few degrees, velocity errors of m/s over minutes).

On a stationary base the tilt errors drive the horizontal velocity
(``dv_N' = -g phi_E``, ``dv_E' = g phi_N``), the heading error drives the
east tilt (``phi_E' = ... + Omega_N phi_D - dw_E``): heading is found from the
*rate* of the east tilt, so its σ falls like ``ARW / (Omega_N sqrt(T))`` -- the
analytic gyrocompass σ -- down to the floor set by the east gyro bias,
``sigma_bgE / (Omega_N)`` (heading and east gyro bias are inseparable in
one position: Titterton & Weston sec. 10.3.5; Groves sec. 14.4.1).

Two-position alignment: rotating the IMU by 180° about the vertical half-way
reverses the body-axis gyro biases in the NED frame while the Earth rate and
the heading error do not reverse, which separates them: the σ of the horizontal
gyro biases falls (it stays at its prior in one position) and the heading σ
falls below the one-position floor. :func:`two_position_increments` simulates
such a record exactly (stationary, a turn in place about the vertical, stationary).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray

from .. import earth
from .. import rotation as rot
from ..errors import InputError
from .analytic import MAX_GYROCOMPASS_LATITUDE, AlignmentResult, _check_lat, analytic_alignment
from .imu_input import _select, imu_increments
from .stationarity import check_stationary

__all__ = ["fine_alignment", "two_position_increments", "gyrocompass_sigma",
           "time_to_accuracy"]

_U = earth.RATE


def gyrocompass_sigma(T: ArrayLike, lat: float, arw: float, gyro_bias_sigma: float = 0.0,
                      accel_bias_sigma: float = 0.0, g: float = 9.80665) -> NDArray:
    """Analytic one-position heading σ [rad] after ``T`` s (module notes).

    ``sqrt(arw^2 / T + sigma_bgE^2) / (u cos lat)`` combined with the
    accelerometer term ``tan(lat) sigma_baE / g`` (Groves eq. 14.x discussion;
    the white-noise part is the σ of the mean rate, the bias part the
    unobservable east gyro bias).
    """
    T = np.asarray(T, dtype=float)
    wn = _U * math.cos(lat)
    gyro = np.sqrt(arw ** 2 / T + gyro_bias_sigma ** 2) / wn
    return np.hypot(gyro, math.tan(lat) * accel_bias_sigma / g)


def time_to_accuracy(sigma: pd.DataFrame, accuracy: float, column: str = "heading",
                     start: float | None = None) -> float:
    """Time [s after ``start``, default the first row] from which ``sigma[column]`` stays
    <= ``accuracy``; ``inf`` if it never gets there.
    """
    s = sigma[column].to_numpy()
    t = sigma.index.to_numpy(dtype=float)
    t0 = float(t[0]) if start is None else float(start)
    above = np.flatnonzero(s > accuracy)
    if above.size == 0:
        return float(t[0] - t0)
    k = int(above[-1]) + 1
    return math.inf if k >= s.size else float(t[k] - t0)


def two_position_increments(lat: float, lon: float = 0.0, alt: float = 0.0,
                            heading: float = 0.0, t_static: float = 300.0,
                            t_turn: float = 10.0, rate: float = 100.0,
                            rotation: float = math.pi, t_static2: float | None = None
                            ) -> tuple[NDArray, NDArray, NDArray, pd.DataFrame]:
    """Exact ideal increments of a level IMU: at rest, turned in place, at rest again.

    ``[0, t_static]`` at ``heading``, a constant-rate turn about the local
    vertical by ``rotation`` over ``t_turn`` (a :class:`ConstantTurn` of zero
    speed: the IMU turns about its own centre, so velocity and displacement
    stay zero), then ``t_static2`` (default ``t_static``) at
    ``heading + rotation``. Angles in radians.

    Returns
    -------
    t, dtheta, dv, truth
        Arrays (FRD increments, row 0 zero) and the true ``heading`` [rad] per
        sample (DataFrame indexed by ``t``).
    """
    from ..motion.analytic import ConstantTurn, Stationary

    t2 = t_static if t_static2 is None else float(t_static2)
    dt = 1.0 / float(rate)
    n1, nt, n2 = (int(round(x / dt)) for x in (t_static, t_turn, t2))
    if min(n1, nt, n2) < 1:
        raise InputError("t_static, t_turn and t_static2 must each hold >= 1 sample",
                         column="t_static")
    seg1 = Stationary(lat, lon, alt, 0.0, 0.0, heading)
    inc1 = seg1.imu_increments(np.arange(n1 + 1) * dt).to_numpy()
    turn = ConstantTurn(lat, lon, alt, 0.0, rotation / (nt * dt), heading)
    inc_t = turn.imu_increments(np.arange(nt + 1) * dt).to_numpy()
    seg2 = Stationary(lat, lon, alt, 0.0, 0.0, (heading + rotation) % (2 * math.pi))
    inc2 = seg2.imu_increments(np.arange(n2 + 1) * dt).to_numpy()
    inc = np.vstack([inc1, inc_t[1:], inc2[1:]])
    t = np.arange(inc.shape[0]) * dt
    hdg = np.r_[np.full(n1 + 1, heading), heading + rotation * np.arange(1, nt + 1) / nt,
                np.full(n2, heading + rotation)] % (2 * math.pi)
    return (t, np.ascontiguousarray(inc[:, :3]), np.ascontiguousarray(inc[:, 3:]),
            pd.DataFrame({"heading": hdg}, index=pd.Index(t, name="t")))


def _open_loop_filter(t: NDArray, dtheta: NDArray, dv: NDArray, pva0: list, P0: NDArray,
                      arw: float, vrw: float, update_rate: float, zupt_sigma: float,
                      position_sigma: float, g: float):
    """Free INS over the record + open-loop KF at ``update_rate`` (zero velocity and
    displacement); returns epochs, states, covariances and the INS rows at the epochs.

    The error model is evaluated at the *nominal* stationary forcing,
    ``f_b = C^T [0, 0, -g]`` and ``w_ib_b = C^T w_ie_n`` with the INS attitude
    ``C`` (not the measured, noisy increments): with the measured specific force
    the filter reads the accelerometer white noise as small "manoeuvres" that
    make heading observable, and its heading σ came out ~20 % below the error it
    actually made (STIM300, 30 seeds: rms of error/σ 1.4). ``Phi, Q`` are
    recomputed (Van Loan) only when the attitude has changed by more than 0.5°
    (once for a one-position record; along the turn of a two-position one).
    """
    from ..estimation.error_model import ErrorModel
    from ..estimation.filters import KalmanFilter
    from ..mechanization.navigator import Navigator, NavigatorConfig

    nav = Navigator(pva0, NavigatorConfig(coning_samples=1))
    out = nav.process_arrays(t, dtheta, dv)            # one row per IMU sample (no Python loop)
    t_out = out[:, 0]
    T = float(t[-1] - t[0])
    te = t[0] + np.arange(1, int(math.floor(T * update_rate + 1e-9)) + 1) / update_rate
    k = np.clip(np.searchsorted(t_out, te - 1e-9), 0, t_out.size - 1)
    rows = out[k]
    model = ErrorModel(15, "constant", "constant", noise=dict(arw=arw, vrw=vrw))
    lat0, lon0, h0 = math.radians(pva0[0]), math.radians(pva0[1]), float(pva0[2])
    rm, rn = earth.radii_of_curvature(lat0)
    w_ie_n = earth.earth_rate_n(lat0)
    H = np.zeros((6, 15))
    H[:, :6] = np.eye(6)
    R = np.diag(np.r_[np.full(3, position_sigma ** 2), np.full(3, zupt_sigma ** 2)])
    kf = KalmanFilter(np.zeros(15), P0)
    dt = 1.0 / update_rate
    xs = np.empty((te.size, 15))
    Ps = np.empty((te.size, 15, 15))
    q_ref = None
    Phi = Qd = None
    for i in range(te.size):                          # coarse rate (1-10 Hz), not per sample
        row = rows[i]
        q = row[7:11]
        if q_ref is None or float(rot.quat_angle(rot.quat_mult(rot.quat_conj(q_ref), q))) > \
                math.radians(0.5):
            c = rot.mat_from_quat(q)
            state = {"lat": lat0, "lon": lon0, "alt": h0, "v_n": np.zeros(3), "mat_nb": c}
            f_b = c.T @ np.array([0.0, 0.0, -g])
            w_b = c.T @ w_ie_n
            F = model.F(state, f_b, w_b)
            G = model.G(state)
            Phi, Qd = model.discretize(F, G, model.Qc(), dt)
            q_ref = q
        kf.predict(Phi, Qd)
        dr = np.array([(row[1] - lat0) * (float(rm) + h0),
                       (row[2] - lon0) * (float(rn) + h0) * math.cos(lat0), -(row[3] - h0)])
        z = np.r_[dr, row[4:7]]
        kf.update(z, H, R)
        xs[i] = kf.x
        Ps[i] = kf.P
    return te, xs, Ps, rows


def fine_alignment(imu: Any = None, *, lat: float, lon: float = 0.0, alt: float = 0.0,
                   t: ArrayLike | None = None, dtheta: ArrayLike | None = None,
                   dv: ArrayLike | None = None, t_start: float | None = None,
                   duration: float | None = None, coarse_duration: float | None = None,
                   arw: float | None = None, vrw: float | None = None,
                   gyro_bias_sigma: float | None = None, accel_bias_sigma: float | None = None,
                   update_rate: float = 1.0, zupt_sigma: float = 0.005,
                   position_sigma: float = 0.02, heading_accuracy: float | None = None,
                   check: bool = True, coarse: AlignmentResult | None = None,
                   max_latitude: float = MAX_GYROCOMPASS_LATITUDE,
                   method: str = "fine") -> AlignmentResult:
    """Kalman-filter fine alignment with zero-velocity and zero-displacement updates.

    Parameters
    ----------
    imu, t, dtheta, dv
        IMU data as in :func:`~strapdown.alignment.analytic.analytic_alignment`.
    lat, lon, alt
        Site [deg, deg, m].
    t_start, duration
        Interval to use [s] (default the whole record).
    coarse_duration
        Length [s] of the analytic alignment at the start that initializes the
        filter (default ``min(duration, 60 s)``; for a two-position record it
        must end before the turn).
    arw, vrw
        Noise densities [rad/√s], [m/s/√s] (default: estimated by the coarse
        alignment from the data).
    gyro_bias_sigma, accel_bias_sigma
        Prior σ of the (random-constant) biases [rad/s], [m/s²] (default
        ``0.1 u`` and 1e-3 m/s²).
    update_rate
        Measurement rate [Hz] of the zero-velocity/-displacement updates.
    zupt_sigma, position_sigma
        Measurement σ [m/s], [m] (covering base sway and vibration).
    heading_accuracy
        Target 1σ heading [rad]: ``extra["time_to_accuracy"]`` reports when the
        filter's heading σ reached it (``inf``: not reached).
    check
        Stationarity check of the whole interval (``method="two-position"``:
        of the coarse interval only, the turn is intended).
    coarse
        An existing coarse alignment to start from (skips the coarse step).
    method
        Label stored in the result (``"fine"`` or ``"two-position"``).

    Returns
    -------
    AlignmentResult
        Attitude at the end of the interval; ``sigma`` from the filter;
        ``extra["sigma"]``: DataFrame of the σ over time (``roll, pitch,
        heading`` [rad], ``bg_x .. ba_z``), ``extra["estimates"]`` the
        per-epoch attitude [deg] and sensor-bias estimates,
        ``extra["time_to_accuracy"]`` [s], ``extra["coarse"]`` the coarse result.

    Raises
    ------
    InputError
        As the analytic alignment (latitude, non-stationary coarse interval),
        an interval shorter than two updates, bad options.
    """

    lat_r = _check_lat(lat, max_latitude)
    t, dtheta, dv = imu_increments(imu, t, dtheta, dv)
    rows = _select(t, t_start, duration)
    tw = t[rows]
    T = float(tw[-1] - tw[0])
    if not (update_rate > 0 and math.isfinite(update_rate)):
        raise InputError(f"update rate must be > 0 Hz, got {update_rate!r}", column="update_rate")
    if T * update_rate < 2:
        raise InputError(f"interval {T:.4g} s holds fewer than 2 updates at {update_rate:g} Hz",
                         column="duration")
    if coarse is None:
        cd = min(T, 60.0) if coarse_duration is None else float(coarse_duration)
        coarse = analytic_alignment(t=t, dtheta=dtheta, dv=dv, lat=math.degrees(lat_r), alt=alt,
                                    t_start=float(tw[0]), duration=cd, arw=arw, vrw=vrw,
                                    check=check, max_latitude=max_latitude,
                                    level_only=False)
    if check and method != "two-position":
        # one position: the whole interval must be stationary, not only the coarse part
        rep = check_stationary(t, dtheta, dv, lat_r, alt, rows, arw=arw, vrw=vrw)
        if not rep.stationary:
            raise InputError("base is not stationary over [%.6g, %.6g] s: %s; use a quiet "
                             "interval or method 'two-position' for a record with a turn"
                             % (tw[0], tw[-1], "; ".join(rep.problems)), column="imu")
    # estimated densities get a floor (an ideal, noise-free record would give ~1e-17 and an
    # ill-conditioned filter); 1e-9 rad/sqrt(s) and 1e-7 m/s/sqrt(s) are far below any sensor
    arw_v = (max(float(np.sqrt(np.mean(coarse.arw ** 2))), 1e-9) if arw is None
             else float(arw))
    vrw_v = (max(float(np.sqrt(np.mean(coarse.vrw ** 2))), 1e-7) if vrw is None
             else float(vrw))
    sbg = 0.1 * _U if gyro_bias_sigma is None else float(gyro_bias_sigma)
    sba = 1e-3 if accel_bias_sigma is None else float(accel_bias_sigma)
    for name, v in (("arw", arw_v), ("vrw", vrw_v), ("gyro_bias_sigma", sbg),
                    ("accel_bias_sigma", sba)):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{name} must be finite and > 0, got {v!r}", column=name)
    g = float(earth.normal_gravity(lat_r, alt))
    wn = _U * math.cos(lat_r)
    # prior of the attitude error: the coarse σ inflated (its data are re-used by the
    # filter) plus what unknown biases of the prior size do to a coarse alignment
    s_lvl = 2 * math.hypot(float(max(coarse.sigma[0], coarse.sigma[1])), sba / g)
    s_hdg = 2 * math.hypot(float(coarse.sigma[2]), sbg / wn, math.tan(lat_r) * sba / g)
    s_hdg = min(s_hdg, math.radians(30.0))
    P0 = np.diag(np.r_[np.full(3, position_sigma), np.full(3, zupt_sigma),
                       [s_lvl, s_lvl, s_hdg], np.full(3, sbg), np.full(3, sba)] ** 2)
    r0, p0, h0 = coarse.rph_deg
    pva0 = [math.degrees(lat_r), float(lon), float(alt), 0.0, 0.0, 0.0, r0, p0, h0]
    fil = _open_loop_filter(tw, dtheta[rows], dv[rows], pva0, P0, arw_v, vrw_v, update_rate,
                            zupt_sigma, position_sigma, g)
    te, xs, Ps, nav_rows = fil
    # corrected attitude at each epoch: C_true = R(phi) C_ins (phi-angle convention)
    mats = np.einsum("kij,kjl->kil", rot.mat_from_rotvec(xs[:, 6:9]),
                     rot.mat_from_quat(nav_rows[:, 7:11]))
    rr, pp, hh = rot.rph_from_mat(mats)
    sd = np.sqrt(np.einsum("kii->ki", Ps))
    psi = hh
    sn, sE, sD = sd[:, 6], sd[:, 7], sd[:, 8]
    sig_roll = np.sqrt((np.cos(psi) * sn) ** 2 + (np.sin(psi) * sE) ** 2)
    sig_pitch = np.sqrt((np.sin(psi) * sn) ** 2 + (np.cos(psi) * sE) ** 2)
    idx = pd.Index(te, name="t")
    names = ("bg_x", "bg_y", "bg_z", "ba_x", "ba_y", "ba_z")
    sig = pd.DataFrame({"roll": sig_roll, "pitch": sig_pitch, "heading": sD}, index=idx)
    est = pd.DataFrame({"roll": np.degrees(rr), "pitch": np.degrees(pp),
                        "heading": np.degrees(hh) % 360.0}, index=idx)
    for j, c in enumerate(names):
        sig[c] = sd[:, 9 + j]
        est[c] = xs[:, 9 + j]
    r, p, h = float(rr[-1]), float(pp[-1]), float(hh[-1])
    mat = mats[-1]
    tta = math.nan
    if heading_accuracy is not None:
        if not heading_accuracy > 0:
            raise InputError("heading accuracy must be > 0", column="heading_accuracy")
        tta = time_to_accuracy(sig, float(heading_accuracy), start=float(tw[0]))
    sigma_end = np.array([sig_roll[-1], sig_pitch[-1], sD[-1]])
    extra = {"sigma": sig, "estimates": est, "time_to_accuracy": tta, "coarse": coarse,
             "gyrocompass_sigma": float(gyrocompass_sigma(T, lat_r, arw_v, sbg, sba, g)),
             "prior_sigma": {"att": (s_lvl, s_lvl, s_hdg), "gyro_bias": sbg,
                             "accel_bias": sba, "arw": arw_v, "vrw": vrw_v},
             "updates": int(te.size), "covariance": Ps[-1]}
    w_b = dtheta[rows][1:].sum(axis=0) / T
    f_b = dv[rows][1:].sum(axis=0) / T
    return AlignmentResult(r, p, h % (2 * math.pi), mat, rot.quat_from_mat(mat), sigma_end,
                           np.zeros(3), lat_r, float(alt), float(tw[0]), float(tw[-1]), method,
                           f_b, w_b, np.full(3, arw_v), np.full(3, vrw_v),
                           coarse.stationarity, extra)
