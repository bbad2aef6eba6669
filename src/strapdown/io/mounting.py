"""IMU-to-body mounting given as roll, pitch, yaw: ``--mounting r,p,y``.

The IMU's (FRD-converted) sensor frame *s* is rotated with respect to the
body frame *b* by the Euler angles ``r, p, y`` [deg] of the zyx sequence, the
same convention as the attitude (``mat_nb = Rz(heading) Ry(pitch) Rx(roll)``):

.. math:: C^{b}_{s} = R_z(y)\\, R_y(p)\\, R_x(r), \\qquad
          \\omega^{b} = C^{b}_{s}\\, \\omega^{s}, \\quad f^{b} = C^{b}_{s}\\, f^{s}

(Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
Systems*, 2nd ed., 2013, eq. 2.24). Example: the hand-held walk of the
``rtklib-walk`` data set has its IMU at ``180,0,-90`` -- the same rotation as
the axis code ``LBU`` (x left, y back, z up). Lever arms are not affected: a
lever arm is given in body axes.
"""
from __future__ import annotations

import math

import numpy as np

from strapdown.errors import OptionError
from strapdown.io.imu_csv import ImuData

__all__ = ["parse_mounting", "mat_from_mounting", "apply_mounting"]


def parse_mounting(text: str, option: str = "--mounting") -> tuple[float, float, float]:
    """``"r,p,y"`` [deg] -> three finite floats (an :class:`OptionError` otherwise)."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise OptionError(f"'{text}': expected roll,pitch,yaw in degrees, e.g. 180,0,-90",
                          option)
    return values  # type: ignore[return-value]


def mat_from_mounting(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``C_bs = Rz(yaw) Ry(pitch) Rx(roll)`` from angles in degrees."""
    r, p, y = np.radians([roll, pitch, yaw])
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    mat = rz @ ry @ rx
    mat[np.abs(mat) < 1e-15] = 0.0            # exact zeros for the 90-degree mountings
    return mat


def apply_mounting(imu: ImuData, mounting: str | tuple[float, float, float]) -> ImuData:
    """The IMU data rotated from the sensor into the body frame (rates or increments)."""
    rpy = parse_mounting(mounting) if isinstance(mounting, str) else tuple(mounting)
    mat_bs = mat_from_mounting(*rpy)
    from dataclasses import replace
    return replace(imu, gyro=imu.gyro @ mat_bs.T, accel=imu.accel @ mat_bs.T)
