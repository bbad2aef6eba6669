"""The pipeline's per-epoch kernels against the numpy forms they replace."""
import math

import numpy as np
import pytest

from strapdown.earth import radii_of_curvature
from strapdown.estimation._pipeline_kernels import _compensate_nb, _extrapolate_nb
from strapdown.estimation.error_model import ErrorModel


@pytest.mark.parametrize("states, mis", [(15, False), (21, False), (15, True), (21, True)])
def test_compensation_inverts_the_sensor_model(states, mis):
    """Increments corrupted by the forward model ``meas = (I + diag(s) + M) true + b dt``
    (couplings ``M[a, b] = m_ab``, pairs xy xz yx yz zx zy) are recovered exactly."""
    rng = np.random.default_rng(states + mis)
    model = ErrorModel(states, misalignment=mis)
    sens = np.zeros(model.n)
    sens[9:] = rng.normal(0.0, 1e-3, model.n - 9)
    m = 57
    dts = rng.uniform(0.004, 0.006, m)
    true_g = rng.normal(0.0, 1e-3, (m, 3))
    true_a = rng.normal(0.0, 5e-2, (m, 3))
    pairs = ((0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1))
    meas = []
    for true, bias, scale, coup in ((true_g, "gyro_bias", "gyro_scale", "gyro_misalignment"),
                                    (true_a, "accel_bias", "accel_scale",
                                     "accel_misalignment")):
        A = np.eye(3)
        if states == 21:
            A += np.diag(sens[model.index[scale]])
        if mis:
            for (a, b), v in zip(pairs, sens[model.index[coup]]):
                A[a, b] = v
        meas.append(true @ A.T + sens[model.index[bias]] * dts[:, None])
    g, a = model.compensate_arrays(meas[0], meas[1], dts, sens)
    np.testing.assert_allclose(g, true_g, rtol=0, atol=1e-15)
    np.testing.assert_allclose(a, true_a, rtol=0, atol=1e-13)
    out_g, out_a = np.empty_like(g), np.empty_like(a)
    _compensate_nb(meas[0], meas[1], dts, sens, model.ncore, model.i_mis, out_g, out_a)
    np.testing.assert_array_equal(out_g, g)
    assert np.abs(meas[0] - true_g).max() > 1e-7          # there was an error to remove


def test_extrapolation_closed_form():
    est = np.r_[10.0, math.radians(45.0), math.radians(7.0), 300.0, 10.0, -5.0, 1.0,
                1.0, 0.0, 0.0, 0.0]
    a_n = np.array([0.5, 0.2, -0.1])
    dt = 0.11
    out = np.empty(11)
    _extrapolate_nb(est, dt, a_n, out)
    r_m, r_n = radii_of_curvature(est[1])
    d = est[4:7] * dt + 0.5 * a_n * dt ** 2
    assert out[1] == pytest.approx(est[1] + d[0] / (r_m + 300.0), rel=1e-15)
    assert out[2] == pytest.approx(est[2] + d[1] / ((r_n + 300.0) * math.cos(est[1])),
                                   rel=1e-15)
    assert out[3] == pytest.approx(300.0 - d[2], rel=1e-15)
    np.testing.assert_allclose(out[4:7], est[4:7] + a_n * dt, rtol=1e-15)
    np.testing.assert_array_equal(out[7:], est[7:])
