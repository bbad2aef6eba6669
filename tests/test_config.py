"""Tests of strapdown.config: TOML loading, schema validation, unit parsing.

Expected values of the catalogue units are computed by hand from their
definitions: 1 deg = pi/180 rad, 1 h = 3600 s, g0 = 9.80665 m/s^2,
1 arcsec = pi/(180*3600) rad, 1/sqrt(Hz) = sqrt(s).
"""
import math

import pytest

import strapdown.config as config
from strapdown.config import ConfigError, Spec, validate
from strapdown.config.files import key_lines, load_config
from strapdown.config.schema import REQUIRED
from strapdown.config.units import parse_quantity
from strapdown.errors import InputError

DEG = math.pi / 180.0
G0 = 9.80665


@pytest.mark.parametrize("text, unit, expected", [
    ("1 °/h", "rad/s", DEG / 3600),
    ("1 deg/h", "rad/s", DEG / 3600),
    ("0.01 deg/hr", "rad/s", 0.01 * DEG / 3600),
    ("0.15 °/√h", "rad/s**0.5", 0.15 * DEG / 60),
    ("0.15 deg/sqrt(h)", "rad/s**0.5", 0.15 * DEG / 60),
    ("0.15 deg/h**0.5", "rad/s**0.5", 0.15 * DEG / 60),
    ("0.15 deg/h^0.5", "rad/s**0.5", 0.15 * DEG / 60),
    ("6 deg/h/sqrt(Hz)", "rad/s**0.5", 6 * DEG / 3600),        # = 0.1 deg/sqrt(h)
    ("0.05 mg", "m/s**2", 0.05e-3 * G0),
    ("1 g", "m/s**2", G0),
    ("-2 ug", "m/s**2", -2e-6 * G0),
    ("50 µg/√Hz", "m/s**1.5", 50e-6 * G0),                     # U+00B5 micro sign
    ("50 μg/√Hz", "m/s**1.5", 50e-6 * G0),                     # U+03BC Greek mu
    ("50 ug/sqrt(Hz)", "m/s**1.5", 50e-6 * G0),
    ("100 ppm", "", 1e-4),
    ("0.5 %", "", 5e-3),
    ("3 arcsec", "rad", 3 * DEG / 3600),
    ("2 mrad", "rad", 2e-3),
    ("0.1 m/s/√h", "m/s**1.5", 0.1 / 60),
    ("0.1 m/s/sqrt(h)", "m/s**1.5", 0.1 / 60),
    ("10 ms", "s", 0.01),
    ("100 Hz", "1/s", 100.0),
    ("2 min", "s", 120.0),
    ("36 km/h", "m/s", 10.0),
    ("5 deg/h/g", "rad*s/m", 5 * DEG / 3600 / G0),
    (2.5, "", 2.5),
    ("1e-3", "", 1e-3),
])
def test_catalogue_units(text, unit, expected):
    assert parse_quantity(text, unit, "k", "f.toml") == pytest.approx(expected, rel=1e-13)


def test_mg_is_milligram_where_mass_is_expected():
    assert parse_quantity("1 mg", "kg") == pytest.approx(1e-6, rel=1e-13)
    assert parse_quantity("1 mg", "m/s**2") == pytest.approx(G0 * 1e-3, rel=1e-13)


def test_shared_registry_and_g0():
    assert config.ureg is config.get_ureg()
    assert config.ureg.Quantity(1, "g0").to("m/s**2").magnitude == 9.80665
    from strapdown.config import ureg
    assert ureg is config.ureg


@pytest.mark.parametrize("value, unit, words", [
    ("100 Hz", "rad/s", "expected an angular rate such as 'deg/h'"),
    ("1 deg/h", "1/s", "expected a frequency such as 'Hz'"),
    ("5 m/s", "rad/s", "expected an angular rate such as 'deg/h'"),
    ("5 ppm", "rad", "expected an angle such as 'deg' or 'arcsec'"),
    ("1 deg", "", "expected a dimensionless number"),
    ("0.1 deg/h", "rad/s**0.5", "expected an angle random walk such as 'deg/sqrt(h)'"),
    ("5 kg", "m/s**2", "expected an acceleration such as 'mg'"),
])
def test_wrong_dimension(value, unit, words):
    with pytest.raises(ConfigError) as info:
        parse_quantity(value, unit, "imu.gyro.bias", "cfg.toml")
    msg = str(info.value)
    assert msg.startswith("cfg.toml, key 'imu.gyro.bias':")
    assert "wrong dimension" in msg and words in msg


