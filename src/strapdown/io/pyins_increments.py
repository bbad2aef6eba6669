"""pyins ``Increments`` frames back to sensor increments: the inverse of its compensation.

A pyins 1.0 ``Increments`` frame (from ``pyins.strapdown.compute_increments_from_imu``;
conventions in :mod:`strapdown.io.pyins_frames`) holds ``dt`` [s],
``theta_x, theta_y, theta_z`` [rad] and ``dv_x, dv_y, dv_z`` [m/s], one row fewer
than the Imu frame. These are *compensated* increments, not the sensor integrals
``Δθ_k = ∫ω dt``, ``Δv_k = ∫f dt`` that :class:`~strapdown.io.imu_csv.ImuData`
holds. For increment sensors (Savage 1998, parts 1-2, the two-sample forms)::

    theta_k = Δθ_k + Δθ_{k-1} × Δθ_k / 12                          (coning)
    dv_k    = Δv_k + (Δθ_{k-1} × Δv_k + Δv_{k-1} × Δθ_k) / 12       (sculling)
                   + Δθ_k × Δv_k / 2                               (rotation)

:func:`increments_from_pyins` inverts these equations for the whole sequence by
fixed-point (Jacobi) iteration -- each sweep contracts the error by about
``|Δθ| (1/12 + 1/12 + 1/2)``, so 4-6 sweeps reach round-off for any real
IMU -- taking the "before" sample equal to the first one (pyins's
convention, for which the first cross products vanish); the result fed back
to ``compute_increments_from_imu(..., "increment")`` reproduces ``theta`` and
``dv`` to round-off. Increments that pyins computed from *rate* sensors are
inverted with the same equations (the raw increments returned then reproduce
the compensated ones, which is what a navigator needs).

It returns arrays, so that both :func:`strapdown.io.pyins_frames.imu_from_pyins` and
:meth:`strapdown.io.imu_csv.ImuData.from_frame` build their :class:`ImuData` from it;
the checks of a pyins frame's time index and values (``_time``, ``_values``) are
shared with :mod:`strapdown.io.pyins_frames`.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from strapdown.errors import InputError

__all__ = ["PYINS_INCREMENT_COLUMNS", "increments_from_pyins"]

#: Columns of a pyins Increments frame.
PYINS_INCREMENT_COLUMNS = ("dt", "theta_x", "theta_y", "theta_z", "dv_x", "dv_y", "dv_z")

_MAX_SWEEPS = 100


def _time(df: pd.DataFrame, what: str) -> np.ndarray:
    t = np.asarray(df["time"] if "time" in df.columns else df.index, dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        raise InputError(f"{what}, row {int(bad[0]) + 1}: time {float(t[bad[0]])!r} is not finite",
                         column="time")
    bad = np.flatnonzero(~(np.diff(t) > 0))
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(f"{what}, row {k + 1}: time {float(t[k])!r} s does not increase (previous "
                         f"{float(t[k - 1])!r} s)", column="time")
    return t


def _values(df: pd.DataFrame, cols: tuple[str, ...], what: str) -> np.ndarray:
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise InputError(f"{what}: missing column '{missing[0]}'; expected "
                         f"{', '.join(cols)}", column=missing[0])
    v = np.asarray(df[list(cols)].to_numpy(dtype=np.float64))
    bad = np.argwhere(~np.isfinite(v))
    if bad.size:
        r, c = bad[0]
        raise InputError(f"{what}, row {int(r) + 1}: {cols[c]} = {float(v[r, c])!r} is not finite",
                         column=cols[c])
    return v


def _previous(x: np.ndarray) -> np.ndarray:
    """``x_{k-1}`` with the "before" sample ``x_0`` taken equal to ``x_1``."""
    return np.concatenate((x[:1], x[:-1]))


def _fixed_point(x0: np.ndarray, step) -> np.ndarray | None:
    """Iterate ``x = step(x)`` from ``x0`` to round-off (None if it diverges)."""
    scale = 1e-300 + np.abs(x0).max()
    x, last = x0.copy(), np.inf
    for _ in range(_MAX_SWEEPS):
        new = step(x)
        change = float(np.abs(new - x).max())
        x = new
        if change <= 2e-16 * scale or (change >= last and change <= 1e-13 * scale):
            return x
        last = change
    return None


def _invert_compensation(theta: np.ndarray, dv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Raw increments ``(Δθ, Δv)`` from pyins's compensated ``(theta, dv)`` (module notes)."""
    x = _fixed_point(theta, lambda x: theta - np.cross(_previous(x), x) / 12.0)
    if x is None:
        raise InputError("pyins increments: the coning inversion does not converge (angle "
                         "increments of about 1 rad or more per sample?)", column="theta_x")
    px = _previous(x)
    v = _fixed_point(dv, lambda v: dv - (np.cross(px, v) + np.cross(_previous(v), x)) / 12.0
                     - 0.5 * np.cross(x, v))
    if v is None:
        raise InputError("pyins increments: the sculling inversion does not converge (angle "
                         "increments of about 1 rad or more per sample?)", column="dv_x")
    return x, v


def increments_from_pyins(df: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The sensor increments ``(t, dtheta, dv)`` of a pyins Increments frame (FRD).

    Parameters
    ----------
    df
        pyins ``Increments`` (``dt, theta_x .. dv_z``, time index = end of each
        increment).

    Returns
    -------
    t, dtheta, dv : numpy.ndarray
        Shapes (n + 1,), (n + 1, 3), (n + 1, 3): the compensation inverted (module
        notes) and a row 0 of zeros prepended at ``t_1 - dt_1`` (``dt_1``: the ``dt``
        column, else the first time step), as :class:`~strapdown.io.imu_csv.ImuData`
        increments have.

    Raises
    ------
    InputError
        Missing, non-finite or non-increasing values (naming the row, 1-based, and
        the column), a ``dt`` that is not positive, one row without ``dt``.
    """
    what = "pyins Increments frame"
    t = _time(df, what)
    v = _values(df, PYINS_INCREMENT_COLUMNS[1:], what)
    if "dt" in df.columns:
        dt0 = float(_values(df, ("dt",), what)[0, 0])
    elif t.size >= 2:
        dt0 = float(t[1] - t[0])
    else:
        raise InputError(f"{what}: one row and no 'dt' column; cannot place the "
                         "increment in time", column="dt")
    if not dt0 > 0:
        raise InputError(f"{what}, row 1: dt = {dt0!r} s; expected > 0", column="dt")
    dth, dvel = _invert_compensation(v[:, :3], v[:, 3:])
    zero = np.zeros((1, 3))
    return np.concatenate(([t[0] - dt0], t)), np.vstack((zero, dth)), np.vstack((zero, dvel))
