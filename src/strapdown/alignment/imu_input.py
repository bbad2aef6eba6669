"""The IMU input of an alignment: increments, their means, levelling, the Earth-rate check.

:func:`imu_increments` accepts the IMU data of an alignment (a DataFrame of increments or
rates, or arrays) as ``(t, dtheta, dv)``; :func:`mean_rates` averages them over an
interval (the sum of the increments over its length, exact for integrating sensors);
:func:`level_from_force` gives roll and pitch from the mean specific force and
:func:`earth_rate_inconsistency` how far a mean rate is from the Earth rate of a level
body (thesis eq. 2.32-2.34; the equations are in :mod:`strapdown.alignment.analytic`).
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

__all__ = ["imu_increments", "mean_rates", "level_from_force", "earth_rate_inconsistency"]

_U = earth.RATE


def imu_increments(imu: Any = None, t: ArrayLike | None = None, dtheta: ArrayLike | None = None,
                   dv: ArrayLike | None = None) -> tuple[NDArray, NDArray, NDArray]:
    """``(t, dtheta, dv)`` from an :class:`~strapdown.io.ImuData`, a DataFrame or arrays.

    Rates data (``ImuData`` with ``kind="rates"``, or a DataFrame with
    ``gyro_x ... accel_z``) are turned into increments by the trapezoid rule,
    which is what an average over the interval needs.

    Raises
    ------
    InputError
        Missing or mis-shaped arrays, non-increasing time, non-finite values.
    """
    from ..io.imu_csv import ImuData

    source = None
    if imu is not None:
        if isinstance(imu, ImuData):
            source = imu.source
            kind, t, g, a = imu.kind, imu.t, imu.gyro, imu.accel
        elif isinstance(imu, pd.DataFrame):
            imu_d = ImuData.from_frame(imu)
            kind, t, g, a = imu_d.kind, imu_d.t, imu_d.gyro, imu_d.accel
        elif isinstance(imu, (tuple, list)) and len(imu) == 3:
            kind, (t, g, a) = "increments", imu
        else:
            raise InputError("imu must be an ImuData, an IMU DataFrame or (t, dtheta, dv)",
                             column="imu")
        if kind == "rates":
            t, g, a = ImuData(t=t, kind="rates", gyro=g, accel=a).increments()
        dtheta, dv = g, a
    if t is None or dtheta is None or dv is None:
        raise InputError("give imu or all of t, dtheta, dv", column="imu")
    t = np.ascontiguousarray(t, dtype=float).reshape(-1)
    dtheta = np.ascontiguousarray(dtheta, dtype=float)
    dv = np.ascontiguousarray(dv, dtype=float)
    where = {"file": source}
    if dtheta.shape != (t.size, 3) or dv.shape != (t.size, 3):
        raise InputError(f"t must be (n,), dtheta and dv (n, 3); got {t.shape}, {dtheta.shape}, "
                         f"{dv.shape}", column="imu", **where)
    if t.size < 3:
        raise InputError(f"need at least 3 IMU samples, got {t.size}", column="t", **where)
    if not (np.isfinite(t).all() and np.isfinite(dtheta).all() and np.isfinite(dv).all()):
        raise InputError("IMU data contain non-finite values", column="imu", **where)
    if not (np.diff(t) > 0).all():
        raise InputError("t must be strictly increasing", column="t", **where)
    return t, dtheta, dv


def _select(t: NDArray, t_start: float | None, duration: float | None) -> slice:
    """Rows ``k`` whose increment interval ``(t[k-1], t[k]]`` lies in the window."""
    t0 = float(t[0]) if t_start is None else float(t_start)
    t1 = float(t[-1]) if duration is None else t0 + float(duration)
    if duration is not None and not duration > 0:
        raise InputError(f"duration must be > 0 s, got {duration!r}", column="duration")
    if not t[0] - 1e-9 <= t0 < t[-1]:
        raise InputError(f"interval start {t0:.6g} s is outside the data "
                         f"[{t[0]:.6g}, {t[-1]:.6g}] s", column="t_start")
    if t0 < t[0] - 1e-9 or t1 > t[-1] + 1e-6 * (t[-1] - t[0]) + 1e-9:
        raise InputError(f"averaging interval [{t0:.6g}, {t1:.6g}] s is outside the data "
                         f"[{t[0]:.6g}, {t[-1]:.6g}] s", column="duration")
    k0 = int(np.searchsorted(t, t0 - 1e-9, side="left"))
    k1 = int(np.searchsorted(t, t1 + 1e-9, side="right"))
    if k1 - k0 < 3:
        raise InputError(f"averaging interval [{t0:.6g}, {t1:.6g}] s holds fewer than 3 "
                         "IMU samples", column="duration")
    return slice(k0, k1)


def mean_rates(t: NDArray, dtheta: NDArray, dv: NDArray, rows: slice | None = None
               ) -> tuple[NDArray, NDArray, float]:
    """Average angular rate [rad/s] and specific force [m/s²] over the rows' intervals.

    ``sum(dtheta) / T`` and ``sum(dv) / T`` with ``T = t[last] - t[first]``:
    the first row of the window only marks its start (its increment belongs to
    the interval before it).
    """
    rows = slice(0, t.size) if rows is None else rows
    tt = t[rows]
    T = float(tt[-1] - tt[0])
    s = slice(rows.start + 1, rows.stop)
    return dtheta[s].sum(axis=0) / T, dv[s].sum(axis=0) / T, T


def level_from_force(f_b: ArrayLike) -> tuple[float, float]:
    """Roll and pitch [rad] from the mean specific force at rest (levelling, thesis eq.
    2.32-2.33): ``roll = atan2(-f_y, -f_z)``, ``pitch = atan2(f_x, hypot(f_y, f_z))``."""
    f = np.asarray(f_b, dtype=float).reshape(3)
    return math.atan2(-f[1], -f[2]), math.atan2(f[0], math.hypot(f[1], f[2]))


def earth_rate_inconsistency(w_b: ArrayLike, roll: float, pitch: float, lat: float) -> float:
    """How far the mean rate of a levelled IMU at rest is from the Earth rate [rad/s]:
    ``max(| |w_h| - u cos φ |, |w_d + u sin φ|)`` with ``w_n = C_nb(roll, pitch, 0) w_b``
    (``lat`` [rad]); a lower bound of the gyro bias (any heading)."""
    w_l = rot.mat_from_rph(roll, pitch, 0.0) @ np.asarray(w_b, dtype=float).reshape(3)
    return max(abs(math.hypot(w_l[0], w_l[1]) - _U * math.cos(lat)),
               abs(w_l[2] + _U * math.sin(lat)))
