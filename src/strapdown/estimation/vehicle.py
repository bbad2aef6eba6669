"""Land-vehicle helpers for the odometer and non-holonomic aids of :mod:`.integration`.

:func:`estimate_mounting`: the pitch and heading of the IMU relative to the car
(boresight) from an aided solution. A car moves along its own forward axis: with
the vehicle-axes velocity ``v_v = mat_bv^T v_b`` having no lateral and vertical
part, ``v_b = mat_bv [|v|, 0, 0]`` points along the first column of
``mat_bv = Rz(heading) Ry(pitch)``: the mean body velocity direction over
straight driving gives the mounting heading ``atan2(v_b_y, v_b_x)`` and pitch
``-atan2(v_b_z, hypot(v_b_x, v_b_y))`` (exact for a rigid mount). Roll about the forward axis is not observable from the velocity and is
left at zero.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import rotation as rot

__all__ = ["body_velocity", "estimate_mounting"]


def body_velocity(trajectory: pd.DataFrame) -> np.ndarray:
    """Body-axes velocity ``v_b = mat_bn v_n`` (m, 3) of a trajectory frame (``q_nb``, ``VN..``)."""
    q = trajectory[["q_w", "q_x", "q_y", "q_z"]].to_numpy(float)
    v = trajectory[["VN", "VE", "VD"]].to_numpy(float)
    return np.einsum("kji,kj->ki", rot.mat_from_quat(q), v)


def estimate_mounting(trajectory: pd.DataFrame, min_speed: float = 5.0,
                      max_turn_rate: float = 0.05) -> tuple[float, float, float]:
    """Mounting ``(roll, pitch, heading)`` [rad] of the IMU in the vehicle (module notes).

    Parameters
    ----------
    trajectory
        An aided solution (e.g. :attr:`IntegrationResult.epochs`), trajectory columns.
    min_speed
        Only rows faster than this [m/s] (at low speed the velocity direction is noise).
    max_turn_rate
        Only rows whose heading changes slower than this [rad/s] (in turns a
        sideslip and the lever arm of the IMU from the rear axle add lateral velocity).

    Returns
    -------
    (roll, pitch, heading)
        For :attr:`IntegrationConfig.vehicle_mounting`; roll is 0.
    """
    v_b = body_velocity(trajectory)
    t = trajectory.index.to_numpy(float)
    hd = np.unwrap(np.radians(trajectory["heading"].to_numpy(float)))
    rate = np.abs(np.gradient(hd, t)) if len(t) > 2 else np.zeros(len(t))
    sel = (v_b[:, 0] > min_speed) & (rate < max_turn_rate)
    if sel.sum() < 10:
        raise ValueError(f"only {int(sel.sum())} rows faster than {min_speed} m/s and "
                         f"straighter than {max_turn_rate} rad/s; need >= 10")
    m = v_b[sel].sum(axis=0)
    return 0.0, float(-np.arctan2(m[2], np.hypot(m[0], m[1]))), float(np.arctan2(m[1], m[0]))
