"""Analytic (coarse) alignment (:mod:`strapdown.alignment.analytic`): thesis eq. 2.32-2.38
against Monte Carlo and bad input (the error model alone: ``test_alignment_error_model.py``; the
stationarity checks: ``test_stationarity.py``).

Truth: :class:`strapdown.motion.analytic.Stationary` gives the exact ideal
increments; sensor errors are added by :class:`strapdown.imu.ImuModel` with the
white noise (ARW/VRW) and quantization of the ``stim300`` and ``nav_grade``
presets plus fixed, known biases (no scale-factor, misalignment or flicker
terms: the first-order model's inputs are exactly the bias and the noise).

Agreement criterion (the brief's "within 10 %"): over N = 300 seeds
(``numpy.random.default_rng(seed)``) the sample standard deviation of each
angle error is within 10 % of the model's σ (the sampling uncertainty of a
standard deviation from 300 samples is 4 %, so 10 % is 2.4 of it), and the
mean error is within 10 % of the model's bias error plus 3 σ/√N (the
sampling uncertainty of a mean). Because the heading σ of a MEMS gyro over
60 s is 50x its bias error, the bias part is also checked paired: the same
seed without the biases gives the noise-only error, and the mean of the
difference (biased minus unbiased, common random numbers) must be within 10 %
of the model's bias error.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown import rotation as rot
from strapdown.alignment.analytic import analytic_alignment
from strapdown.alignment.error_model import alignment_errors, alignment_sigma, required_duration
from strapdown.errors import InputError
from strapdown.imu import ImuModel
from strapdown.imu.triad import TriadErrors
from strapdown.motion.analytic import Stationary

DEG_H = math.radians(1.0) / 3600
G0 = 9.80665
N_SEEDS = 300
RATE = 100.0
T_AVG = 60.0


def _model(preset: str, gyro_bias, accel_bias) -> ImuModel:
    p = ImuModel.from_preset(preset)
    return ImuModel(TriadErrors(bias=gyro_bias, white_noise=p.gyro.white_noise,
                                quantization=p.gyro.quantization),
                    TriadErrors(bias=accel_bias, white_noise=p.accel.white_noise,
                                quantization=p.accel.quantization), RATE, name=preset)


CASES = [
    # preset, lat, heading, roll, pitch [deg], gyro bias [deg/h], accel bias [mg], method
    ("stim300", 50.0, 30.0, 0.0, 0.0, (0.3, -0.2, 0.1), (0.5, -0.3, 0.2), "analytic"),
    ("stim300", -30.0, 200.0, 2.0, -3.0, (-0.2, 0.3, 0.2), (-0.4, 0.6, 0.1), "analytic"),
    ("nav_grade", 50.0, 135.0, 0.0, 0.0, (0.01, 0.004, -0.01), (0.03, -0.02, 0.01), "analytic"),
    ("nav_grade", 70.0, 300.0, 1.0, 1.5, (0.006, -0.008, 0.003), (0.02, 0.03, -0.01), "wahba"),
]


@pytest.mark.parametrize("case", CASES, ids=[f"{c[0]}-lat{c[1]:g}-psi{c[2]:g}-{c[7]}"
                                             for c in CASES])
def test_monte_carlo_matches_error_model(case):
    preset, lat, psi, roll, pitch, bg_dh, ba_mg, method = case
    bg = np.array(bg_dh) * DEG_H
    ba = np.array(ba_mg) * 1e-3 * G0
    model = _model(preset, bg, ba)
    model0 = _model(preset, 0.0, 0.0)
    t = np.arange(int(T_AVG * RATE) + 1) / RATE
    inc = Stationary.from_deg(lat, 20.0, 150.0, roll, pitch, psi).imu_increments(t).to_numpy()
    arw, vrw = model.gyro.white_noise, model.accel.white_noise
    errs = np.empty((N_SEEDS, 3))
    errs0 = np.empty((N_SEEDS, 3))
    truth = np.radians([roll, pitch, psi])
    for seed in range(N_SEEDS):
        g, a = model.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(seed))
        r = analytic_alignment(t=t, dtheta=g, dv=a, lat=lat, alt=150.0, arw=arw, vrw=vrw,
                               gyro_bias=bg, accel_bias=ba, method=method)
        d = np.array([r.roll, r.pitch, r.heading]) - truth
        errs[seed] = (d + math.pi) % (2 * math.pi) - math.pi
        g0, a0 = model0.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(seed))
        r0 = analytic_alignment(t=t, dtheta=g0, dv=a0, lat=lat, alt=150.0, arw=arw, vrw=vrw,
                                method=method)
        d0 = np.array([r0.roll, r0.pitch, r0.heading]) - truth
        errs0[seed] = (d0 + math.pi) % (2 * math.pi) - math.pi
    lat_r = math.radians(lat)
    pred = alignment_errors(lat_r, math.radians(psi), ba, bg, math.radians(roll),
                            math.radians(pitch))
    bias = np.array([float(pred[k]) for k in ("roll", "pitch", "heading")])
    mat = rot.mat_from_rph(*np.radians([roll, pitch, psi]))
    sigma = alignment_sigma(mat, lat_r, T_AVG, arw, vrw)
    mean, std = errs.mean(axis=0), errs.std(axis=0, ddof=1)
    ratio = std / sigma
    paired = (errs - errs0).mean(axis=0)
    print(f"\n{preset} lat {lat} psi {psi}: std/sigma = {np.round(ratio, 3)}, "
          f"(mean - bias)/bias = {np.round((mean - bias) / bias, 3)}, paired "
          f"(mean diff - bias)/bias = {np.round((paired - bias) / bias, 4)}")
    assert np.all(np.abs(paired - bias) < 0.10 * np.abs(bias)), (paired, bias)
    assert np.all(np.abs(ratio - 1) < 0.10), (std, sigma)
    assert np.all(np.abs(mean - bias) <= 0.10 * np.abs(bias) + 3 * sigma / math.sqrt(N_SEEDS)), \
        (mean, bias)
    # the result object carries the same prediction, evaluated at the attitude it found
    at_est = alignment_errors(lat_r, r.heading, ba, bg, r.roll, r.pitch)
    assert np.allclose(r.bias_error, [float(at_est[k]) for k in ("roll", "pitch", "heading")],
                       rtol=1e-4, atol=1e-12)
    assert np.allclose(r.sigma, alignment_sigma(r.mat_nb, lat_r, T_AVG, arw, vrw), rtol=1e-4)


def test_ideal_imu_exact_and_result_fields():
    t = np.arange(0, 30.0 + 1e-9, 0.01)
    inc = Stationary.from_deg(34.0, 10.0, 5.0, -4.0, 7.0, 250.0).imu_increments(t).to_numpy()
    for method in ("analytic", "wahba"):
        r = analytic_alignment(t=t, dtheta=inc[:, :3], dv=inc[:, 3:], lat=34.0, alt=5.0,
                               method=method)
        assert np.allclose(r.rph_deg, [-4.0, 7.0, 250.0], atol=1e-8)
        assert np.allclose(rot.mat_from_quat(r.q_nb), r.mat_nb, atol=1e-12)
    assert r.init_line(10.0).split(",")[:6] == ["34", "10", "5", "0", "0", "0"]


def _ideal(motion, T=60.0, rate=100.0):
    t = np.arange(int(T * rate) + 1) / rate
    inc = motion.imu_increments(t).to_numpy()
    return t, inc[:, :3], inc[:, 3:]


def test_level_only_near_the_pole():
    t, g, a = _ideal(Stationary.from_deg(89.5, 0.0, 0.0, 1.0, -2.0, 30.0))
    r = analytic_alignment(t=t, dtheta=g, dv=a, lat=89.5, level_only=True)
    assert np.allclose(np.degrees([r.roll, r.pitch]), [1.0, -2.0], atol=1e-8)
    assert not r.heading_known and r.to_dict()["heading_known"] is False


def test_latitude_errors():
    t, g, a = _ideal(Stationary.from_deg(45.0, 0.0))
    with pytest.raises(InputError, match=r"outside \[-90, 90\]"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=95.0)
    with pytest.raises(InputError, match="too close to the pole"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=-89.0)


def test_interval_too_short_for_heading_accuracy():
    model = _model("stim300", 0.0, 0.0)
    t, g0, a0 = _ideal(Stationary.from_deg(45.0, 0.0), T=60.0)
    g, a = model.apply(t, g0, a0, rng=np.random.default_rng(1))
    arw = float(model.gyro.white_noise[0])
    with pytest.raises(InputError, match=r"too short .* about [0-9.e+]+ s of averaging"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=arw,
                           vrw=model.accel.white_noise, heading_accuracy=math.radians(1.0))
    need = required_duration(math.radians(1.0), math.radians(45.0), arw)
    assert 2000 < need < 3000            # (ARW / (u cos 45) / 1 deg)^2 ~ 2.5e3 s
    # the bias alone can make any interval too short
    with pytest.raises(InputError, match="gyro bias alone"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=arw, vrw=model.accel.white_noise,
                           gyro_bias=5 * DEG_H, heading_accuracy=math.radians(1.0))


def test_rates_imudata_input():
    from strapdown.io import ImuData
    t = np.arange(0, 20.0 + 1e-9, 0.01)
    m = Stationary.from_deg(-12.0, 0.0, 0.0, 3.0, 1.0, 75.0)
    imu = ImuData.from_frame(m.imu_rates(t))
    assert imu.kind == "rates"
    r = analytic_alignment(imu, lat=-12.0)
    assert np.allclose(r.rph_deg, [3.0, 1.0, 75.0], atol=1e-8)
