"""Tests of strapdown.calibration.model: the triad model, its inverse and the TOML file."""
import numpy as np
import pytest

from strapdown.calibration import (ImuCalibration, TriadCalibration, load_calibration,
                                   save_calibration)
from strapdown.config import ConfigError

rng = np.random.default_rng(3)
K_G = np.eye(3) + np.diag([3e-4, -2e-4, 5e-4]) + 1e-4 * (rng.standard_normal((3, 3)) * ~np.eye(3, dtype=bool))
G_S = 1e-5 * rng.standard_normal((3, 3))


def test_correct_inverts_apply_and_increments_match_rates():
    acc = TriadCalibration("accel", np.eye(3) + 2e-3 * rng.standard_normal((3, 3)),
                           [0.01, -0.02, 0.005])
    gyr = TriadCalibration("gyro", K_G, [1e-5, -2e-5, 3e-6], G_S)
    f = rng.normal(0, 5, (50, 3))
    w = rng.normal(0, 1, (50, 3))
    u_a = acc.apply(f)
    u_g = gyr.apply(w, f)
    np.testing.assert_allclose(acc.correct(u_a), f, atol=1e-12)
    np.testing.assert_allclose(gyr.correct(u_g, f), w, atol=1e-12)
    cal = ImuCalibration(gyr, acc)
    g, a = cal.correct_rates(u_g, u_a)
    np.testing.assert_allclose(a, f, atol=1e-12)
    np.testing.assert_allclose(g, w, atol=1e-12)
    # increments over constant intervals: the same as rates times dt
    dt = 0.01
    t = np.arange(51) * dt
    gi, ai = cal.correct_increments(t, np.vstack([np.zeros(3), u_g * dt]),
                                    np.vstack([np.zeros(3), u_a * dt]))
    np.testing.assert_allclose(ai[1:], f * dt, atol=1e-13)
    np.testing.assert_allclose(gi[1:], w * dt, atol=1e-13)
    assert np.allclose(acc.scale_factor, np.diagonal(acc.matrix) - 1)


def test_file_round_trip_with_units(tmp_path):
    cov = np.diag(np.r_[np.full(9, 1e-10), np.full(3, 1e-12), np.full(9, 1e-14)])
    gyr = TriadCalibration("gyro", K_G, [1e-5, -2e-5, 3e-6], G_S, cov, {"method": "test"})
    acc = TriadCalibration("accel", np.eye(3), [0.01, 0.0, -0.01])
    p = save_calibration(ImuCalibration(gyr, acc, {"source": "unit test"}), tmp_path / "c.toml")
    back = load_calibration(p)
    np.testing.assert_array_equal(back.gyro.matrix, gyr.matrix)
    np.testing.assert_allclose(back.gyro.bias, gyr.bias, rtol=1e-15)
    np.testing.assert_allclose(back.gyro.g_sensitivity, G_S, rtol=1e-15)
    np.testing.assert_allclose(np.sqrt(np.diagonal(back.gyro.covariance)),
                               np.sqrt(np.diagonal(cov)), rtol=1e-12)
    assert back.info["source"] == "unit test" and back.accel.covariance is None
    # catalogue units are accepted
    (tmp_path / "u.toml").write_text('[gyro]\nmatrix = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n'
                                     'bias = ["1 deg/h", "0 deg/h", "-2 deg/h"]\n')
    g = load_calibration(tmp_path / "u.toml").gyro
    np.testing.assert_allclose(g.bias, np.radians([1, 0, -2]) / 3600)


@pytest.mark.parametrize("text, key", [
    ('[gyro]\nmatrix = [[1,0,0],[0,1,0],[0,0,1]]\nbias = ["1 m", "0 m", "0 m"]\n', "gyro.bias"),
    ('[gyro]\nmatrix = [[1,0,0],[0,1,0]]\nbias = ["0 rad/s", "0 rad/s", "0 rad/s"]\n',
     "gyro.matrix"),
    ('[accel]\nmatrix = [[1,0,0],[0,1,0],[0,0,1]]\nbias = ["0 mg", "0 mg", "0 mg"]\nscale = 1\n',
     "accel.scale"),
    ('[magnetometer]\n', "magnetometer"),
])
def test_bad_files_name_the_key(tmp_path, text, key):
    (tmp_path / "b.toml").write_text(text)
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_calibration(tmp_path / "b.toml")
