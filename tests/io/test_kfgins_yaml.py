"""KF-GINS YAML configuration -> our navigate settings: hand-converted numbers, the TOML
loads, unmapped keys reported, one-line errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.kfgins_yaml import translate_kfgins_yaml
from strapdown.workflows.navigate_config import integration_config, load_navigate_config

D2R = math.pi / 180.0

YAML = """\
# KF-GINS configuration file
imupath: "./dataset/Leador-A15.txt"
gnsspath: "./dataset/GNSS-RTK.txt"
outputpath: "./dataset"
imudatalen: 7
imudatarate: 200
starttime: 456300
endtime: -1
initpos: [ 30.4447873701, 114.4718632047, 20.899 ]
initvel: [ 0.0, 0.0, 0.0 ]
initatt: [ 0.85421502, -2.03480295, 185.70235133 ]
initgyrbias: [ 0, 0, 0 ]    # [deg/h]
initaccbias: [ 0, 0, 0 ]    # [mGal]
initgyrscale: [ 0, 0, 0 ]   # [ppm]
initaccscale: [ 0, 0, 0 ]   # [ppm]
initposstd: [ 0.005, 0.004, 0.008 ]
initvelstd: [ 0.003, 0.004, 0.004 ]
initattstd: [ 0.003, 0.003, 0.023 ]
imunoise:
  arw: [0.003, 0.003, 0.003]          # [deg/sqrt(hr)]
  vrw: [0.03, 0.03, 0.03]          # [m/s/sqrt(hr)]
  gbstd: [0.027, 0.027, 0.027]        # [deg/hr]
  abstd: [15.0, 15.0, 15.0]     # [mGal]
  gsstd: [300.0, 300.0, 300.0]  # [ppm]
  asstd: [300.0, 300.0, 300.0]  # [ppm]
  corrtime: 4.0                    # [hr]
antlever:  [ 0.136, -0.301, -0.184 ]
"""


def _translate(tmp_path, text=YAML):
    path = tmp_path / "kf-gins.yaml"
    path.write_text(text)
    return translate_kfgins_yaml(path)


def _load(tmp_path, toml_text):
    path = tmp_path / "navigate.toml"
    path.write_text(toml_text)
    return load_navigate_config(path)[1]


def test_yaml_translation_against_hand_numbers(tmp_path):
    out = _translate(tmp_path)
    assert out["imu"] == "./dataset/Leador-A15.txt" and out["gnss"] == "./dataset/GNSS-RTK.txt"
    assert out["start"] == 456300.0 and out["end"] is None
    assert out["init"] == ("30.4447873701,114.4718632047,20.899,0,0,0,0.85421502,"
                           "-2.03480295,185.70235133")
    assert set(out["unmapped"]) == {"outputpath", "imudatarate", "imunoise.gsstd",
                                    "imunoise.asstd"}
    assert "imunoise.arw" in out["toml"] and "antlever" in out["toml"]
    integ = _load(tmp_path, out["toml"])
    hand = {
        "arw": 0.003 * math.pi / 180 / 60,               # rad/sqrt(s)
        "vrw": 0.03 / 60,                                # m/s/sqrt(s)
        "gyro_bias_instability": 0.027 * math.pi / 180 / 3600,
        "accel_bias_instability": 15.0e-5,               # m/s^2
        "sigma_gyro_bias": 0.027 * math.pi / 180 / 3600,
        "sigma_accel_bias": 15.0e-5,
        "sigma_gyro_scale": 300e-6,
        "sigma_accel_scale": 300e-6,
        "bias_tau": 4.0 * 3600,
    }
    for key, value in hand.items():
        assert integ[key] == pytest.approx(value, rel=1e-12), key
    assert integ["bias_model"] == "gauss_markov" and integ["states"] == 21
    np.testing.assert_allclose(integ["sigma_pos"], [0.005, 0.004, 0.008], rtol=1e-12)
    np.testing.assert_allclose(integ["sigma_vel"], [0.003, 0.004, 0.004], rtol=1e-12)
    np.testing.assert_allclose(integ["sigma_att"], np.array([0.003, 0.003, 0.023]) * D2R,
                               rtol=1e-12)
    np.testing.assert_allclose(integ["lever_arm"], [0.136, -0.301, -0.184], rtol=1e-12)
    assert integ["estimate_lever_arm"] is False
    cfg = integration_config(integ, {})
    assert cfg.states == 21 and cfg.bias_model == "gauss_markov"
    assert cfg.bias_tau == pytest.approx(14400.0)


def test_yaml_per_axis_nonzero_init_and_unknown_keys(tmp_path):
    text = (YAML.replace("arw: [0.003, 0.003, 0.003]", "arw: [0.003, 0.004, 0.002]")
            .replace("initgyrbias: [ 0, 0, 0 ]", "initgyrbias: [ 10, 0, 0 ]")
            .replace("imudatalen: 7", "imudatalen: 8")
            + "initbgstd: [ 1, 1, 1 ]\nodolever: [1, 0, 0]\n")
    out = _translate(tmp_path, text)
    assert any("imunoise.arw" in n and "0.004" in n for n in out["notes"])
    assert {"initgyrbias", "odolever", "imudatalen"} <= set(out["unmapped"])
    integ = _load(tmp_path, out["toml"])
    assert integ["arw"] == pytest.approx(0.004 * math.pi / 180 / 60, rel=1e-12)
    assert integ["sigma_gyro_bias"] == pytest.approx(1.0 * math.pi / 180 / 3600, rel=1e-12)
    assert "not translated: odolever" in out["toml"]


def test_yaml_errors(tmp_path):
    with pytest.raises(InputError) as exc:
        _translate(tmp_path, YAML.replace("initvel: [ 0.0, 0.0, 0.0 ]", "initvel: [ 0.0, 0.0"))
    assert "line" in str(exc.value) and "\n" not in str(exc.value)
    with pytest.raises(InputError, match=r"line 10, column 'initvel': expected a list of 3"):
        _translate(tmp_path, YAML.replace("initvel: [ 0.0, 0.0, 0.0 ]", "initvel: [0, 0]"))
    with pytest.raises(InputError, match=r"column 'imunoise.corrtime'"):
        _translate(tmp_path, YAML.replace("corrtime: 4.0", "corrtime: four"))
    with pytest.raises(InputError, match="expected a YAML mapping"):
        _translate(tmp_path, "- a\n- b\n")
