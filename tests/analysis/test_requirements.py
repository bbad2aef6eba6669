"""Tests of the requirement synthesis (strapdown.analysis.requirements)."""
import math

import pytest

from strapdown.analysis import requirements as rq
from strapdown.imu.transfer_function import TransferFunction
from strapdown.mechanization.coning import coning_drift_theory


@pytest.fixture(scope="module")
def default():
    return rq.synthesize_requirements()


def test_default_meets_criterion_by_closed_form_and_simulation(default):
    assert default["feasible"]
    assert default["total_drift_arcsec_s"] <= 0.1
    assert default["total_accel_g"] <= 3e-5
    tab = default["table"].dropna(subset=["margin"])
    assert (tab.margin >= 1.0).all()
    ver = rq.verify_requirements(default, duration=20.0)
    assert ver.ok.all(), ver


def test_tighter_criterion_never_looser(default):
    tight = rq.synthesize_requirements(rq.Criterion(drift_arcsec_s=0.03, accel_g=1e-5))
    a, b = default["design"], tight["design"]
    assert b["bandwidth_hz"] >= a["bandwidth_hz"]
    assert b["N"] >= a["N"]
    assert b["word_bits"] >= a["word_bits"]
    for k in ("lsb_rad", "gyro_bias_rad_s", "arw_rad_rt_s", "accel_lsb_m_s",
              "accel_bias_m_s2", "vrw_m_s_rt_s", "cycle_s"):
        assert b[k] <= a[k], k
    assert (tight["cycle_by_order"].max_cycle_s <= default["cycle_by_order"].max_cycle_s).all()


def test_bandwidth_closed_form_matches_simulation():
    tf = TransferFunction.thesis_gyro()
    th, f = math.radians(10 / 60), 40.0
    gain = abs(tf.response([f])[0])
    theory = rq.bandwidth_drift(th, f, gain)
    sim = rq.simulate_coning_drift(th, f, 1e-3, 4, tf=tf, duration=5.0)
    assert sim["drift"] == pytest.approx(float(theory), rel=0.02)
    # undetected cone: A = 0 gives Ω(1 - cos θ)
    assert rq.bandwidth_drift(th, f, 0.0) == pytest.approx(2 * math.pi * f * (1 - math.cos(th)))


def test_algorithm_residual_matches_simulation():
    th, f, h = math.radians(1.0), 20.0, 2e-3
    sim = rq.simulate_coning_drift(th, f, h, 2, duration=5.0)
    theory = coning_drift_theory(th, f, h / 2, 2)
    assert sim["drift"] == pytest.approx(float(theory), rel=0.05)


def test_quantization_bound_holds_and_random_model_is_not_enough():
    th, f, h, q, n = math.radians(400) / (2 * math.pi * 200), 200.0, 1e-3, 1e-5, 4
    w = math.radians(400)
    bound = 0.5 * w * q * rq.quantization_bound_factor(n)
    base = rq.simulate_coning_drift(th, f, h, n, duration=10.0)["drift_axial"]
    sims = [abs(rq.simulate_coning_drift(th, f, h, n, lsb=q, duration=10.0, seed=s)
                ["drift_axial"] - base) for s in range(3)]
    assert max(sims) <= bound
    # commensurate (periodic) motion: rectified drift far above the random-walk model
    assert max(sims) > 3 * rq.quantization_drift(q, w, h, 10.0, n)


def test_invalid_inputs():
    with pytest.raises(ValueError):
        rq.synthesize_requirements(rq.Criterion(allocation="max"))
    with pytest.raises(ValueError):
        rq.synthesize_requirements(rq.Criterion(drift_arcsec_s=0.0))