@pytest.mark.parametrize("value, words", [
    (0.15, "number 0.15 has no unit; expected an angular rate such as '0.15 deg/h'"),
    ("0.15", "number 0.15 has no unit"),
    ("", "empty value"),
    ("deg/h", "does not start with a number"),
    ("1 foo/h", "unknown unit 'foo'"),
    ("1 deg/", "cannot parse"),
    ("1 deg/sqrt(h", "cannot parse"),
    (True, "got a boolean"),
    ([1, 2], "got an array"),
    ("nan deg/h", "not finite"),
])
def test_bad_quantities(value, words):
    with pytest.raises(ConfigError) as info:
        parse_quantity(value, "rad/s", "imu.bias", "cfg.toml")
    assert words in str(info.value) and "key 'imu.bias'" in str(info.value)
    assert isinstance(info.value, InputError)


def test_bare_unit():
    assert parse_quantity(2.0, "rad/s", bare_unit="deg/h") == pytest.approx(2 * DEG / 3600)
    assert parse_quantity("3 deg/s", "rad/s", bare_unit="deg/h") == pytest.approx(3 * DEG)


SCHEMA = {
    "seed": Spec(int, default=0),
    "method": Spec(str, choices=("rk4", "euler", "savage"), default="rk4"),
    "verbose": Spec(bool, default=False),
    "imu": {
        "rate": Spec(unit="1/s", min=0.0),
        "gyro": {
            "arw": Spec(unit="rad/s**0.5", doc="angle random walk"),
            "bias": Spec(unit="rad/s", default="0.5 deg/h"),
        },
        "accel": {
            "bias": Spec(unit="m/s**2", default="0 mg"),
            "scale": Spec(unit="", default=None),
        },
    },
    "lever_arm": Spec(list, unit="m", length=3, default=["0 m", "0 m", "0 m"]),
    "segments": Spec(list, items={"duration": Spec(unit="s", min=0.0),
                                  "turn": Spec(unit="rad/s", default="0 deg/s")}, default=[]),
    "extra": Spec(dict, default={}),
}

GOOD = """\
# scenario
seed = 3
method = "savage"

[imu]
rate = "100 Hz"

[imu.gyro]
arw = "0.15 deg/sqrt(h)"

[imu.accel]
bias = "0.05 mg"
scale = "100 ppm"

[[segments]]
duration = "10 s"

[[segments]]
duration = "2 min"
turn = "3 deg/s"
"""


def write(tmp_path, text, name="cfg.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def test_load_good_config(tmp_path):
    cfg = load_config(write(tmp_path, GOOD), SCHEMA)
    assert cfg["seed"] == 3 and cfg["method"] == "savage" and cfg["verbose"] is False
    assert cfg["imu"]["rate"] == 100.0
    assert cfg["imu"]["gyro"]["arw"] == pytest.approx(0.15 * DEG / 60, rel=1e-13)
    assert cfg["imu"]["gyro"]["bias"] == pytest.approx(0.5 * DEG / 3600, rel=1e-13)  # default
    assert cfg["imu"]["accel"]["bias"] == pytest.approx(0.05e-3 * G0, rel=1e-13)
    assert cfg["imu"]["accel"]["scale"] == pytest.approx(1e-4, rel=1e-13)
    assert cfg["lever_arm"] == (0.0, 0.0, 0.0)
    assert cfg["segments"] == [{"duration": 10.0, "turn": 0.0},
                               {"duration": 120.0, "turn": pytest.approx(3 * DEG)}]
    assert cfg["extra"] == {}


def test_defaults_fill_missing_tables():
    schema = {"a": {"b": Spec(float, default=1.5), "c": {"d": Spec(unit="s", default="1 ms")}}}
    assert validate({}, schema, "x") == {"a": {"b": 1.5, "c": {"d": 0.001}}}


def error(tmp_path, text, schema=SCHEMA):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path, schema)
    return str(info.value), info.value, path


def test_unknown_key_suggests_closest(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('arw = "0.15', 'arv = "0.15'))
    assert msg.startswith(f"{path}, line 9, key 'imu.gyro.arv':")
    assert "unknown key 'arv' in table 'imu.gyro'; did you mean 'arw'?" in msg
    assert err.key == "imu.gyro.arv" and err.row == 9


def test_unknown_top_level_key(tmp_path):
    msg, err, path = error(tmp_path, "sead = 1\n" + GOOD)
    assert f"{path}, line 1, key 'sead'" in msg and "did you mean 'seed'?" in msg


def test_missing_required_key(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('arw = "0.15 deg/sqrt(h)"\n', ""))
    assert f"{path}, line 8, key 'imu.gyro.arw'" in msg        # the [imu.gyro] header line
    assert "missing required key 'imu.gyro.arw'" in msg and "angle random walk" in msg


def test_missing_required_table(tmp_path):
    msg, err, path = error(tmp_path, "seed = 1\n")
    assert "missing required key 'imu.rate'" in msg


