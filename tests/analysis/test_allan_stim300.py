"""An Allan analysis of a simulated static STIM300 recovers the preset's noise terms.

The ``stim300`` preset: ARW 0.15 deg/sqrt(h), VRW 0.07 m/s/sqrt(h), bias instability
(IEEE-952 B, flicker floor 0.664 B) 0.5 deg/h and 0.05 mg. The record is an ideal static IMU
(constant Earth rate and gravity, :class:`strapdown.motion.analytic.Stationary`) through the
full preset model, except: a lower sample rate than the sensor's 2000 Hz, to keep the test fast
(ARW and VRW are root-PSDs and the flicker floor is an Allan level, none depends on the rate),
and no bandwidth filter (at the lower rate the 262 Hz filter is meaningless). The other error
terms are constant for a constant input and drop out of the ADEV; the ideal part is removed.

Estimates: N is the fitted white term (:func:`fit_noise_terms`); B is the fit's flat term
(``fit_value``: the weighted NNLS fit of ``σ² = 3 Q²/τ² + N²/τ + (0.664 B)²``, the terms
this model has), not the plain reading ``min σ / 0.664``: at the gyro the ARW meets the floor only
at T = 735 s, near the end of a 2-hour curve (800 s), so the minimum includes the ARW (+36 % on
average over 48 seeds), and at the accelerometer the minimum of a noisy flat curve is biased
low (-11 % .. -15 %). B is compared as the mean over the three axes.

Scratch runs of exactly these set-ups (seeds 0-23 and 100-123; fitted / true, mean and the
spread of the three-axis mean):

* 2 h at 100 Hz: ARW 0.9994 (sd 0.07 %), VRW 0.9986 (0.07 %), accelerometer B 1.004
  (sd 2.2 %, range 0.944-1.047).
* Gyro B from the same 2 hours: 0.94, sd 20 % (range 0.42-1.36; per axis 37 %): the floor
  emerges from the ARW only at the end of the curve, so 2 hours of STIM300 data cannot give
  the gyro bias instability to 10 % (the information bound, ~1/sqrt(f_c T) with the
  ARW/flicker corner f_c = 4.9e-4 Hz, is ~17 % for three axes). A 10 % assertion on it would
  pass only for lucky seeds.
* Gyro B from 48 h at 10 Hz: 0.996, sd 2.6 % (range 0.946-1.051): the test below.
"""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from strapdown.analysis.allan_fit import fit_noise_terms
from strapdown.analysis.allan_variance import allan_deviation
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.analytic import Stationary

TERMS = ("quantization", "white", "bias_instability")
ARW, VRW = 0.15, 0.07                     # deg/sqrt(h), m/s/sqrt(h)
B_GYRO, B_ACCEL = 0.5, 50.0               # deg/h, ug (0.05 mg)
SEED = 20240607


def stim300(rate: float) -> ImuModel:
    return ImuModel.from_preset("stim300", rate=rate, gyro={"bandwidth": False},
                                accel={"bandwidth": False})


def fitted(data: np.ndarray, rate: float, sensor: str) -> dict:
    df = allan_deviation(data, rate, "increments", sensor=sensor)
    return fit_noise_terms(df, TERMS)


