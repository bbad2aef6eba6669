"""Aiding measurement models (strapdown.estimation.aids): derived velocities, stale epochs,
first-estimate lever-arm Jacobians."""
import math

import numpy as np
import pytest

from strapdown.estimation.aids import GnssAid, check_aid, velocity_is_differenced
from strapdown.estimation.integration import IntegrationConfig, integrate
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

D = math.radians


def _frame(gnss):
    return check_aid(gnss, "gnss", ["lat", "lon", "alt", "VN", "VE", "VD"],
                     ["sigma_n", "sigma_e", "sigma_d", "sigma_vn", "sigma_ve", "sigma_vd"],
                     -1e9, 1e9)


@pytest.fixture(scope="module")
def rover_truth():
    prof = Profile(Start.from_deg(52.5, 13.4, 40.0, 0.0, 30.0),
                   [Hold(duration=5.0), Accelerate(speed=0.6, duration=3.0), Cruise(duration=10.0),
                    Turn(angle=D(90), radius=2.0), Cruise(duration=10.0)], vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * 100)) / 100.0
    return prof, t, prof.trajectory(t[::5])


@pytest.mark.parametrize("mode, derived", [("differenced", True), (True, False)])
def test_differenced_velocity_is_recognised(rover_truth, mode, derived):
    """A velocity made by differencing the noisy positions is not a measurement; a Doppler
    velocity (independent noise) is."""
    _, _, truth = rover_truth
    g = simulate_gnss(truth, {"rate": 20.0, "sigma_horizontal": 0.02, "sigma_vertical": 0.04,
                              "sigma_velocity": 0.05, "velocity": mode},
                      np.random.default_rng(3))
    assert velocity_is_differenced(_frame(g)) is derived
    aid = GnssAid(g, -1e9, 1e9)
    assert aid.velocity_derived is derived and aid.has_vel is (not derived)


def test_stale_epochs_are_skipped_and_rows_kept(rover_truth):
    _, _, truth = rover_truth
    g = simulate_gnss(truth, {"rate": 1.0, "sigma_horizontal": 1.0, "sigma_vertical": 2.0,
                              "sigma_velocity": 0.05}, np.random.default_rng(4))
    g.iloc[5] = g.iloc[4]                 # the receiver re-sends its last fix
    g.iloc[6] = g.iloc[4]
    g.index = np.arange(len(g), dtype=float)
    aid = GnssAid(g, -1e9, 1e9)
    assert aid.n_stale == 2 and list(aid.frame_rows[:6]) == [0, 1, 2, 3, 4, 7]


def test_lever_arm_states_do_not_make_the_heading_observable_at_rest():
    """At rest a heading error and a lever-arm error move the antenna alike: with lever-arm
    states the heading σ must stay near its prior (it fell to 0.9° in 10 s when the
    Jacobian was taken at the fed-back lever-arm estimate)."""
    prof = Profile(Start.from_deg(52.5, 13.4, 40.0, 0.0, 30.0), [Hold(duration=30.0)],
                   vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * 100)) / 100.0
    inc = prof.imu_increments(t)
    imu = ImuModel(TriadErrors(bias_turn_on=D(10.0) / 3600, white_noise=D(0.3) / 60),
                   TriadErrors(bias_turn_on=1e-3, white_noise=0.06 / 60), 100.0)
    g, a = imu.apply(t, inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
                     inc[["dv_x", "dv_y", "dv_z"]].to_numpy(), rng=np.random.default_rng(5))
    gnss = simulate_gnss(prof.trajectory(t[::5]), {"rate": 20.0, "sigma_horizontal": 0.02,
                                                   "sigma_vertical": 0.04,
                                                   "sigma_velocity": 0.02},
                         np.random.default_rng(6))
    cfg = IntegrationConfig(sigma_att=(D(1), D(1), D(10)), sigma_gyro_bias=D(15) / 3600,
                            arw=D(0.5) / 60, vrw=0.1 / 60, estimate_lever_arm=True,
                            sigma_lever_arm=1.0)
    res = integrate((t, g, a), gnss, dict(prof.pva(t[0])), cfg)
    assert math.degrees(res.sigma["att_d"].iloc[-1]) > 5.0


@pytest.mark.parametrize("with_vel", [False, True])
def test_gnss_fix_storage_is_compact_and_covariances_are_the_frame_sigmas(with_vel):
    """Per fix the aid keeps ``[lat, lon, alt]`` (+ the velocity when used) and the three
    σ² of each covariance, not 3x3 matrices (a day at 10 Hz: 864000 fixes); the matrix of
    an epoch is ``diag(σ²)`` of the frame's own σ columns, no velocity one without a
    velocity."""
    import pandas as pd

    rng = np.random.default_rng(7)
    k = 50
    cols = {"t": np.arange(k, dtype=float), "lat": 45.0 + rng.normal(0, 1e-5, k),
            "lon": 7.0 + rng.normal(0, 1e-5, k), "alt": 100.0 + rng.normal(0, 1, k),
            "sigma_n": rng.uniform(0.5, 2, k), "sigma_e": rng.uniform(0.5, 2, k),
            "sigma_d": rng.uniform(1, 3, k)}
    if with_vel:
        cols.update({"VN": rng.normal(0, 1, k), "VE": rng.normal(0, 1, k),
                     "VD": rng.normal(0, 0.1, k), "sigma_vn": rng.uniform(0.05, 0.2, k),
                     "sigma_ve": rng.uniform(0.05, 0.2, k), "sigma_vd": rng.uniform(0.1, 0.3, k)})
    aid = GnssAid(pd.DataFrame(cols), 0.0, float(k))
    assert aid.has_vel is with_vel
    n_cols = 1 + ((6 + 3 + 3) if with_vel else (3 + 3))     # t, values, σ² per fix
    per_fix = sum(v.nbytes for v in vars(aid).values() if isinstance(v, np.ndarray)
                  and v.dtype == float) / k
    assert per_fix == 8 * n_cols
    assert not hasattr(aid, "R") and not hasattr(aid, "Rv")
    for row in (0, 17, k - 1):
        r_r = aid.noise_position(row)
        assert r_r.shape == (3, 3)
        expect = np.zeros((3, 3))
        for a, c in enumerate(("sigma_n", "sigma_e", "sigma_d")):
            expect[a, a] = cols[c][row] * cols[c][row]
        assert np.array_equal(r_r, expect)
        np.testing.assert_array_equal(aid.meas[row, :3],
                                      [math.radians(cols["lat"][row]),
                                       math.radians(cols["lon"][row]), cols["alt"][row]])
        if with_vel:
            expect_v = np.diag([cols[c][row] ** 2 for c in ("sigma_vn", "sigma_ve", "sigma_vd")])
            assert np.array_equal(aid.noise_velocity(row), expect_v)
            np.testing.assert_array_equal(aid.meas[row, 3:],
                                          [cols[c][row] for c in ("VN", "VE", "VD")])
    if not with_vel:
        assert aid.var_v is None and aid.meas.shape == (k, 3)
