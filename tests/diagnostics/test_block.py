"""Tests of strapdown.diagnostics.block: geometry, parity matrix, LS, TOML table."""
from __future__ import annotations

import numpy as np
import pytest

from strapdown.config import ConfigError
from strapdown.diagnostics.block import RedundantBlock, load_block


@pytest.mark.parametrize("name", RedundantBlock.presets())
def test_parity_matrix_of_presets(name):
    b = RedundantBlock.from_preset(name)
    assert b.H.shape == (b.n, 3) and b.V.shape == (b.n - 3, b.n)
    np.testing.assert_allclose(np.linalg.norm(b.axes, axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(b.V @ b.H, 0.0, atol=1e-14)
    np.testing.assert_allclose(b.V @ b.V.T, np.eye(b.n - 3), atol=1e-14)
    # V^T V is the projector onto the left null space: I - H (H^T H)^-1 H^T
    proj = np.eye(b.n) - b.H @ np.linalg.solve(b.H.T @ b.H, b.H.T)
    np.testing.assert_allclose(b.V.T @ b.V, proj, atol=1e-14)


def test_preset_geometry():
    cone = RedundantBlock.from_preset("cone6")
    # magic half-angle: H^T H = (n/3) I (isotropic)
    np.testing.assert_allclose(cone.H.T @ cone.H, 2.0 * np.eye(3), atol=1e-14)
    np.testing.assert_allclose(np.degrees(np.arccos(cone.axes[:, 2])), 54.7356103, atol=1e-6)
    skew = RedundantBlock.from_preset("triad_skew")
    np.testing.assert_allclose(skew.axes[3], np.ones(3) / np.sqrt(3.0))
    two = RedundantBlock.from_preset("two_triads")
    np.testing.assert_allclose(two.axes[3:] @ two.axes[3:].T, np.eye(3), atol=1e-14)
    with pytest.raises(ValueError, match="unknown block preset 'cube'"):
        RedundantBlock.from_preset("cube")


@pytest.mark.parametrize("name", RedundantBlock.presets())
def test_estimate_exact_without_noise(name):
    rng = np.random.default_rng(7)
    b = RedundantBlock.from_preset(name)
    x = rng.normal(size=(50, 3))
    m = x @ b.H.T
    np.testing.assert_allclose(b.estimate(m), x, atol=1e-12)
    for j in range(b.n):
        healthy = np.ones(b.n, dtype=bool)
        healthy[j] = False
        m_bad = m.copy()
        m_bad[:, j] += 1e3  # a huge fault on the excluded sensor has no effect
        np.testing.assert_allclose(b.estimate(m_bad, healthy), x, atol=1e-11)
    np.testing.assert_allclose(b.parity(m), 0.0, atol=1e-12)


def test_estimate_needs_three_independent_sensors():
    b = RedundantBlock.from_preset("cone6")
    m = np.zeros((2, 6))
    with pytest.raises(ValueError, match="only 2 healthy"):
        b.estimate(m, [True, True, False, False, False, False])
    # three healthy sensors that are coplanar (all in the x-y plane):
    skew = RedundantBlock([[1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="coplanar"):
        skew.estimate(np.zeros((1, 4)), [True, True, True, False])
    with pytest.raises(ValueError, match="shape"):
        b.estimate(m, [True] * 5)


def test_bad_geometry():
    with pytest.raises(ValueError, match="fewer than four sensors: no parity space"):
        RedundantBlock(np.eye(3))
    with pytest.raises(ValueError, match="coplanar"):
        RedundantBlock([[1, 0, 0], [0, 1, 0], [1, 1, 0], [1, -1, 0], [2, 1, 0]])
    with pytest.raises(ValueError, match="sensors 2 and 5 are collinear"):
        RedundantBlock([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -1, 1], [0, 0, -3]])
    with pytest.raises(ValueError, match="not finite"):
        RedundantBlock([[1, 0, 0], [0, 1, 0], [0, 0, 1], [np.nan, 1, 1]])
    with pytest.raises(ValueError, match="zero"):
        RedundantBlock([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 0]])
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        RedundantBlock(np.ones((5, 2)))


def test_simulate_noise_level():
    rng = np.random.default_rng(3)
    b = RedundantBlock.from_preset("cone6")
    sigma = np.array([1.0, 2.0, 3.0, 1.0, 2.0, 3.0]) * 1e-3
    x = np.tile([0.1, -0.2, 0.3], (20000, 1))
    m = b.simulate(x, sigma, rng)
    np.testing.assert_allclose((m - x @ b.H.T).std(axis=0), sigma, rtol=0.03)
    with pytest.raises(ValueError, match="sigma"):
        b.simulate(x, [1.0, 2.0], rng)


def test_table_round_trip():
    b = RedundantBlock.from_preset("cone6")
    assert b.to_table() == {"preset": "cone6"}
    assert RedundantBlock.from_table(b.to_table()).name == "cone6"
    custom = RedundantBlock([[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1], [1, -1, 1]])
    back = RedundantBlock.from_table(custom.to_table())
    np.testing.assert_allclose(back.axes, custom.axes, rtol=0, atol=0)
    noisy = RedundantBlock.from_table({"preset": "triad_skew", "sigma_gyro": "0.15 deg/s",
                                       "sigma_accel": "2 mg"})
    assert noisy.sigma_gyro == pytest.approx(np.radians(0.15))
    assert noisy.sigma_accel == pytest.approx(2e-3 * 9.80665)
    again = RedundantBlock.from_table(noisy.to_table())
    assert again.sigma_gyro == pytest.approx(noisy.sigma_gyro, rel=1e-15)


def test_table_errors_name_key():
    with pytest.raises(ConfigError, match="key 'block.preset'.*exactly one"):
        RedundantBlock.from_table({}, "x.toml")
    with pytest.raises(ConfigError, match="key 'block.axes'.*exactly one"):
        RedundantBlock.from_table({"preset": "cone6", "axes": [[1, 0, 0]]}, "x.toml")
    with pytest.raises(ConfigError, match="key 'block.axes'.*fewer than four"):
        RedundantBlock.from_table({"axes": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "x.toml")
    with pytest.raises(ConfigError, match="block.preset"):
        RedundantBlock.from_table({"preset": "cube"}, "x.toml")
    with pytest.raises(ConfigError, match="block.sigma_gyro"):
        RedundantBlock.from_table({"preset": "cone6", "sigma_gyro": "3 m"}, "x.toml")


def test_load_block(tmp_path):
    good = tmp_path / "good.toml"
    good.write_text('[other]\nx = 1\n\n[block]\npreset = "two_triads"\n'
                    'sigma_gyro = "0.1 deg/s"\n', encoding="utf-8")
    b = load_block(good)
    assert b.name == "two_triads" and b.n == 6
    bad = tmp_path / "bad.toml"
    bad.write_text('[block]\n'
                   'axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1]]\n', encoding="utf-8")
    with pytest.raises(ConfigError) as info:
        load_block(bad)
    msg = str(info.value)
    assert "bad.toml" in msg and "line 2" in msg and "block.axes" in msg and "collinear" in msg
    missing = tmp_path / "none.toml"
    missing.write_text("[imu]\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="none.toml.*key 'block'.*missing table"):
        load_block(missing)
    with pytest.raises(ConfigError, match="not found"):
        load_block(tmp_path / "absent.toml")
