"""Tests of strapdown.calibration.stand: positions, true inputs, simulated outputs."""
import numpy as np
import pytest

from strapdown.calibration import TriadCalibration
from strapdown.calibration import stand
from strapdown.earth import RATE, normal_gravity
from strapdown.errors import InputError

LAT = np.deg2rad(50.45)


@pytest.mark.parametrize("kind,n", [("6", 6), ("12", 12), ("18", 18), ("24", 24),
                                    ("single_axis", 12)])
def test_positions_are_rotations_and_gravity_has_the_local_magnitude(kind, n):
    m = stand.positions(kind)
    assert m.shape == (n, 3, 3)
    np.testing.assert_allclose(m @ m.transpose(0, 2, 1), np.broadcast_to(np.eye(3), m.shape),
                               atol=1e-15)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-15)
    f = stand.static_specific_force(m, LAT, 100.0)
    np.testing.assert_allclose(np.linalg.norm(f, axis=1), normal_gravity(LAT, 100.0),
                               rtol=1e-15)
    w = stand.static_earth_rate(m, LAT)
    np.testing.assert_allclose(np.linalg.norm(w, axis=1), RATE, rtol=1e-14)
    # the Earth rate's vertical component along the up direction is RATE sin(lat)
    up = stand.up_directions(kind)
    np.testing.assert_allclose(np.sum(w * up, axis=1), RATE * np.sin(LAT), atol=1e-19)


def test_six_positions_are_each_axis_up_and_down():
    f = stand.static_specific_force(stand.positions("6"), LAT)
    g = float(normal_gravity(LAT, 0.0))
    expect = g * np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    np.testing.assert_allclose(f, expect, atol=1e-15)
    assert stand.position_labels("6") == ["+x up", "-x up", "+y up", "-y up", "+z up", "-z up"]
    # the 24 contain the 6 turned 90 deg about the vertical: same force, other Earth rate
    m24 = stand.positions("24")
    np.testing.assert_allclose(stand.static_specific_force(m24[18:], LAT), expect, atol=1e-14)
    assert not np.allclose(stand.static_earth_rate(m24[18:], LAT),
                           stand.static_earth_rate(stand.positions("6"), LAT))


def test_single_axis_head_contains_each_canonical_position_twice():
    labels = stand.position_labels("single_axis")
    for lab in ["+x up", "-x up", "+y up", "-y up", "+z up", "-z up"]:
        assert labels.count(lab) == 2
    m = stand.positions("single_axis")
    # the shaft (north, row 0 of mat_nb) is x, then y, then z for 4 positions each
    np.testing.assert_allclose(m[:, 0, :], np.repeat(np.eye(3), 4, axis=0), atol=1e-15)


def test_rate_table_programme():
    w = stand.rate_table_programme()
    assert w.shape == (21, 3)
    np.testing.assert_allclose(w[:7, 0], np.deg2rad(np.arange(-300, 301, 100)))
    np.testing.assert_allclose(w[7:14, 1], np.deg2rad(np.arange(-300, 301, 100)))
    assert np.count_nonzero(w[:7, 1:]) == 0
    we = stand.rate_table_programme((-100, 0, 100), "z", lat=LAT) - \
        stand.rate_table_programme((-100, 0, 100), "z")
    np.testing.assert_allclose(we[[0, 2]], [[0, 0, RATE * np.sin(LAT)]] * 2, atol=1e-20)
    np.testing.assert_allclose(we[1], stand.static_earth_rate(stand.positions("6")[4], LAT)[0])
    with pytest.raises(InputError):
        stand.rate_table_programme(axes="xq")
    with pytest.raises(InputError):
        stand.positions("7")


def test_simulated_outputs_follow_the_model_and_noise_level():
    rng = np.random.default_rng(5)
    cal = TriadCalibration("accel", np.eye(3) * 1.01, [0.1, -0.2, 0.3])
    f = stand.static_specific_force(stand.positions("6"), LAT)
    fr = np.tile(f, (2000, 1))
    u = stand.simulate_outputs(cal, fr, [1e-3, 2e-3, 4e-3], 4.0, rng)
    r = u - cal.apply(fr)
    # sigma = N / sqrt(T); the sample std of 12000 values is within 3 % (5 sigma)
    np.testing.assert_allclose(r.std(axis=0), np.array([1e-3, 2e-3, 4e-3]) / 2.0, rtol=0.03)
    a = stand.simulate_outputs(cal, f, 1e-3, 1.0, np.random.default_rng(9))
    b = stand.simulate_outputs(cal, f, 1e-3, 1.0, np.random.default_rng(9))
    np.testing.assert_array_equal(a, b)
