"""Simulated aiding sensors: GNSS, radar-style position fixes, barometer, odometer.

Every simulator takes a *truth trajectory* (a DataFrame indexed by ``t`` [s]
with ``lat, lon`` [deg], ``alt`` [m], ``VN, VE, VD`` [m/s] and the attitude
``q_w, q_x, q_y, q_z`` (``q_nb``) or ``roll, pitch, heading`` [deg], e.g.
:meth:`strapdown.motion.analytic_motion.AnalyticMotion.trajectory`), the parameters
of one sensor (a validated TOML table, SI floats) and a
:class:`numpy.random.Generator`. The same truth, parameters and generator
state give the same output, bit for bit.

The truth is interpolated to the measurement epochs, at the sensor's lever arm, by
:class:`~strapdown.motion.aiding_truth.TruthInterpolator`
(:mod:`strapdown.motion.aiding_truth`); the TOML tables and their validation are in
:mod:`strapdown.motion.aiding_config`.

Sensors
-------
GNSS (:func:`simulate_gnss`)
    Position error in NED at the antenna = white noise (``sigma_horizontal``
    on north and east each, ``sigma_vertical`` on down) + optional first-order
    Gauss-Markov error (``gauss_markov.sigma_*``, ``gauss_markov.tau``) +
    outliers (``outliers.probability`` per epoch and/or explicit
    ``outliers.epochs``: a displacement of exactly ``outliers.magnitude`` in a
    uniformly random 3-D direction, and ``outliers.velocity_magnitude`` on
    the velocity) + jumps (``jumps``: a NED step ``offset`` from time ``t``
    on, cumulative). Velocity error: white noise ``sigma_velocity`` (north,
    east) and ``sigma_velocity_vertical`` (down; default ``sigma_velocity``).
    ``velocity = "differenced"`` instead derives the velocity from the noisy
    positions, like a receiver without Doppler (an RTK rover at 20 Hz, a
    positioning-only device): central differences
    ``v_k = (r_{k+1} - r_{k-1}) / (t_{k+1} - t_{k-1})`` of the measured ECEF
    antenna positions, resolved in NED at fix ``k``; one-sided differences at
    the first and last fix and next to an outage (never across one). Its
    error is correlated with the position error and between epochs two apart
    (lag-2 correlation -1/2 for white noise), and every position error
    (Gauss-Markov, outliers, jumps) shows in it; ``sigma_velocity*`` and
    ``outliers.velocity_magnitude`` are not used. The reported σ per axis is
    ``sqrt(2 σ_w² + 2 σ_g² (1 - exp(-T/τ))) / T`` over the difference span
    ``T`` (``2Δt`` central: ``σ_v = √2 σ_p / (2Δt)`` for white noise ``σ_p``;
    ``Δt`` one-sided), ``σ_w`` and ``σ_g`` the white and Gauss-Markov position σ
    of that axis. A fix without a neighbouring fix is an error.
    The error is applied in ECEF (``r = r_a + mat_en dr_n``) and converted to
    geodetic coordinates, so it is exact, not linearized.

    Latency: the receiver measures at ``t`` and delivers ``latency`` later.
    ``time_tag = "measurement"`` (default): the fix is tagged with its true
    measurement time ``t`` (the index) and ``t_received = t + latency`` is
    given; ``time_tag = "reception"`` (the *stale-tag* model): the fix is
    tagged with its reception time, i.e. the index is ``t_received`` while
    the data are those of ``t_received - latency`` (a time-tag error of
    ``latency``). ``t_received`` is a column whenever ``latency > 0``.

    Outages ``[[t0, t1], ...]``: no fixes with measurement time in
    ``[t0, t1]`` (closed interval). Noise processes run on the full epoch grid
    (through outages), so removing an outage does not change the other fixes.

    Output: the GNSS fix format of :mod:`strapdown.io.gnss_csv` -- index ``t``,
    ``lat, lon`` [deg], ``alt`` [m], ``sigma_n, sigma_e, sigma_d`` [m] (the
    total per-axis σ of the white and Gauss-Markov errors, if
    ``report_sigma``), ``VN, VE, VD`` and ``sigma_vn, sigma_ve, sigma_vd`` (if
    ``velocity``), ``t_received`` (if ``latency > 0``) and a boolean
    ``outlier`` column (simulation truth: the epoch carries an injected
    outlier).

Radar (:func:`simulate_radar`)
    Radar-style external position fixes (the thesis, section 3.3) of the
    vehicle (reflector at ``lever_arm``) from a fixed station at
    ``station = {lat, lon, alt}``, modelled as follows. Geometry in the
    station's NED frame: ``d = mat_ne(station) (r_a - r_s)``, range
    ``rho = |d|``, bearing ``beta = atan2(d_E, d_N)`` (clockwise from north),
    elevation ``eps = atan2(-d_D, hypot(d_N, d_E))``.

    ``mode = "polar"`` (default): ``rho, beta, eps`` are measured with white
    noise ``sigma_range, sigma_bearing, sigma_elevation`` and converted back to
    a position, ``d~ = rho~ [cos eps~ cos beta~, cos eps~ sin beta~,
    -sin eps~]``; the reported covariance is ``J diag(σ²) J^T`` with the
    Jacobian ``J = dd/d(rho, beta, eps)`` at the measured values, rotated to
    the local NED frame at the fix: ``sigma_n, sigma_e, sigma_d`` and the
    covariances ``cov_ne, cov_nd, cov_ed`` [m²]. The measured ``range`` [m],
    ``bearing`` and ``elevation`` [deg] are columns too.

    ``mode = "position"``: the position itself is measured with independent
    NED noise of range-dependent σ, ``σ_h(rho) = hypot(sigma_range,
    rho sigma_bearing)`` on north and east and ``σ_v(rho) = hypot(sigma_range,
    rho sigma_elevation)`` on down (the size of the polar error ellipsoid
    without its orientation). ``max_range``: no fix beyond this true range.

Barometer (:func:`simulate_baro`)
    ``alt_baro = alt + bias + GM + white``: constant ``bias``, first-order
    Gauss-Markov drift (``gauss_markov.sigma``, ``gauss_markov.tau``) and white
    noise ``sigma``. Output columns ``alt`` [m] and ``sigma_alt`` (total σ of
    the random parts, if ``report_sigma``).

Odometer (:func:`simulate_odometer`)
    Forward speed in the body frame of the wheel point,
    ``speed = (1 + scale_factor) v_b[0] + white`` (``sigma``), exactly ``0``
    when the wheel point's speed ``|v_a|`` is below ``rest_speed`` (a real
    odometer reads zero at rest). Signed (negative when reversing). Output
    columns ``speed`` [m/s] and ``sigma_speed``.

Gauss-Markov processes are discretized exactly on the regular epoch grid:
``x_0 ~ N(0, σ²)``, ``x_k = φ x_{k-1} + σ sqrt(1 - φ²) w_k``,
``φ = exp(-Δt/τ)`` (Groves 2nd ed. section 14.2.7 / Maybeck vol. 1 ch. 4).
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike, NDArray
from scipy.signal import lfilter

from .. import earth
from ..config import ConfigError
from .aiding_config import SENSORS, _check_table, _merge, check_aiding
from .aiding_truth import TruthInterpolator, _mtv, _mv, measurement_epochs

__all__ = ["simulate_gnss", "simulate_radar", "simulate_baro", "simulate_odometer",
           "simulate_aiding"]


def _in_intervals(t: NDArray, intervals: Sequence[Sequence[float]]) -> NDArray:
    mask = np.zeros(t.shape, dtype=bool)
    for t0, t1 in intervals:
        mask |= (t >= t0) & (t <= t1)
    return mask


def _gauss_markov(w: NDArray, dt: float, sigma: ArrayLike, tau: float) -> NDArray:
    """Stationary first-order Gauss-Markov samples on a regular grid from N(0,1) draws ``w``.

    ``x_0 = σ w_0``, ``x_k = φ x_{k-1} + σ sqrt(1 - φ²) w_k``, ``φ = exp(-dt/τ)``.
    """
    if w.shape[0] == 0:
        return np.zeros_like(w)
    phi = math.exp(-dt / tau) if math.isfinite(tau) else 1.0
    u = w * math.sqrt(max(0.0, 1.0 - phi * phi))
    u[0] = w[0]
    return lfilter([1.0], [1.0, -phi], u, axis=0) * np.asarray(sigma, dtype=np.float64)


def _unit(v: NDArray) -> NDArray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0.0, n, 1.0)


def _prepare(sensor: str, truth, params, body_rate) -> tuple[dict, TruthInterpolator, NDArray]:
    p = _merge(sensor, params)
    if not _check_table(sensor, p, None):
        raise ConfigError(f"no rate given for the {sensor}; expected e.g. rate = \"1 Hz\"",
                          key=f"{sensor}.rate")
    interp = truth if isinstance(truth, TruthInterpolator) else TruthInterpolator(truth,
                                                                                   body_rate)
    return p, interp, measurement_epochs(interp.t0, interp.t1, float(p["rate"]))


def _rng(rng: np.random.Generator | None) -> np.random.Generator:
    if rng is None:
        raise TypeError("rng is required: pass a numpy.random.Generator "
                        "(e.g. numpy.random.default_rng(seed)) for reproducible output")
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    return rng


def _frame(t: NDArray, columns: dict[str, NDArray], sensor: str) -> pd.DataFrame:
    df = pd.DataFrame(columns, index=pd.Index(t, name="t"))
    df.attrs["sensor"] = sensor
    return df


def _apply_ned(state: dict[str, NDArray], d_n: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """Geodetic position of ``r_e + mat_en d_n`` (exact, not linearized)."""
    r = state["r_e"] + _mv(earth.mat_en(state["lat"], state["lon"]), d_n)
    return earth.ecef_to_lla(r)


# ----------------------------------------------------------------------------- GNSS
def _differenced_velocity(t: NDArray, grid: NDArray, r_e: NDArray, lat: NDArray, lon: NDArray,
                          sigma_white: NDArray, sigma_gm: NDArray, tau: float
                          ) -> tuple[NDArray, NDArray]:
    """NED velocity by differencing measured ECEF positions, and its σ per axis.

    ``grid`` holds the indices of the fixes ``t`` on the full epoch grid (so that
    fixes on either side of an outage are not differenced across it). Central
    differences ``(r_{k+1} - r_{k-1}) / (t_{k+1} - t_{k-1})`` where both
    neighbours exist, one-sided differences at the ends of a run of fixes. The
    difference is resolved in NED at the measured position of fix ``k``. σ² of a
    difference over ``T`` of white (``σ_w``) plus Gauss-Markov (``σ_g``, ``τ``)
    position errors: ``(2 σ_w² + 2 σ_g² (1 - exp(-T/τ))) / T²``.

    Raises
    ------
    ConfigError
        A fix with no neighbouring fix to difference with (isolated between
        outages, or a single fix in all).
    """
    n = t.size
    prev = np.zeros(n, dtype=bool)
    nxt = np.zeros(n, dtype=bool)
    if n > 1:
        adjacent = np.diff(grid) == 1
        prev[1:] = adjacent
        nxt[:-1] = adjacent
    alone = ~(prev | nxt)
    if alone.any():
        k = int(np.flatnonzero(alone)[0])
        raise ConfigError(f"velocity = \"differenced\": the GNSS fix at t = {t[k]!r} s has no "
                          "neighbouring fix to difference with (isolated between outages); "
                          "shorten the outages or use velocity = true",
                          key="gnss.velocity")
    i0 = np.arange(n) - prev            # previous fix where it exists, else this one
    i1 = np.arange(n) + nxt             # next fix where it exists, else this one
    span = t[i1] - t[i0]
    v_e = (r_e[i1] - r_e[i0]) / span[:, None]
    v_n = _mtv(earth.mat_en(lat, lon), v_e)
    tau = float(tau)
    decor = 1.0 - np.exp(-span / tau) if math.isfinite(tau) else np.zeros(n)
    var = (2.0 * sigma_white[None, :] ** 2
           + 2.0 * sigma_gm[None, :] ** 2 * decor[:, None]) / span[:, None] ** 2
    return v_n, np.sqrt(var)


def simulate_gnss(truth: pd.DataFrame | TruthInterpolator,
                  params: Mapping[str, Any] | None = None,
                  rng: np.random.Generator | None = None, *,
                  body_rate: pd.DataFrame | ArrayLike | None = None) -> pd.DataFrame:
    """Simulate GNSS position (and velocity) fixes from a truth trajectory.

    Parameters
    ----------
    truth
        Truth DataFrame (see :class:`TruthInterpolator`) or an interpolator.
    params
        The ``[gnss]`` table validated by :func:`validate_aiding` (SI), or a
        partial dict of SI values over the defaults of :data:`GNSS_SCHEMA`
        (``rate`` is required).
    rng
        Random generator; all draws are made on the full epoch grid in a fixed
        order whatever the parameters.
    body_rate
        Optional ``w_ib_b`` for the lever-arm velocity (see
        :class:`TruthInterpolator`).

    Returns
    -------
    pandas.DataFrame
        GNSS fixes (module notes): index ``t``; ``lat, lon, alt``, σ columns,
        velocity columns, ``t_received`` if ``latency > 0``, ``outlier``.
    """
    rng = _rng(rng)
    p, interp, t = _prepare("gnss", truth, params, body_rate)
    n = t.size
    dt = 1.0 / float(p["rate"])
    w_pos = rng.standard_normal((n, 3))
    w_gm = rng.standard_normal((n, 3))
    w_vel = rng.standard_normal((n, 3))
    u_out = rng.random(n)
    dir_pos = _unit(rng.standard_normal((n, 3)))
    dir_vel = _unit(rng.standard_normal((n, 3)))

    sh, sv = p["sigma_horizontal"], p["sigma_vertical"]
    gm = p["gauss_markov"]
    svh = p["sigma_velocity"]
    svv = svh if p["sigma_velocity_vertical"] is None else p["sigma_velocity_vertical"]
    sig_gm = np.array([gm["sigma_horizontal"], gm["sigma_horizontal"], gm["sigma_vertical"]])
    err = w_pos * np.array([sh, sh, sv]) + _gauss_markov(w_gm, dt, sig_gm, gm["tau"])
    verr = w_vel * np.array([svh, svh, svv])

    out = p["outliers"]
    outlier = u_out < out["probability"]
    for i, te in enumerate(out["epochs"]):
        k = int(np.argmin(np.abs(t - te))) if n else -1
        if k < 0 or abs(t[k] - te) > 0.5 * dt:
            raise ConfigError(f"no GNSS epoch within half a period of the outlier time {te!r} s "
                              f"(epochs cover [{interp.t0!r}, {interp.t1!r}] s at "
                              f"{p['rate']!r} Hz)", key=f"gnss.outliers.epochs[{i}]")
        outlier[k] = True
    err[outlier] += out["magnitude"] * dir_pos[outlier]
    verr[outlier] += out["velocity_magnitude"] * dir_vel[outlier]
    for jump in p["jumps"]:
        err[t >= jump["t"]] += np.asarray(jump["offset"], dtype=np.float64)

    keep = ~_in_intervals(t, p["outages"])
    grid = np.flatnonzero(keep)
    t, err, verr, outlier = t[keep], err[keep], verr[keep], outlier[keep]
    state = interp.state(t, p["lever_arm"])
    r_meas = state["r_e"] + _mv(earth.mat_en(state["lat"], state["lon"]), err)
    lat, lon, alt = earth.ecef_to_lla(r_meas)
    cols: dict[str, NDArray] = {"lat": np.degrees(lat), "lon": np.degrees(lon), "alt": alt}
    if p["report_sigma"]:
        s_h, s_v = math.hypot(sh, sig_gm[0]), math.hypot(sv, sig_gm[2])
        cols.update(sigma_n=np.full(t.size, s_h), sigma_e=np.full(t.size, s_h),
                    sigma_d=np.full(t.size, s_v))
    if p["velocity"] == "differenced":
        v, sig_v = _differenced_velocity(t, grid, r_meas, lat, lon, np.array([sh, sh, sv]),
                                         sig_gm, float(gm["tau"]))
        cols.update(VN=v[:, 0], VE=v[:, 1], VD=v[:, 2])
        if p["report_sigma"]:
            cols.update(sigma_vn=sig_v[:, 0], sigma_ve=sig_v[:, 1], sigma_vd=sig_v[:, 2])
    elif p["velocity"]:
        v = state["v_n"] + verr
        cols.update(VN=v[:, 0], VE=v[:, 1], VD=v[:, 2])
        if p["report_sigma"]:
            cols.update(sigma_vn=np.full(t.size, svh), sigma_ve=np.full(t.size, svh),
                        sigma_vd=np.full(t.size, svv))
    latency = float(p["latency"])
    t_received = t + latency
    if latency > 0.0:
        cols["t_received"] = t_received
    cols["outlier"] = outlier
    index = t_received if p["time_tag"] == "reception" else t
    df = _frame(index, cols, "gnss")
    df.attrs["time_tag"] = p["time_tag"]
    return df


# ----------------------------------------------------------------------------- radar
def _radar_geometry(d: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    rho = np.linalg.norm(d, axis=-1)
    beta = np.arctan2(d[:, 1], d[:, 0])
    eps = np.arctan2(-d[:, 2], np.hypot(d[:, 0], d[:, 1]))
    return rho, beta, eps


def simulate_radar(truth: pd.DataFrame | TruthInterpolator,
                   params: Mapping[str, Any] | None = None,
                   rng: np.random.Generator | None = None, *,
                   body_rate: pd.DataFrame | ArrayLike | None = None) -> pd.DataFrame:
    """Simulate radar-style position fixes from a fixed station (module notes).

    Parameters are as in :func:`simulate_gnss` with the ``[radar]`` table
    (:data:`RADAR_SCHEMA`; ``rate`` and ``station.lat``, ``station.lon`` are
    required).

    Returns
    -------
    pandas.DataFrame
        Index ``t``; ``lat, lon`` [deg], ``alt`` [m]; ``sigma_n, sigma_e,
        sigma_d`` [m] (if ``report_sigma``); in ``polar`` mode also
        ``cov_ne, cov_nd, cov_ed`` [m²] (if ``report_sigma``) and the measured
        ``range`` [m], ``bearing``, ``elevation`` [deg].
    """
    rng = _rng(rng)
    p, interp, t = _prepare("radar", truth, params, body_rate)
    n = t.size
    w = rng.standard_normal((n, 3))
    st = p["station"]
    r_s = earth.lla_to_ecef(st["lat"], st["lon"], st["alt"])
    m_es = earth.mat_en(st["lat"], st["lon"])            # station NED -> ECEF
    keep = ~_in_intervals(t, p["outages"])
    t, w = t[keep], w[keep]
    state = interp.state(t, p["lever_arm"])
    d = _mtv(m_es, state["r_e"] - r_s)
    rho, beta, eps = _radar_geometry(d)
    if p["max_range"] is not None:
        inside = rho <= p["max_range"]
        t, w, d, rho, beta, eps = t[inside], w[inside], d[inside], rho[inside], beta[inside], \
            eps[inside]
        state = {k: v[inside] for k, v in state.items()}
    sr, sb, se = p["sigma_range"], p["sigma_bearing"], p["sigma_elevation"]
    cols: dict[str, NDArray] = {}
    if p["mode"] == "polar":
        rho_m = rho + sr * w[:, 0]
        beta_m = beta + sb * w[:, 1]
        eps_m = eps + se * w[:, 2]
        cb, sb_, ce, se_ = np.cos(beta_m), np.sin(beta_m), np.cos(eps_m), np.sin(eps_m)
        d_m = rho_m[:, None] * np.column_stack([ce * cb, ce * sb_, -se_])
        r_m = r_s + _mv(m_es, d_m)
        lat, lon, alt = earth.ecef_to_lla(r_m)
        cols.update(lat=np.degrees(lat), lon=np.degrees(lon), alt=alt)
        if p["report_sigma"]:
            jac = np.empty((t.size, 3, 3))
            jac[:, :, 0] = np.column_stack([ce * cb, ce * sb_, -se_])
            jac[:, :, 1] = rho_m[:, None] * np.column_stack([-ce * sb_, ce * cb,
                                                             np.zeros(t.size)])
            jac[:, :, 2] = rho_m[:, None] * np.column_stack([-se_ * cb, -se_ * sb_, -ce])
            p_s = (jac * np.array([sr, sb, se]) ** 2) @ np.swapaxes(jac, 1, 2)  # J S J^T
            m_ns = np.swapaxes(earth.mat_en(lat, lon), 1, 2) @ m_es   # station NED -> local NED
            p_n = m_ns @ p_s @ np.swapaxes(m_ns, 1, 2)
            cols.update(sigma_n=np.sqrt(p_n[:, 0, 0]), sigma_e=np.sqrt(p_n[:, 1, 1]),
                        sigma_d=np.sqrt(p_n[:, 2, 2]), cov_ne=p_n[:, 0, 1],
                        cov_nd=p_n[:, 0, 2], cov_ed=p_n[:, 1, 2])
        cols.update(range=rho_m, bearing=np.degrees(beta_m), elevation=np.degrees(eps_m))
    else:
        s_h = np.hypot(sr, rho * sb)
        s_v = np.hypot(sr, rho * se)
        lat, lon, alt = _apply_ned(state, w * np.column_stack([s_h, s_h, s_v]))
        cols.update(lat=np.degrees(lat), lon=np.degrees(lon), alt=alt)
        if p["report_sigma"]:
            cols.update(sigma_n=s_h, sigma_e=s_h.copy(), sigma_d=s_v)
    df = _frame(t, cols, "radar")
    df.attrs["mode"] = p["mode"]
    return df


# ----------------------------------------------------------------------------- baro
def simulate_baro(truth: pd.DataFrame | TruthInterpolator,
                  params: Mapping[str, Any] | None = None,
                  rng: np.random.Generator | None = None, *,
                  body_rate: pd.DataFrame | ArrayLike | None = None) -> pd.DataFrame:
    """Simulate barometric height ``alt + bias + Gauss-Markov + white`` (module notes).

    Returns
    -------
    pandas.DataFrame
        Index ``t``; ``alt`` [m] and ``sigma_alt`` [m] (if ``report_sigma``).
    """
    rng = _rng(rng)
    p, interp, t = _prepare("baro", truth, params, body_rate)
    n = t.size
    w = rng.standard_normal(n)
    w_gm = rng.standard_normal(n)
    gm = p["gauss_markov"]
    err = p["bias"] + p["sigma"] * w + _gauss_markov(w_gm, 1.0 / p["rate"], gm["sigma"],
                                                     gm["tau"])
    keep = ~_in_intervals(t, p["outages"])
    t, err = t[keep], err[keep]
    state = interp.state(t, p["lever_arm"])
    cols = {"alt": state["alt"] + err}
    if p["report_sigma"]:
        cols["sigma_alt"] = np.full(t.size, math.hypot(p["sigma"], gm["sigma"]))
    return _frame(t, cols, "baro")


# ----------------------------------------------------------------------------- odometer
def simulate_odometer(truth: pd.DataFrame | TruthInterpolator,
                      params: Mapping[str, Any] | None = None,
                      rng: np.random.Generator | None = None, *,
                      body_rate: pd.DataFrame | ArrayLike | None = None) -> pd.DataFrame:
    """Simulate an odometer: forward body speed with scale factor and noise, 0 at rest.

    ``speed = (1 + scale_factor) (mat_bn v_n)[0] + sigma w`` of the wheel point
    at ``lever_arm``; exactly 0 where its true speed is below ``rest_speed``.
    The truth needs an attitude.

    Returns
    -------
    pandas.DataFrame
        Index ``t``; ``speed`` [m/s] and ``sigma_speed`` [m/s] (if
        ``report_sigma``).
    """
    rng = _rng(rng)
    p, interp, t = _prepare("odometer", truth, params, body_rate)
    w = rng.standard_normal(t.size)
    keep = ~_in_intervals(t, p["outages"])
    t, w = t[keep], w[keep]
    state = interp.state(t, p["lever_arm"], attitude=True)
    v_b = _mtv(state["mat_eb"], state["v_e"])         # v_b = mat_be v_e
    rest = np.linalg.norm(state["v_e"], axis=1) < p["rest_speed"]
    speed = (1.0 + p["scale_factor"]) * v_b[:, 0] + p["sigma"] * w
    speed[rest] = 0.0
    cols = {"speed": speed}
    if p["report_sigma"]:
        cols["sigma_speed"] = np.full(t.size, float(p["sigma"]))
    return _frame(t, cols, "odometer")


# ----------------------------------------------------------------------------- all
_SIMULATORS = {"gnss": simulate_gnss, "radar": simulate_radar, "baro": simulate_baro,
               "odometer": simulate_odometer}


def simulate_aiding(truth: pd.DataFrame, config: Mapping[str, Any],
                    rng: np.random.Generator | Mapping[str, np.random.Generator], *,
                    body_rate: pd.DataFrame | ArrayLike | None = None
                    ) -> dict[str, pd.DataFrame]:
    """Simulate every enabled aiding sensor of a validated configuration.

    Parameters
    ----------
    truth
        Truth trajectory DataFrame (see :class:`TruthInterpolator`).
    config
        Validated tables (:func:`validate_aiding`, or :func:`strapdown.config.validate`
        with :data:`AIDING_SCHEMA` inside a larger schema); keys other than
        ``gnss, radar, baro, odometer`` are ignored; a table whose ``rate`` is
        ``None`` (or an absent table) is not simulated.
    rng
        A random generator, from which each sensor gets its own child
        generator (:meth:`numpy.random.Generator.spawn`, in the order of
        :data:`SENSORS`, spawned whether or not the sensor is enabled, so
        enabling one sensor does not change the noise of another); or a
        mapping from sensor name to its generator (e.g. children of the run's
        :class:`numpy.random.SeedSequence`), which must hold every enabled
        sensor.
    body_rate
        Optional ``w_ib_b`` (see :class:`TruthInterpolator`).

    Returns
    -------
    dict
        Sensor name to DataFrame, for the enabled sensors only.
    """
    enabled = check_aiding(config)
    if isinstance(rng, Mapping):
        missing = [s for s in enabled if s not in rng]
        if missing:
            raise TypeError(f"rng has no generator for the enabled sensor '{missing[0]}'")
        children = {s: _rng(rng[s]) for s in enabled}
    else:
        children = dict(zip(SENSORS, _rng(rng).spawn(len(SENSORS))))
    if not enabled:
        return {}
    interp = TruthInterpolator(truth, body_rate)
    return {s: _SIMULATORS[s](interp, config[s], children[s]) for s in enabled}