def test_two_hour_static_stim300_recovers_arw_vrw_and_accel_bias_instability():
    rate = 100.0
    t = np.arange(2 * 3600 * int(rate) + 1) / rate
    ideal = Stationary.from_deg(45.0, 0.0, 0.0).imu_increments(t)
    g0 = ideal[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy()
    a0 = ideal[["dv_x", "dv_y", "dv_z"]].to_numpy()
    g, a = stim300(rate).apply(t, g0, a0, "increments", rng=np.random.default_rng(SEED))
    fg = fitted((g - g0)[1:], rate, "gyro")
    fa = fitted((a - a0)[1:], rate, "accel")
    for ax in "xyz":
        assert fg[ax]["terms"]["white"]["catalogue_unit"] == "deg/sqrt(h)"
        assert fg[ax]["terms"]["white"]["catalogue"] == pytest.approx(ARW, rel=0.10)
        assert fa[ax]["terms"]["white"]["catalogue"] == pytest.approx(VRW, rel=0.10)
    b_accel = [fa[ax]["terms"]["bias_instability"]["fit_catalogue"] for ax in "xyz"]
    assert fa["x"]["terms"]["bias_instability"]["catalogue_unit"] == "ug"
    assert np.mean(b_accel) == pytest.approx(B_ACCEL, rel=0.10)
    assert np.all(np.abs(np.array(b_accel) / B_ACCEL - 1) < 0.25)
    # the gyro's 2-hour flat term is reported, but too uncertain for 10 % (module notes)
    b_gyro = [fg[ax]["terms"]["bias_instability"]["fit_catalogue"] for ax in "xyz"]
    assert np.all(np.isfinite(b_gyro))


def test_static_stim300_gyro_bias_instability_from_48_hours():
    rate = 10.0
    n = 48 * 3600 * int(rate) + 1
    gyro = stim300(rate).gyro
    model = ImuModel(gyro, TriadErrors(), rate)   # gyro triad only
    w = np.tile(Stationary.from_deg(45.0, 0.0, 0.0).imu_rates(np.zeros(1))[
        ["gyro_x", "gyro_y", "gyro_z"]].to_numpy()[0] / rate, (n, 1))
    w[0] = 0.0
    g, _ = model.apply(None, w, np.zeros((n, 3)), "increments", rng=np.random.default_rng(SEED))
    f = fitted((g - w)[1:], rate, "gyro")
    for ax in "xyz":
        assert f[ax]["terms"]["white"]["catalogue"] == pytest.approx(ARW, rel=0.10)
    b = [f[ax]["terms"]["bias_instability"]["fit_catalogue"] for ax in "xyz"]
    assert f["x"]["terms"]["bias_instability"]["catalogue_unit"] == "deg/h"
    assert np.mean(b) == pytest.approx(B_GYRO, rel=0.10)
    assert np.all(np.abs(np.array(b) / B_GYRO - 1) < 0.25)


# ------------------------------------------ the two fixes of the Allan analysis these
# recoveries need (fit weights from the fitted curve; no phase noise after frequency noise)
def test_fit_flat_term_is_unbiased_with_fitted_weights():
    # measured Allan variances with the chi-squared scatter of their edf about N^2/tau + c0
    # (ARW/floor crossing at 227 s): the mean fitted B over 400 draws is B (Jensen: -0.1 %);
    # weights from the measured variances alone gave -1.8 % +- 0.12 %
    rng = np.random.default_rng(1)
    tau = np.logspace(0.0, 3.0, 31)
    edf = np.maximum(1.5 * 36000.0 / tau, 3.0)
    n_white, b = 1e-3, 1e-4
    theory = n_white**2 / tau + (0.664 * b) ** 2
    est = []
    for _ in range(400):
        var = theory * rng.chisquare(edf) / edf
        df = pd.DataFrame({"tau": tau, "adev": np.sqrt(var), "edf": edf})
        est.append(fit_noise_terms(df, ("white", "bias_instability"))
                   ["terms"]["bias_instability"]["fit_value"])
    assert np.mean(est) / b == pytest.approx(1.0, abs=0.006)


def test_no_phase_noise_type_after_frequency_noise(monkeypatch):
    import strapdown.analysis.allan_variance as allan_variance

    found = iter([2, 0, -1, 2, None, 1, -2, 0])
    monkeypatch.setattr(allan_variance, "_noise_id", lambda phase, m: next(found))
    alpha = allan_variance._noise_types(np.zeros(10), np.arange(1, 9))
    np.testing.assert_array_equal(alpha, [2, 0, -1, 0, 0, 0, -2, 0])
