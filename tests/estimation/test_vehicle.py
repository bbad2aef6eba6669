"""Tests of strapdown.estimation.vehicle: IMU mounting in the car from the velocity direction."""
import math

import numpy as np
import pytest

from strapdown import rotation as rot
from strapdown.estimation.vehicle import body_velocity, estimate_mounting
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn


def test_mounting_of_a_rotated_imu_is_recovered():
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0),
                   [Hold(duration=5.0), Accelerate(speed=15.0, duration=10.0), Cruise(duration=30.0),
                    Turn(angle=math.radians(90), radius=80.0), Cruise(duration=30.0)],
                   vehicle="car")
    tr = prof.trajectory(np.arange(0.0, prof.duration, 0.1))
    assert np.abs(body_velocity(tr)[:, 1:]).max() < 1e-9        # the car moves along x
    mount = (0.0, math.radians(-0.7), math.radians(1.2))
    q_bv = rot.quat_from_mat(rot.mat_from_rph(*mount))
    q = rot.quat_mult(tr[["q_w", "q_x", "q_y", "q_z"]].to_numpy(), rot.quat_conj(q_bv))
    tr_imu = tr.copy()
    tr_imu[["q_w", "q_x", "q_y", "q_z"]] = q
    tr_imu["heading"] = np.degrees(rot.rph_from_quat(q)[2])
    np.testing.assert_allclose(estimate_mounting(tr_imu), mount, atol=1e-9)
    with pytest.raises(ValueError, match="rows faster"):
        estimate_mounting(tr_imu.iloc[:40])
