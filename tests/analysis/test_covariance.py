"""Covariance analysis against a Monte Carlo of the navigator (free inertial)."""
import numpy as np
import pytest

from strapdown.analysis.budget import free_inertial_montecarlo
from strapdown.analysis.covariance import ErrorSources, covariance_analysis
from strapdown.motion.profile import Profile

SRC = ErrorSources(gyro_bias=1e-5, accel_bias=1e-3, arw=1e-4, vrw=1e-3)
N = 150
RATE = 100.0
T = 60.0


@pytest.fixture(scope="module")
def profile():
    return Profile.from_config({"start": {"lat": "45 deg", "lon": "10 deg", "alt": "100 m"},
                                "segments": [{"type": "hold", "duration": f"{T} s"}]})


def test_covariance_matches_monte_carlo(profile):
    cov = covariance_analysis(profile, SRC, dt=1.0)
    errs = free_inertial_montecarlo(profile, SRC, N, np.random.default_rng(20240909),
                                    [20.0, 40.0, 60.0], RATE)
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
