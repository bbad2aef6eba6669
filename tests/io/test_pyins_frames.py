"""pyins DataFrames both ways, checked against pyins's own simulator and navigator."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData
from strapdown.io.pyins_frames import (imu_from_pyins, imu_to_pyins, trajectory_from_pyins,
                                       trajectory_to_pyins)
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Climb, Cruise, Start, Turn
from strapdown.rotation import mat_from_quat, mat_from_rph

pyins = pytest.importorskip("pyins")
from pyins.sim import generate_imu  # noqa: E402
from pyins.strapdown import Integrator, compute_increments_from_imu  # noqa: E402
from pyins.transform import mat_from_rph as pyins_mat_from_rph  # noqa: E402

RATE = 100.0


@pytest.fixture(scope="module")
def profile():
    d = math.radians
    return Profile(Start.from_deg(45.0, 7.0, 300.0, 20.0, 170.0),
                   [Accelerate(speed=30.0, duration=5.0), Turn(angle=d(40.0), rate=d(8.0)),
                    Climb(delta_altitude=20.0, vertical_speed=4.0), Cruise(duration=1.0)])


def test_trajectory_round_trip_and_attitude_convention(profile):
    truth = profile.trajectory(profile.sample_times(10.0))
    py = trajectory_to_pyins(truth)
    assert py.index.name == "time" and list(py.columns) == ["lat", "lon", "alt", "VN", "VE",
                                                           "VD", "roll", "pitch", "heading"]
    assert py["heading"].min() < 0 and py["heading"].max() < 180     # 170 deg + 40 deg turn
    # pyins's own matrix of its angles is our q_nb
    m_py = pyins_mat_from_rph(py[["roll", "pitch", "heading"]].to_numpy())
    assert np.allclose(m_py, mat_from_quat(truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy()),
                       atol=1e-12)
    back = trajectory_from_pyins(py)
    assert back.index.name == "t"
    assert np.allclose(back[["q_w", "q_x", "q_y", "q_z"]].abs(),
                       truth[["q_w", "q_x", "q_y", "q_z"]].abs(), atol=1e-12)
    assert np.allclose(back["heading"], truth["heading"], atol=1e-9)
    assert back["heading"].min() >= 0


def test_pyins_simulator_matches_our_increments(profile):
    """pyins.sim.generate_imu on our truth gives our exact increments: FRD, NED, heading."""
    t = profile.sample_times(RATE)
    truth = profile.trajectory(t)
    py = trajectory_to_pyins(truth)
    _, imu_py = generate_imu(t, py[["lat", "lon", "alt"]].to_numpy(),
                             py[["roll", "pitch", "heading"]].to_numpy(),
                             py[["VN", "VE", "VD"]].to_numpy(), sensor_type="increment")
    imu = imu_from_pyins(imu_py, sensor_type="increment")
    ours = profile.imu_increments(t, gravity="j2")
    assert imu.kind == "increments"
    dth = imu.gyro[2:] - ours[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()[2:]
    dv = imu.accel[2:] - ours[["dv_x", "dv_y", "dv_z"]].to_numpy()[2:]
    # spline fit of pyins vs analytic truth: 1e-8 rad and 1e-5 m/s per 10 ms interval, while
    # a wrong axis or heading convention would show 1e-3 rad and 0.1 m/s
    assert np.abs(dth).max() < 2e-8
    assert np.abs(dv).max() < 2e-5


def test_increments_inversion_is_exact(profile):
    t = profile.sample_times(RATE)
    ours = ImuData.from_frame(profile.imu_increments(t))
    inc = imu_to_pyins(ours, kind="increments")          # pyins's coning/sculling
    assert list(inc.columns) == ["dt", "theta_x", "theta_y", "theta_z", "dv_x", "dv_y", "dv_z"]
    back = imu_from_pyins(inc)
    assert np.array_equal(back.t, ours.t)
    assert np.allclose(back.gyro[1:], ours.gyro[1:], atol=1e-17, rtol=1e-12)
    assert np.allclose(back.accel[1:], ours.accel[1:], atol=1e-15, rtol=1e-12)
    # the compensation is not negligible: without inverting it, dv is off by ~1e-4 m/s
    assert np.abs(inc[["dv_x", "dv_y", "dv_z"]].to_numpy() - ours.accel[1:]).max() > 1e-5


@pytest.mark.filterwarnings("ignore::DeprecationWarning", "ignore::FutureWarning",
                            "ignore:The copy keyword")
def test_pyins_navigator_on_our_increments(profile):
    """pyins's Integrator, fed our increments converted to its frames, follows our truth."""
    t = profile.sample_times(RATE)
    truth = profile.trajectory(t)
    ours = ImuData.from_frame(profile.imu_increments(t))
    inc = compute_increments_from_imu(imu_to_pyins(ours), "increment")
    integ = Integrator(trajectory_to_pyins(truth).iloc[0])
    nav = trajectory_from_pyins(integ.integrate(inc))
    assert np.allclose(nav.index, truth.index)
    end = nav.iloc[-1]
    ref = truth.iloc[-1]
    r_m = 6.37e6
    assert abs(end["lat"] - ref["lat"]) * math.pi / 180 * r_m < 0.05
    assert abs(end["lon"] - ref["lon"]) * math.pi / 180 * r_m * math.cos(0.785) < 0.05
    assert abs(end["alt"] - ref["alt"]) < 0.05
    assert np.abs(nav[["VN", "VE", "VD"]].to_numpy() - truth[["VN", "VE", "VD"]].to_numpy()
                  ).max() < 0.02
    m_err = mat_from_rph(*np.radians(nav[["roll", "pitch", "heading"]].to_numpy().T)) @ \
        np.swapaxes(mat_from_quat(truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy()), -1, -2)
    angle = np.arccos(np.clip((np.trace(m_err, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert angle.max() < 1e-5


def test_rates_frame_copy():
    t = np.arange(5) * 0.01
    df = pd.DataFrame(np.arange(30.0).reshape(5, 6) * 0.1,
                      columns=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"],
                      index=pd.Index(t, name="time"))
    imu = imu_from_pyins(df)
    assert imu.kind == "rates" and np.array_equal(imu.gyro, df.to_numpy()[:, :3])
    again = imu_to_pyins(imu)
    assert again.attrs["sensor_type"] == "rate" and np.array_equal(again.to_numpy(),
                                                                   df.to_numpy())


def test_malformed_frames_one_line():
    df = pd.DataFrame({"gyro_x": [0.0, 1.0, 2.0], "gyro_y": 0.0, "gyro_z": 0.0,
                       "accel_x": 0.0, "accel_y": 0.0, "accel_z": 9.8},
                      index=pd.Index([0.0, 0.01, 0.01], name="time"))
    with pytest.raises(InputError) as e:
        imu_from_pyins(df)
    assert "row 3" in str(e.value) and "\n" not in str(e.value)
    df.index = [0.0, 0.01, 0.02]
    df.iloc[1, 4] = np.nan
    with pytest.raises(InputError, match=r"row 2: accel_y = nan") as e:
        imu_from_pyins(df)
    assert "'accel_y'" in str(e.value)
    with pytest.raises(InputError, match="not a pyins IMU frame"):
        imu_from_pyins(df.drop(columns="gyro_z"))
    with pytest.raises(InputError, match="missing column 'alt'"):
        trajectory_from_pyins(pd.DataFrame({"lat": [1.0], "lon": [2.0]}))