def test_wrong_type(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace("seed = 3", 'seed = "3"'))
    assert f"{path}, line 2, key 'seed'" in msg and "expected an integer, got a string" in msg
    msg, *_ = error(tmp_path, GOOD.replace("seed = 3", "seed = true"))
    assert "expected an integer, got a boolean" in msg
    msg, *_ = error(tmp_path, GOOD.replace("seed = 3", "verbose = 1"))
    assert "key 'verbose'" in msg and "expected true or false" in msg
    msg, *_ = error(tmp_path, GOOD.replace('[imu.gyro]\narw = "0.15 deg/sqrt(h)"',
                                            'gyro = 5'))
    assert "key 'imu.gyro'" in msg and "expected a table" in msg


def test_number_without_unit(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('rate = "100 Hz"', "rate = 100"))
    assert f"{path}, line 6, key 'imu.rate'" in msg
    assert "number 100 has no unit; expected a frequency such as '100 Hz'" in msg


def test_wrong_dimension_in_file(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('bias = "0.05 mg"', 'bias = "0.05 deg/h"'))
    assert f"{path}, line 12, key 'imu.accel.bias'" in msg
    assert "expected an acceleration such as 'mg' or 'm/s^2'" in msg


def test_rate_given_in_hz_is_wrong_dimension(tmp_path):
    text = GOOD.replace('arw = "0.15 deg/sqrt(h)"', 'arw = "0.15 deg/sqrt(h)"\nbias = "1 Hz"')
    msg, err, path = error(tmp_path, text)
    assert "key 'imu.gyro.bias'" in msg and "expected an angular rate such as 'deg/h'" in msg


def test_invalid_choice(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('"savage"', '"rk5"'))
    assert f"{path}, line 3, key 'method'" in msg
    assert "invalid choice 'rk5'; expected one of: 'rk4', 'euler', 'savage'" in msg
    assert "did you mean 'rk4'?" in msg


def test_array_of_tables_key_path(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace('"2 min"', '"2 m"'))
    assert f"{path}, line 19, key 'segments[1].duration'" in msg
    assert "expected a time such as 's' or 'ms'" in msg
    msg, *_ = error(tmp_path, GOOD.replace('"2 min"', '"-2 min"'))
    assert "key 'segments[1].duration'" in msg and "below the minimum 0.0 s" in msg


def test_vector_quantity(tmp_path):
    cfg = load_config(write(tmp_path, 'lever_arm = ["1 m", "20 cm", "-3 mm"]\n' + GOOD), SCHEMA)
    assert cfg["lever_arm"] == pytest.approx((1.0, 0.2, -0.003))
    msg, *_ = error(tmp_path, 'lever_arm = ["1 m", "2 m"]\n' + GOOD)
    assert "key 'lever_arm'" in msg and "expected an array of 3 elements, got 2" in msg
    msg, *_ = error(tmp_path, 'lever_arm = ["1 m", "2 s", "0 m"]\n' + GOOD)
    assert "key 'lever_arm[1]'" in msg and "expected a length" in msg


def test_toml_syntax_error_has_line(tmp_path):
    msg, err, path = error(tmp_path, GOOD.replace("seed = 3", "seed = = 3"))
    assert msg.startswith(f"{path}, line 2:") and "invalid TOML" in msg


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="configuration file not found"):
        load_config(tmp_path / "none.toml", SCHEMA)


def test_validate_without_file_names_source():
    with pytest.raises(ConfigError) as info:
        validate({"imu": {"rate": "1 s"}}, SCHEMA, source="--set")
    assert str(info.value).startswith("--set, key 'imu.rate':")


def test_required_marker_and_spec():
    assert Spec(float).required and Spec(float).default is REQUIRED
    assert not Spec(float, default=None).required
    assert "angular rate" in Spec(unit="rad/s").expected()


def test_key_lines():
    lines = key_lines(GOOD)
    assert lines["seed"] == 2 and lines["imu.gyro.arw"] == 9
    assert lines["segments[1].turn"] == 20


def test_toml_value_reads_back_with_tomllib():
    """What :func:`strapdown.config.files.toml_value` writes, the standard TOML parser reads
    back as the same value (floats exactly, numpy scalars, quotes, nested tables)."""
    import math
    import tomllib

    import numpy as np

    from strapdown.config.files import toml_key, toml_value
    doc = {"a": 0.1 + 0.2, "b": np.float64(1e-300), "c": np.int64(7), "d": True,
           "e": 'say "hi" \\ there', "f": [1.5, -2.0, [3, 4]], "g h": {"x": 1, "y": "z"},
           "i": float("inf")}
    text = "\n".join(f"{toml_key(k)} = {toml_value(v)}" for k, v in doc.items())
    back = tomllib.loads(text)
    assert back["a"] == 0.1 + 0.2 and back["b"] == 1e-300 and back["c"] == 7
    assert back["d"] is True and back["e"] == doc["e"] and back["f"] == [1.5, -2.0, [3, 4]]
    assert back["g h"] == {"x": 1, "y": "z"} and math.isinf(back["i"])
    with pytest.raises(ValueError, match="finite"):
        toml_value([1.0, float("nan")], finite=True)
