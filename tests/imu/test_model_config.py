"""Tests of strapdown.imu.model_config: the [imu] table in catalogue units, converted by hand."""
from __future__ import annotations

import json
import math
import tomllib

import numpy as np
import pytest

from strapdown.config import ConfigError
from strapdown.imu.model import ImuModel
from strapdown.imu.noise_processes import FLICKER_RANGE, GM_ALLAN_PEAK

DEG = math.pi / 180.0

TOML = """
[imu]
rate = "1000 Hz"
reference_temperature = 20.0
[imu.gyro]
arw = "0.15 deg/sqrt(h)"
bias_instability = "0.5 deg/h"
bias_instability_model = "gauss_markov"
bias_correlation_time = "100 s"
bias = ["1 deg/h", "-2 deg/h", "0 deg/h"]
scale_factor = "300 ppm"
scale_factor_asymmetry = "20 ppm"
misalignment_alpha = ["10 arcsec", "-5 arcsec", "0 arcsec"]
misalignment_beta = "1 mrad"
range = "400 deg/s"
quantization = "1e-7 rad"
bandwidth = "40 Hz"
g_sensitivity = "2 deg/h/g"
bias_temperature = "0.01 deg/h/°C"
[imu.accel]
vrw = "50 ug/sqrt(Hz)"
bias_gm_driving = "1e-5 m/s^2/sqrt(s)"
bias_correlation_time = "inf"
bias_turn_on = "0.75 mg"
range = "10 g"
scale_factor_temperature = "10 ppm/K"
lever_arms = [["1 cm", "0 cm", "0 cm"], ["0 cm", "2 cm", "0 cm"], ["0 m", "0 m", "0.5 cm"]]
transfer_function = { num = [1.0], den = [0.001, 1.0] }
"""


def test_from_config_converts_catalogue_units():
    table = tomllib.loads(TOML)["imu"]
    m = ImuModel.from_config(table, source="run.toml")
    assert m.rate == 1000.0 and m.reference_temperature == 20.0
    g, a = m.gyro, m.accel
    np.testing.assert_allclose(g.white_noise, 0.15 * DEG / 60, rtol=1e-12)
    np.testing.assert_allclose(g.gm_sigma, 0.664 * 0.5 * DEG / 3600 / GM_ALLAN_PEAK, rtol=1e-12)
    np.testing.assert_allclose(g.gm_tau, 100.0)
    assert np.all(g.bias_instability == 0) and g.flicker_tau.size == 0
    np.testing.assert_allclose(g.bias, np.array([1, -2, 0]) * DEG / 3600, rtol=1e-12)
    np.testing.assert_allclose(g.scale_factor, 3e-4, rtol=1e-12)
    np.testing.assert_allclose(g.misalignment_alpha, np.array([10, -5, 0]) * DEG / 3600,
                               rtol=1e-12)
    np.testing.assert_allclose(g.misalignment_beta, 1e-3, rtol=1e-12)
    np.testing.assert_allclose(g.measurement_range, 400 * DEG, rtol=1e-12)
    np.testing.assert_allclose(g.quantization, 1e-7)
    np.testing.assert_allclose(np.diag(g.g_sensitivity), 2 * DEG / 3600 / 9.80665, rtol=1e-12)
    np.testing.assert_allclose(g.bias_temperature, 0.01 * DEG / 3600, rtol=1e-12)
    np.testing.assert_allclose(abs(g.bandwidth.response(40.0)[0]), math.sqrt(0.5), rtol=1e-9)
    np.testing.assert_allclose(a.white_noise, 50e-6 * 9.80665, rtol=1e-12)
    assert np.all(np.isinf(a.gm_tau)) and np.all(np.isinf(a.gm_sigma))
    np.testing.assert_allclose(a.gm_driving, 1e-5)
    np.testing.assert_allclose(a.bias_turn_on, 0.75e-3 * 9.80665, rtol=1e-12)
    np.testing.assert_allclose(a.measurement_range, 10 * 9.80665, rtol=1e-12)
    np.testing.assert_allclose(a.scale_factor_temperature, 1e-5, rtol=1e-12)
    np.testing.assert_allclose(a.lever_arms, np.diag([0.01, 0.02, 0.005]), rtol=1e-12)
    assert a.bandwidth.den == (0.001, 1.0)
    d = m.describe()
    json.dumps(d, allow_nan=False)
    assert d["accel"]["gm_tau"] == ["inf", "inf", "inf"]
    assert d["gyro"]["flicker_tau"] == [] and "flicker_nodes" in d["conventions"]
    assert d["random_streams"][-2:] == ["gyro.flicker", "accel.flicker"]
    assert d["gyro"]["units"]["white_noise"] == "rad/sqrt(s)"
    assert len(d["gyro"]["bandwidth"]["discrete_b"]) == 4


