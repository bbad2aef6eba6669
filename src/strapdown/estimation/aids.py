"""Aiding measurements of the INS/GNSS integration: each aid's input check and model.

Every aid is one class with the epochs it contributes (``t``) and a
``measurements(ctx, row, dt_al)`` method that returns the :class:`Measurement`
objects of one epoch at the navigator state ``ctx.nav_state`` (the navigator
is at ``t_n = t_e - dt_al``); the integration pipeline
(:mod:`strapdown.estimation.pipeline`) gates and applies them. ``ctx``
provides ``nav_state, model, lever, latency, sens, closed, w_last, f_last,
wheel, mat_vb, n``. Models (Groves 2nd ed. ch. 14-16):

- GNSS position ``z_r = p_ant_ins - p_gnss`` (NED metres at the INS point) and
  velocity ``z_v = v_ant_ins - v_gnss`` (:func:`_gnss_meas_nb`,
  :meth:`ErrorModel.H_position`, :meth:`ErrorModel.H_velocity`), the INS
  antenna state carried to the fix time with the INS acceleration
  ``a_n = C_nb f_b + g_n``: ``z_v += a_n dt``, ``z_r += a_n dt² / 2`` with
  ``dt = dt_al - latency`` (without it a braking car at ``dt_al = 0.11 s``
  shows ``-a dt_al``: 0.1-0.3 m/s in the velocity innovation, read by the
  filter as an accelerometer bias);
- barometric height ``z_h = h_ins - v_D (-dt_al) - h_baro``, ``H = -e_D``;
- zero-velocity update ``z = v_n``, ``H = [0, I, 0 ...]``;
- odometer forward speed and the non-holonomic constraint (lateral and
  vertical velocity zero) on the vehicle axes of the wheel point
  (:meth:`ErrorModel.H_body_velocity`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .. import rotation as rot
from ..earth import RATE as EARTH_RATE
from ..errors import InputError
from ..io.gnss_csv import find_stale
from ..mechanization import _nav_kernels as nk
from ._integration_kernels import _acceleration_n_nb, _gnss_meas_nb
from .error_model import ErrorModel

__all__ = ["Measurement", "GnssAid", "velocity_is_differenced", "BaroAid", "ZuptAid", "OdometerAid", "NhcAid",
           "check_aid", "aid_times"]


@dataclass
class Measurement:
    """One update: ``z = H x + v``, ``v ~ N(0, R)``; ``states``: the states the aid
    observes directly (those a reset re-initialises); ``value``: the aid's own
    measured quantity where a reset or the health monitor needs it."""

    aid: str
    row: int
    z: np.ndarray
    H: np.ndarray
    R: np.ndarray
    states: tuple
    value: np.ndarray | None = None


def aid_times(df: pd.DataFrame) -> np.ndarray:
    """Epoch times of an aiding frame (column ``t`` or the index)."""
    return df["t"].to_numpy(float) if "t" in df.columns else df.index.to_numpy(float)


def check_aid(df: pd.DataFrame, name: str, cols: list[str], sig: list[str],
              t0: float, t1: float, sigma_default: float | None = None
              ) -> dict[str, np.ndarray]:
    """Columns of an aiding frame, checked (time in span and increasing, finite values,
    σ finite and > 0); σ columns absent from the frame take ``sigma_default`` if given."""
    if not isinstance(df, pd.DataFrame):
        raise InputError(f"{name} must be a DataFrame")
    missing = [c for c in cols + sig if c not in df.columns
               and not (c in sig and sigma_default is not None)]
    if missing:
        raise InputError(f"{name} misses columns {', '.join(missing)}", file=name,
                         column=missing[0])
    t = aid_times(df)
    out = {"t": t}
    bad_t = ~np.isfinite(t)
    if bad_t.any():
        k = int(np.argmax(bad_t))
        raise InputError(f"{name} time is not finite", file=name, row=k, column="t")
    out_of_span = (t < t0) | (t > t1)
    if out_of_span.any():
        k = int(np.argmax(out_of_span))
        raise InputError(f"{name} epoch t = {t[k]!r} s is outside the IMU time span "
                         f"[{t0!r}, {t1!r}] s", file=name, row=k, column="t")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0)) + 1
        raise InputError(f"{name} epochs out of order: t = {t[k]!r} s follows {t[k - 1]!r} s",
                         file=name, row=k, column="t")
    for c in cols:
        v = df[c].to_numpy(float)
        if not np.all(np.isfinite(v)):
            k = int(np.argmax(~np.isfinite(v)))
            raise InputError(f"{name} value is not finite", file=name, row=k, column=c)
        out[c] = v
    for c in sig:
        v = df[c].to_numpy(float) if c in df.columns else np.full(len(t), float(sigma_default))
        bad = ~(np.isfinite(v) & (v > 0))
        if bad.any():
            k = int(np.argmax(bad))
            raise InputError(f"{name} sigma must be finite and > 0, got {v[k]!r}", file=name,
                             row=k, column=c)
        out[c] = v
    return out


_POS, _VEL = (0, 1, 2), (3, 4, 5)


class GnssAid:
    """GNSS position (and velocity, when the frame has ``VN, VE, VD``) fixes.

    A velocity that is the difference of the fixes' own positions
    (:func:`velocity_is_differenced`) carries no information the positions do not,
    and its noise is correlated with theirs and between epochs; used as an
    independent measurement it makes the filter overconfident (a slow rover with
    20 Hz RTK positions: the unobservable height/lever-arm split drifts 2 m with a
    0.4 m σ). It is not used (``velocity_derived``).

    Stale epochs — position, velocity and σ repeating the previous epoch
    exactly (:func:`strapdown.io.gnss_csv.find_stale`; a receiver that re-sends
    its last fix), or flagged in a ``stale`` column — are not measurements and
    are skipped (counted in ``n_stale``); ``Measurement.row`` is the row of the
    input frame."""

    kind = 0

    def __init__(self, gnss: pd.DataFrame | None, t0: float, t1: float) -> None:
        if gnss is None:
            gnss = pd.DataFrame({c: [] for c in ("t", "lat", "lon", "alt", "sigma_n",
                                                 "sigma_e", "sigma_d")})
        g = check_aid(gnss, "gnss", ["lat", "lon", "alt"], ["sigma_n", "sigma_e", "sigma_d"],
                      t0, t1)
        self.has_vel = all(c in gnss.columns for c in ("VN", "VE", "VD"))
        if self.has_vel:
            g.update(check_aid(gnss, "gnss", ["VN", "VE", "VD"],
                               ["sigma_vn", "sigma_ve", "sigma_vd"], t0, t1))
        #: the velocity is the difference of the positions (not an independent measurement)
        self.velocity_derived = self.has_vel and velocity_is_differenced(g)
        if self.velocity_derived:
            self.has_vel = False
        cols = [g[c] for c in ("lat", "lon", "alt", "sigma_n", "sigma_e", "sigma_d")]
        if self.has_vel:
            cols += [g[c] for c in ("VN", "VE", "VD", "sigma_vn", "sigma_ve", "sigma_vd")]
        stale = find_stale(np.column_stack(cols)) if len(g["t"]) else np.zeros(0, bool)
        if "stale" in gnss.columns:
            stale |= gnss["stale"].to_numpy(bool)
        keep = ~stale
        self.n_stale = int(stale.sum())
        self.frame_rows = np.flatnonzero(keep)
        g = {c: v[keep] for c, v in g.items()}
        self.t = g["t"]
        # compact per-fix storage (a day at 10 Hz: 864000 fixes): ``meas`` (k, 3)
        # ``[lat, lon, alt]`` (rad, rad, m), (k, 6) with ``VN, VE, VD`` when the velocity
        # is used (:func:`_gnss_meas_nb` reads ``gnss[3:6]`` only then); the σ² of the
        # diagonal noise covariances (k, 3) -- the matrices are built at the epoch
        # (:meth:`noise_position`, :meth:`noise_velocity`)
        self.meas = np.ascontiguousarray(np.column_stack(
            [np.radians(g["lat"]), np.radians(g["lon"]), g["alt"]]
            + ([g["VN"], g["VE"], g["VD"]] if self.has_vel else [])))
        #: σ² of the north, east, down position [m²], (k, 3)
        self.var_r = np.column_stack([g[c] ** 2 for c in ("sigma_n", "sigma_e", "sigma_d")])
        #: σ² of the velocity [m²/s²], (k, 3); None without a velocity
        self.var_v = (np.column_stack([g[c] ** 2 for c in ("sigma_vn", "sigma_ve", "sigma_vd")])
                      if self.has_vel else None)

    def noise_position(self, row: int) -> np.ndarray:
        """Position noise covariance ``R_r = diag(σ_N², σ_E², σ_D²)`` [m²] of fix ``row``."""
        return np.diag(self.var_r[row])

    def noise_velocity(self, row: int) -> np.ndarray:
        """Velocity noise covariance ``R_v = diag(σ_VN², σ_VE², σ_VD²)`` [m²/s²] of fix ``row``."""
        return np.diag(self.var_v[row])

    def lever_latency(self, ctx) -> tuple[np.ndarray, float]:
        """Lever arm and latency used: the configured ones minus their estimated errors
        (the states are used minus true, fed back like the sensor errors)."""
        model = ctx.model
        lev, tau = ctx.lever, ctx.latency
        if ctx.closed and model.lever_arm:
            lev = ctx.lever - ctx.sens[model.index["lever_arm"]]
        if ctx.closed and model.latency:
            tau = ctx.latency - float(ctx.sens[model.index["latency"]][0])
        return lev, tau

    def measurements(self, ctx, row: int, dt_al: float) -> list[Measurement]:
        s = ctx.nav_state
        model = ctx.model
        lev, tau = self.lever_latency(ctx)
        z, H, zv, Hv = _gnss_meas_nb(s, lev, ctx.w_last, self.meas[row], dt_al - tau, ctx.n,
                                     model.ncore, self.has_vel)
        if model.lever_arm:
            # first-estimate Jacobian: the lever-arm-dependent columns (attitude, gyro
            # bias) at the configured lever arm, not at the fed-back estimate — with the
            # estimate the rotating linearization point makes the heading look observable
            # at rest (0.9 deg after 10 s from 2 cm fixes; truly it is not: a heading
            # error and a lever-arm error move the antenna alike; Huang et al. 2008)
            lev_j = ctx.lever
            _, H, _, Hv = _gnss_meas_nb(s, lev_j, ctx.w_last, self.meas[row], dt_al - tau,
                                        ctx.n, model.ncore, self.has_vel)
        else:
            lev_j = lev
        # the fix is the antenna state at t_g - tau, the navigator is at t_g - dt_al
        a_n = _acceleration_n_nb(s, ctx.f_last)
        dt_e = dt_al - tau
        zv += a_n * dt_e
        z += 0.5 * a_n * dt_e * dt_e
        if model.misalignment or model.lever_arm or model.latency:
            _gnss_optional_columns(model, s, lev_j, ctx.w_last, H, Hv,
                                   a_n if model.latency else None)
        fr = int(self.frame_rows[row])
        out = [Measurement("gnss_pos", fr, z, H, self.noise_position(row), _POS)]
        if self.has_vel:
            out.append(Measurement("gnss_vel", fr, zv, Hv, self.noise_velocity(row), _VEL,
                                   self.meas[row, 3:6].copy()))
        return out


def velocity_is_differenced(g: dict[str, np.ndarray], min_epochs: int = 10,
                            tolerance: float = 0.05) -> bool:
    """True when the GNSS velocity equals a finite difference of the positions.

    Horizontal central differences ``(p_{k+1} - p_{k-1}) / (t_{k+1} - t_{k-1})``
    and backward differences ``(p_k - p_{k-1}) / (t_k - t_{k-1})`` (north and
    east metres from the latitude/longitude differences on a sphere: 0.2 % of scale,
    far below the tolerance) are compared with
    ``VN, VE`` at the epochs inside the record; the velocity is *derived* when the
    median deviation of either is below ``tolerance`` times the median velocity σ
    (a Doppler velocity differs from them by the position noise over the
    interval, ``~ σ_p / Δt``, many times its own σ), over at least ``min_epochs``.
    """
    t = g["t"]
    if len(t) < min_epochs + 2:
        return False
    lat, lon = np.radians(g["lat"]), np.radians(g["lon"])
    r = 6.371e6 + np.asarray(g["alt"], float)

    v = np.column_stack([g["VN"], g["VE"]])
    sig = float(np.median(np.hypot(g["sigma_vn"], g["sigma_ve"])))
    if not sig > 0:
        return False

    def rate(i0: np.ndarray, i1: np.ndarray) -> np.ndarray:
        dt = t[i1] - t[i0]
        dn = (lat[i1] - lat[i0]) * r[i1]
        de = (lon[i1] - lon[i0]) * r[i1] * np.cos(lat[i1])
        return np.column_stack([dn / dt, de / dt])

    k = np.arange(1, len(t) - 1)
    cd = rate(k - 1, k + 1)
    bd = rate(k - 1, k)
    dev_c = float(np.median(np.hypot(*(cd - v[k]).T)))
    dev_b = float(np.median(np.hypot(*(bd - v[k]).T)))
    return min(dev_c, dev_b) < tolerance * sig


class BaroAid:
    """Barometric height: ``t``, ``alt`` [m], ``sigma_alt`` [m]."""

    kind = 2

    def __init__(self, baro: pd.DataFrame, t0: float, t1: float) -> None:
        self.b = check_aid(baro, "baro", ["alt"], ["sigma_alt"], t0, t1)
        self.t = self.b["t"]

    def measurements(self, ctx, row: int, dt_al: float) -> list[Measurement]:
        s = ctx.nav_state
        z = np.array([s[nk.S_POS + 2] + s[nk.S_VEL + 2] * (-dt_al) - self.b["alt"][row]])
        H = np.zeros((1, ctx.n))
        H[0, 2] = -1.0
        return [Measurement("baro", row, z, H, np.array([[self.b["sigma_alt"][row] ** 2]]),
                            (2,))]


class ZuptAid:
    """Zero-velocity epochs: ``t``, optional ``sigma_v`` [m/s]."""

    kind = 3

    def __init__(self, zupt: pd.DataFrame, t0: float, t1: float, sigma: float) -> None:
        self.z = check_aid(zupt, "zupt", [], ["sigma_v"], t0, t1, sigma)
        self.t = self.z["t"]

    def measurements(self, ctx, row: int, dt_al: float) -> list[Measurement]:
        H = np.zeros((3, ctx.n))
        H[:, 3:6] = np.eye(3)
        return [Measurement("zupt", row, ctx.nav_state[nk.S_VEL:nk.S_VEL + 3].copy(), H,
                            np.eye(3) * self.z["sigma_v"][row] ** 2, _VEL)]


class OdometerAid:
    """Odometer forward speed of the wheel point: ``t``, ``speed`` [m/s], ``sigma_speed``."""

    kind = 4

    def __init__(self, odometer: pd.DataFrame, t0: float, t1: float, sigma: float) -> None:
        self.o = check_aid(odometer, "odometer", ["speed"], ["sigma_speed"], t0, t1, sigma)
        self.t = self.o["t"]

    def measurements(self, ctx, row: int, dt_al: float) -> list[Measurement]:
        z, H = body_velocity(ctx)
        return [Measurement("odometer", row, z[:1] - self.o["speed"][row], H[:1],
                            np.array([[self.o["sigma_speed"][row] ** 2]]), _VEL)]


class NhcAid:
    """Non-holonomic constraint every ``interval`` [s] with σ ``sigma`` [m/s] per axis."""

    kind = 5

    def __init__(self, t0: float, t1: float, interval: float, sigma: float) -> None:
        self.t = t0 + interval * np.arange(1, int((t1 - t0) / interval) + 1)
        self.sigma = float(sigma)

    def measurements(self, ctx, row: int, dt_al: float) -> list[Measurement]:
        z, H = body_velocity(ctx)
        return [Measurement("nhc", row, z[1:], H[1:], np.eye(2) * self.sigma ** 2, _VEL)]


def body_velocity(ctx) -> tuple[np.ndarray, np.ndarray]:
    """INS-predicted vehicle-axes velocity of the wheel point and its ``H`` (odometer, NHC).

    ``v_b = C_bn v_n + (w_ib_b - C_bn w_ie_n) x l`` at the navigator state
    (transport rate neglected: below 1e-5 rad/s for a land vehicle), resolved in
    the vehicle axes ``v_v = mat_vb v_b``; ``w_ib_b`` is the mean compensated rate
    of the last covariance interval.
    """
    s = ctx.nav_state
    lat = s[nk.S_POS]
    c_nb = rot.mat_from_quat(s[nk.S_Q:nk.S_Q + 4])
    v_n = s[nk.S_VEL:nk.S_VEL + 3]
    w_ie = np.array([math.cos(lat), 0.0, -math.sin(lat)]) * EARTH_RATE
    v_b = c_nb.T @ v_n + np.cross(ctx.w_last - c_nb.T @ w_ie, ctx.wheel)
    return ctx.mat_vb @ v_b, ctx.mat_vb @ ctx.model.H_body_velocity(c_nb, v_n, ctx.wheel,
                                                                     ctx.w_last)


def _gnss_optional_columns(model: ErrorModel, s: np.ndarray, lever: np.ndarray,
                           w_b: np.ndarray, Hr: np.ndarray, Hv: np.ndarray,
                           a_n: np.ndarray | None) -> None:
    """Fill the columns of the optional states in the GNSS ``H`` of :func:`_gnss_meas_nb`
    (the blocks of :meth:`ErrorModel.H_position` / :meth:`ErrorModel.H_velocity`)."""
    c_nb = rot.mat_from_quat(s[nk.S_Q:nk.S_Q + 4])
    v_n = s[nk.S_VEL:nk.S_VEL + 3]
    hr = model.H_position(lever, c_nb, v_n)
    hv = model.H_velocity(lever, c_nb, w_b, s[nk.S_POS], a_n if a_n is not None
                          else np.zeros(3))
    k = model.ncore
    Hr[:, k:] = hr[:, k:]
    Hv[:, k:] = hv[:, k:]
