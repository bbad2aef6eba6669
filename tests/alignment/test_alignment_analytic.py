"""Analytic (coarse) alignment: thesis eq. 2.32-2.38 against Monte Carlo and bad input.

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
from strapdown.alignment.fig_2_14 import fig_2_14_data, plot_fig_2_14
from strapdown.errors import InputError
from strapdown.imu import ImuModel
from strapdown.imu.triad import TriadErrors
from strapdown.motion.analytic import Coning, ConstantTurn, Stationary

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


def test_level_formula_matches_thesis_238_shape():
    """Level body, equal errors on all axes: heading error
    -(sin psi + cos psi) dw/(u cos lat) + tan(lat)(sin psi + cos psi) dg/g, zero at
    psi0 = -45 and 135 deg (thesis Fig. 2.14 d)."""
    lat = math.radians(50.0)
    psi = np.radians(np.arange(-180, 181, 5.0))
    dw, dg = 0.01 * DEG_H, 1e-4 * G0
    e = alignment_errors(lat, psi, dg, dw, g=G0)
    wn = 7.292115e-5 * math.cos(lat)
    expect = (-(np.sin(psi) + np.cos(psi)) * dw / wn
              + math.tan(lat) * (np.sin(psi) + np.cos(psi)) * dg / G0)
    assert np.allclose(e["heading"], expect, rtol=1e-9, atol=1e-15)
    assert np.allclose(e["pitch"], dg / G0) and np.allclose(e["roll"], -dg / G0)
    d = fig_2_14_data()["d"]
    small = d.loc[d["heading"].abs() < 1e-9 + d["heading"].abs().min() * 1.0001, "heading_deg"]
    assert sorted(np.round(small.to_numpy())) == [-45.0, 135.0]
    # magnitude at psi0 = 0 deg: 0.01 deg/h / (u cos 50) ~ 3.6 arcmin minus the accel part
    d0 = fig_2_14_data()["d"].set_index("heading_deg").loc[0.0, "heading"]
    assert -3.6 < d0 < -3.0


def test_fig_2_14_plot(tmp_path):
    fig = plot_fig_2_14(path=tmp_path / "fig.png")
    assert (tmp_path / "fig.png").stat().st_size > 10_000
    assert len(fig.axes) == 4


def _ideal(motion, T=60.0, rate=100.0):
    t = np.arange(int(T * rate) + 1) / rate
    inc = motion.imu_increments(t).to_numpy()
    return t, inc[:, :3], inc[:, 3:]


def test_turning_base_is_rejected():
    t, g, a = _ideal(ConstantTurn.from_deg(45.0, 0.0, 0.0, 0.0, 0.5, 0.0))
    with pytest.raises(InputError, match="not stationary.*mean angular rate"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0)


def test_coning_vibration_is_rejected():
    # 0.5 deg half-angle at 2 Hz: the coning rectifies into a mean rate of ~100 deg/h
    t, g, a = _ideal(Coning.from_deg(0.5, 2.0, 45.0, 0.0), rate=200.0)
    with pytest.raises(InputError, match="not stationary.*mean angular rate"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0)
    # a small cone with the sensor noise given: angular vibration -> levels, no heading
    t, g, a = _ideal(Coning.from_deg(0.05, 2.0, 45.0, 0.0), rate=200.0)
    p = ImuModel.from_preset("stim300")
    r = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=p.gyro.white_noise,
                           vrw=p.accel.white_noise)
    assert r.stationarity.rate_vibration and "scatter" in r.stationarity.vibration[0]
    assert math.isnan(r.heading) and "angular vibration" in r.extra["heading_unknown"]
    assert r.method == "analytic-level" and r.sigma[2] == math.inf
    # gyrocompassing demanded: an error naming why
    with pytest.raises(InputError, match="heading cannot be computed.*vibration"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, arw=p.gyro.white_noise,
                           vrw=p.accel.white_noise, level_only=False)


def _vibrating_car(T=60.0, seed=0, accel_bias=(0.0, 0.0, 0.0), moving=False):
    """A parked car with the engine on (25 Hz angular + linear vibration, per-sample rate
    scatter ~0.02 rad/s as measured) and a MEMS IMU (500 deg/h gyro biases); ``moving``:
    the car drives off half-way."""
    from strapdown.motion.profile import Profile
    from strapdown.motion.segments import Accelerate, Hold, Start, Vibration
    vib = Vibration(frequency=25.0, angular=(math.radians(0.012), math.radians(0.008),
                                             math.radians(0.006)),
                    linear=(0.8, 0.5, 1.0), angular_phase=(0.0, 1.0, 2.0))
    segs = [Hold(duration=T, vibration=vib)]
    if moving:
        segs = [Hold(duration=T / 2, vibration=vib), Accelerate(speed=5.0, duration=10.0),
                Accelerate(speed=0.0, duration=10.0), Hold(duration=T / 2 - 20.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 120.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE) + 1) / RATE
    inc = prof.imu_increments(t).to_numpy()
    m = ImuModel(TriadErrors(bias=np.array([500.0, -400.0, 450.0]) * DEG_H,
                             white_noise=math.radians(0.5) / 60),
                 TriadErrors(bias=np.asarray(accel_bias) * 1e-3 * G0, white_noise=0.1 / 60),
                 RATE)
    g, a = m.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(seed))
    return t, g, a


def test_vibrating_parked_car_levels_and_motion_is_still_refused():
    t, g, a = _vibrating_car()
    assert (g[1:] * RATE).std(axis=0)[0] > 0.02          # above the old absolute limit
    r = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True)
    assert r.stationarity.stationary and r.stationarity.rate_vibration
    assert abs(math.degrees(r.roll)) < 3 * math.degrees(r.sigma[0]) + 1e-4
    assert abs(math.degrees(r.pitch)) < 3 * math.degrees(r.sigma[1]) + 1e-4
    assert math.isnan(r.heading) and r.sigma[2] == math.inf
    # automatic fallback: the gyro class (500 deg/h) cannot gyrocompass
    r2 = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, gyro_bias=500 * DEG_H)
    assert math.isnan(r2.heading) and "cannot gyrocompass" in r2.extra["heading_unknown"]
    assert r2.roll == pytest.approx(r.roll, abs=1e-12)
    # an accelerometer bias gives its predicted levelling error
    t, g, a = _vibrating_car(accel_bias=(2.0, -1.5, 1.0), seed=1)
    ab = np.array([2.0, -1.5, 1.0]) * 1e-3 * G0
    r3 = analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True,
                            accel_bias=ab)
    err = np.array([r3.roll, r3.pitch]) - r3.bias_error[:2]
    assert np.all(np.abs(err) < 3 * r3.sigma[:2] + 1e-6), (np.degrees(err), r3.sigma)
    assert math.degrees(abs(r3.bias_error[1])) > 0.1
    # real motion is refused even in level-only mode (block means drift)
    t, g, a = _vibrating_car(moving=True)
    with pytest.raises(InputError, match="not stationary.*specific force drifts"):
        analytic_alignment(t=t, dtheta=g, dv=a, lat=45.0, alt=300.0, level_only=True)


def test_stationarity_limits_from_the_sensor_class():
    from strapdown.alignment.stationarity import stationarity_limits
    p = ImuModel.from_preset("stim300")
    lim = stationarity_limits(float(p.gyro.white_noise[0]), float(p.accel.white_noise[0]),
                              5 * DEG_H, 1e-2, rate=100.0)
    assert lim.max_rate_scatter == pytest.approx(5 * p.gyro.white_noise[0] * 10.0)
    assert lim.gyro_bias == pytest.approx(2 * 7.292115e-5)     # 2 u > 2 x 5 deg/h
    assert lim.accel_bias == pytest.approx(0.05)
    assert stationarity_limits().max_rate_scatter == 0.02
    assert stationarity_limits(gyro_bias=500 * DEG_H).gyro_bias == pytest.approx(1000 * DEG_H)
    with pytest.raises(InputError, match="arw"):
        stationarity_limits(arw=-1.0)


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
