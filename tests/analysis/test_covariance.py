"""Covariance analysis against a Monte Carlo of the navigator (free inertial)."""
import numpy as np
import pytest

from strapdown.analysis.covariance import covariance_analysis, ErrorSources
from strapdown.estimation.error_model import nav_state_error
from strapdown.mechanization.navigator import navigate
from strapdown.motion.profile import Profile

SRC = ErrorSources(gyro_bias=1e-5, accel_bias=1e-3, arw=1e-4, vrw=1e-3)
N = 150
RATE = 100.0
T = 60.0


@pytest.fixture(scope="module")
def profile():
    return Profile.from_config({"start": {"lat": "45 deg", "lon": "10 deg", "alt": "100 m"},
                                "segments": [{"type": "hold", "duration": f"{T} s"}]})


def _monte_carlo(profile, rng):
    t = profile.sample_times(RATE)
    ideal = profile.imu_increments(t)
    truth = None
    dt = 1.0 / RATE
    errs = []
    g0 = ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()
    a0 = ideal[["dv_x", "dv_y", "dv_z"]].to_numpy()
    for _ in range(N):
        # per run: turn-on biases (random constants) and white rate / force noise
        bg = rng.normal(0, SRC.gyro_bias, 3)
        ba = rng.normal(0, SRC.accel_bias, 3)
        imu = ideal.copy()
        ng = rng.normal(0, SRC.arw * np.sqrt(dt), g0.shape)
        na = rng.normal(0, SRC.vrw * np.sqrt(dt), a0.shape)
        g = g0 + bg * dt + ng
        a = a0 + ba * dt + na
        g[0] = a[0] = 0.0
        imu[["dtheta_x", "dtheta_y", "dtheta_z"]] = g
        imu[["dv_x", "dv_y", "dv_z"]] = a
        nav = navigate(imu, profile.pva())
        nav = nav.loc[[20.0, 40.0, 60.0]]
        if truth is None:
            truth = profile.trajectory(nav.index.to_numpy())
        e = nav_state_error(np.radians(nav.lat), np.radians(nav.lon), nav.alt,
                            nav[["VN", "VE", "VD"]].to_numpy(),
                            nav[["q_w", "q_x", "q_y", "q_z"]].to_numpy(),
                            np.radians(truth.lat), np.radians(truth.lon), truth.alt,
                            truth[["VN", "VE", "VD"]].to_numpy(),
                            truth[["q_w", "q_x", "q_y", "q_z"]].to_numpy())
        errs.append(e)
    return np.array(errs)  # (N, 3 times, 9)


def test_covariance_matches_monte_carlo(profile):
    cov = covariance_analysis(profile, SRC, dt=1.0)
    errs = _monte_carlo(profile, np.random.default_rng(20240909))
    sd_mc = np.sqrt(np.mean(errs ** 2, axis=0))  # zero-mean errors: RMS about 0
    cols = ["pos_n", "pos_e", "vel_n", "vel_e", "att_n", "att_e", "att_d"]
    idx = [0, 1, 3, 4, 6, 7, 8]
    rel_tol = 3.0 / np.sqrt(2 * (N - 1))
    for j, tk in enumerate([20.0, 40.0, 60.0]):
        for c, i in zip(cols, idx):
            s_cov = cov.loc[tk, f"sigma_{c}"]
            assert abs(sd_mc[j, i] - s_cov) <= rel_tol * s_cov, (tk, c, sd_mc[j, i], s_cov)


def test_gnss_aiding_bounds_position(profile):
    free = covariance_analysis(profile, SRC, dt=1.0)
    aided = covariance_analysis(profile, SRC, dt=1.0, aiding={"rate": 1.0, "sigma": 2.0})
    assert aided.sigma_pos_h.iloc[-1] < 2.0 * np.sqrt(2)
    assert aided.sigma_pos_h.iloc[-1] < free.sigma_pos_h.iloc[-1]
