"""Column names of the motion DataFrames (trajectory, IMU rates, IMU increments).

``TRAJECTORY_COLUMNS``: ``lat, lon, alt`` [deg, deg, m], ``VN, VE, VD`` [m/s], ``roll,
pitch, heading`` [deg] and ``q_w, q_x, q_y, q_z`` (body → NED); ``RATE_COLUMNS``:
``gyro_*`` [rad/s], ``accel_*`` [m/s²]; ``INCREMENT_COLUMNS``: ``dtheta_*`` [rad],
``dv_*`` [m/s] over the interval that ends at ``t``. Shared by the closed-form motions
(:mod:`strapdown.motion.analytic`) and the segment profiles
(:mod:`strapdown.motion.profile`).
"""
__all__ = ["TRAJECTORY_COLUMNS", "RATE_COLUMNS", "INCREMENT_COLUMNS"]

TRAJECTORY_COLUMNS = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading",
                      "q_w", "q_x", "q_y", "q_z"]
RATE_COLUMNS = ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
INCREMENT_COLUMNS = ["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"]
