"""Ideal increments of a second IMU rigidly mounted on the same body at a lever arm
and with a mounting rotation (:func:`offset_imu_increments`): the MEMS unit of a
transfer alignment, or the unit under test of a calibration against a reference
SINS, simulated from the increments and body rates of the first.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .. import rotation as rot

__all__ = ["offset_imu_increments"]


def offset_imu_increments(t: ArrayLike, dtheta: ArrayLike, dv: ArrayLike, w_ib_b: ArrayLike,
                          w_ib_b_mid: ArrayLike, lever_arm: ArrayLike,
                          mounting: ArrayLike = (0.0, 0.0, 0.0)) -> tuple[NDArray, NDArray]:
    r"""Ideal increments of a second IMU rigidly mounted at ``lever_arm`` with ``mounting``.

    For a rigid body, the specific force at the point ``l`` (body axes) is
    ``f_l = f + w' x l + w x (w x l)`` (``w = w_ib_b``, gravitation difference
    over ``|l|`` neglected, ~3e-6 m/s^2 per metre), so over ``(t_{k-1}, t_k]``

    .. math:: \Delta v_l = \Delta v + (w_k - w_{k-1}) \times l
              + \int w \times (w \times l)\,dt ,

    the last integral by Simpson's rule with ``w`` at both ends and at the
    midpoint. The second unit's axes are ``C_bm = mat_from_rph(mounting)``
    relative to the first: ``dtheta_m = C_bm^T dtheta``, ``dv_m = C_bm^T dv_l``.

    Parameters
    ----------
    t
        Sample times (n,) [s] (only the count is used).
    dtheta, dv
        Ideal increments (n, 3) at the reference point (row 0 unused).
    w_ib_b
        Body rate (n, 3) at the sample times [rad/s].
    w_ib_b_mid
        Body rate (n, 3) at the interval midpoints ``(t_{k-1} + t_k) / 2``
        (row 0 unused).
    lever_arm
        Position of the second IMU in the first's body axes [m].
    mounting
        Roll, pitch, yaw of the second IMU's axes relative to the first [rad].

    Returns
    -------
    dtheta_m, dv_m : ndarray (n, 3)
    """
    t = np.asarray(t, float)
    n = t.size
    dth = np.asarray(dtheta, float).reshape(n, 3)
    dvv = np.asarray(dv, float).reshape(n, 3)
    w = np.asarray(w_ib_b, float).reshape(n, 3)
    wm = np.asarray(w_ib_b_mid, float).reshape(n, 3)
    lb = np.asarray(lever_arm, float).reshape(3)
    dt = np.r_[0.0, np.diff(t)][:, None]

    def cen(x):
        return np.cross(x, np.cross(x, lb))

    extra = np.zeros((n, 3))
    extra[1:] = np.cross(w[1:] - w[:-1], lb) + dt[1:] / 6.0 * (cen(w[:-1]) + 4 * cen(wm[1:])
                                                               + cen(w[1:]))
    c_mb = rot.mat_from_rph(*np.asarray(mounting, float)).T
    return dth @ c_mb.T, (dvv + extra) @ c_mb.T
