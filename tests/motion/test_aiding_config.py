"""Tests of strapdown.motion.aiding_config: the aiding tables' units, defaults and
errors naming the key (and the line, from a file)."""
import math

import pytest

from strapdown.config import ConfigError
from strapdown.config.files import load_config
from strapdown.motion.aiding_config import (AIDING_SCHEMA, SENSORS, aiding_defaults,
                                            check_aiding, validate_aiding)
EXAMPLE_TOML = """
[gnss]
rate = "1 Hz"
sigma_horizontal = "2 m"
sigma_vertical = "4 m"
sigma_velocity = "0.05 m/s"
lever_arm = ["0.5 m", "0 m", "-1 m"]
latency = "50 ms"
outages = [["100 s", "160 s"]]
outliers = {probability = 0.01, magnitude = "30 m"}
gauss_markov = {sigma_horizontal = "1 m", sigma_vertical = "2 m", tau = "5 min"}
jumps = [{t = "400 s", offset = ["5 m", "0 m", "0 m"]}]

[radar]
rate = "0.2 Hz"
station = {lat = "45.01 deg", lon = "10 deg", alt = "120 m"}
sigma_bearing = "6 arcmin"

[baro]
rate = "10 Hz"
bias = "3 m"
gauss_markov = {sigma = "1 m", tau = "600 s"}

[odometer]
rate = "10 Hz"
scale_factor = "0.5 %"
"""


def test_example_configuration_converts_units(tmp_path):
    path = tmp_path / "aiding.toml"
    path.write_text(EXAMPLE_TOML)
    cfg = load_config(path, AIDING_SCHEMA)
    assert check_aiding(cfg) == ["gnss", "radar", "baro", "odometer"]
    g = cfg["gnss"]
    assert g["rate"] == 1.0 and g["latency"] == pytest.approx(0.05)
    assert g["lever_arm"] == (0.5, 0.0, -1.0)
    assert g["outages"] == [(100.0, 160.0)]
    assert g["outliers"]["magnitude"] == 30.0 and g["outliers"]["probability"] == 0.01
    assert g["gauss_markov"]["tau"] == pytest.approx(300.0)
    assert g["jumps"][0]["offset"] == (5.0, 0.0, 0.0)
    assert cfg["radar"]["station"]["lat"] == pytest.approx(math.radians(45.01))
    assert cfg["radar"]["sigma_bearing"] == pytest.approx(math.radians(0.1))
    assert cfg["odometer"]["scale_factor"] == pytest.approx(0.005)
    assert validate_aiding({}) == {s: aiding_defaults(s) for s in SENSORS}
    assert check_aiding(validate_aiding({})) == []


@pytest.mark.parametrize("table, key, match", [
    ({"gnss": {"rate": "1 Hz", "sigma_horizntal": "2 m"}}, "gnss.sigma_horizntal",
     "did you mean 'sigma_horizontal'"),
    ({"gnss": {"rate": "1 Hz", "sigma_horizontal": 2}}, "gnss.sigma_horizontal", "no unit"),
    ({"gnss": {"rate": "1 Hz", "latency": "5 m"}}, "gnss.latency", "wrong dimension"),
    ({"gnss": {"rate": "1 s"}}, "gnss.rate", "wrong dimension"),
    ({"gnss": {"rate": "1 Hz", "outliers": {"magnitude": "30 m/s"}}},
     "gnss.outliers.magnitude", "wrong dimension"),
    ({"gnss": {"rate": "1 Hz", "lever_arm": ["1 m", "0 m"]}}, "gnss.lever_arm", "3 elements"),
    ({"gnss": {"rate": "1 Hz", "outages": [["100 s", "50 s"]]}}, "gnss.outages[0]",
     "ends before"),
    ({"gnss": {"rate": "1 Hz", "outages": [["100 s", 50]]}}, "gnss.outages[0][1]", "no unit"),
    ({"gnss": {"sigma_horizontal": "3 m"}}, "gnss.rate", "no rate"),
    ({"baro": {}}, "baro.rate", "no rate"),
    ({"gnss": {"rate": "0 Hz"}}, "gnss.rate", "> 0"),
    ({"gnss": {"rate": "1 Hz", "time_tag": "arrival"}}, "gnss.time_tag", "invalid choice"),
    ({"radar": {"rate": "1 Hz"}}, "radar.station.lat", "station"),
    ({"baro": {"rate": "1 Hz", "gauss_markov": {"sigma": "1 m", "tau": "0 s"}}},
     "baro.gauss_markov.tau", "> 0"),
    ({"odometer": {"rate": "1 Hz", "scale_factor": "1 m"}}, "odometer.scale_factor",
     "wrong dimension"),
    ({"lidar": {"rate": "1 Hz"}}, "lidar", "unknown key"),
])
def test_config_errors_name_the_key(table, key, match):
    with pytest.raises(ConfigError, match=match) as info:
        validate_aiding(table, "sim.toml")
    assert info.value.key == key
    assert f"key '{key}'" in str(info.value) and str(info.value).startswith("sim.toml")


def test_config_error_from_file_names_the_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('[gnss]\nrate = "1 Hz"\n\nlatency = "50 m"\n')
    with pytest.raises(ConfigError) as info:
        load_config(path, AIDING_SCHEMA)
    assert "line 4" in str(info.value) and "gnss.latency" in str(info.value)