@pytest.mark.parametrize("gyro, key, message", [
    ({"arww": "0.15 deg/sqrt(h)"}, "imu.gyro.arww", "did you mean 'arw'"),
    ({"bias": "0.5 m"}, "imu.gyro.bias", "wrong dimension"),
    ({"arw": 0.15}, "imu.gyro.arw", "no unit"),
    ({"arw": "0.15"}, "imu.gyro.arw", "no unit"),
    ({"misalignment_alpha": ["1 arcsec", "2 m", "0 arcsec"]}, "imu.gyro.misalignment_alpha[1]",
     "wrong dimension"),
    ({"misalignment_alpha": ["1 arcsec", "2 arcsec"]}, "imu.gyro.misalignment_alpha",
     "array of 3"),
    ({"bias_instability": "1 deg/h", "bias_instability_model": "gauss_markov"},
     "imu.gyro.bias_correlation_time", "missing"),
    ({"bias_instability": "1 deg/h", "bias_instability_model": "gauss_markov",
      "bias_correlation_time": "inf"}, "imu.gyro.bias_correlation_time", "finite"),
    ({"bias_instability": "1 deg/h", "bias_correlation_time": "100 s"},
     "imu.gyro.bias_correlation_time", "no single correlation time"),
    ({"bias_instability": "1 deg/h", "bias_instability_model": "pink"},
     "imu.gyro.bias_instability_model", "flicker"),
    ({"bias_instability": "1 deg/h", "bias_instability_range": ["10 s", "20 s"]},
     "imu.gyro.bias_instability_range", "at least 10"),
    ({"bias_instability": "1 deg/h", "bias_instability_range": ["1 s"]},
     "imu.gyro.bias_instability_range", "array of 2"),
    ({"bias_instability": "1 deg/h", "bias_instability_range": ["1 s", "1 m"]},
     "imu.gyro.bias_instability_range[1]", "wrong dimension"),
    ({"bias_gm_sigma": "1 deg/h", "bias_correlation_time": "1 s",
      "bias_instability_range": ["1 s", "1e3 s"]}, "imu.gyro.bias_instability_range",
     "flicker"),
    ({"bias_instability": "1 deg/h", "bias_gm_sigma": "1 deg/h",
      "bias_correlation_time": "1 s"}, "imu.gyro.bias_gm_sigma", "only one"),
    ({"bandwidth": "40 m"}, "imu.gyro.bandwidth", "wrong dimension"),
    ({"bandwidth": "40 Hz", "resonant_peak": 0.5}, "imu.gyro.resonant_peak", "minimum"),
    ({"transfer_function": {"num": [1.0], "den": [1.0, -1.0]}}, "imu.gyro.transfer_function",
     "stable"),
    ({"range": "-5 deg/s"}, "imu.gyro.range", "> 0"),
])
def test_config_errors_name_the_key(gyro, key, message):
    with pytest.raises(ConfigError, match=message) as info:
        ImuModel.from_config({"rate": "100 Hz", "gyro": gyro}, source="run.toml")
    assert info.value.key == key
    assert "run.toml" in str(info.value)


def test_config_top_level_errors():
    with pytest.raises(ConfigError, match="imu.rate") as info:
        ImuModel.from_config({"gyro": {"arw": "0.1 deg/sqrt(h)"}})
    assert info.value.key == "imu.rate"
    with pytest.raises(ConfigError) as info:
        ImuModel.from_config({"rate": 100})
    assert info.value.key == "imu.rate"
    with pytest.raises(ConfigError, match="lever_arms") as info:
        ImuModel.from_config({"rate": "100 Hz", "gyro": {"lever_arms": ["1 cm"] * 3}})
    assert info.value.key == "imu.gyro.lever_arms"


def test_from_config_flicker_bias_instability():
    m = ImuModel.from_config({"rate": "100 Hz", "gyro": {
        "bias_instability": ["0.5 deg/h", "1 deg/h", "0 deg/h"],
        "bias_instability_range": ["0.5 s", "2e4 s"]}, "accel": {"bias_instability": "50 ug"}})
    g, a = m.gyro, m.accel
    np.testing.assert_allclose(g.bias_instability, np.array([0.5, 1, 0]) * DEG / 3600, rtol=1e-12)
    assert g.bias_instability_range == (0.5, 2e4) and np.all(g.gm_sigma == 0)
    np.testing.assert_allclose(g.flicker_tau[0], 0.05, rtol=1e-12)
    np.testing.assert_allclose(a.bias_instability, 50e-6 * 9.80665, rtol=1e-12)
    assert a.bias_instability_range == FLICKER_RANGE
    T = np.array([1.0, 100.0, 1e4])
    np.testing.assert_allclose(g.allan_deviation(T), 0.664 * np.tile(g.bias_instability, (3, 1)),
                               rtol=1e-3)
    d = m.describe()
    json.dumps(d, allow_nan=False)
    assert len(d["gyro"]["flicker_tau"]) == len(d["gyro"]["flicker_sigma"]) > 10
    assert d["gyro"]["units"]["flicker_sigma"] == "rad/s"
    assert d["gyro"]["bias_instability_range"] == [0.5, 2e4]


def test_from_config_accepts_an_already_validated_table():
    from strapdown.config import validate
    from strapdown.imu.model_config import IMU_SCHEMA

    table = tomllib.loads(TOML)["imu"]
    checked = validate(table, IMU_SCHEMA, "run.toml", prefix="imu")
    m1 = ImuModel.from_config(table)
    m2 = ImuModel.from_config(checked)
    assert json.dumps(m1.describe()) == json.dumps(m2.describe())
