"""Ranges of the ``--init`` option (strapdown.io.trajectory_csv.parse_init / _partial)."""
import math

import pytest

from strapdown.errors import InputError
from strapdown.io.trajectory_csv import parse_init, parse_init_partial

OK = [45.0, 7.0, 300.0, 1.0, 2.0, 0.0, 0.0, 0.0, 30.0]


def line(**kw):
    keys = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"]
    return ",".join(str(kw.get(k, v)) for k, v in zip(keys, OK))


@pytest.mark.parametrize("field,value,text", [
    ("VN", "3e8", "--init field 4 (VN): 3e8 m/s is outside [-2000, 2000] m/s"),
    ("lon", "1000", "--init field 2 (lon): 1000 deg is outside [-180, 360) deg"),
    ("lon", "360", "--init field 2 (lon): 360 deg is outside [-180, 360) deg"),
    ("alt", "3e6", "--init field 3 (alt): 3e6 m is outside [-1000, 100000] m"),
    ("alt", "-1500", "--init field 3 (alt): -1500 m is outside [-1000, 100000] m"),
    ("roll", "200", "--init field 7 (roll): 200 deg is outside [-180, 180] deg"),
    ("heading", "400", "--init field 9 (heading): 400 deg is outside [-180, 360] deg")])
def test_out_of_range_fields(field, value, text):
    with pytest.raises(InputError) as e:
        parse_init(line(**{field: value}))
    assert str(e.value).startswith(text)
    # the same field alone in a partial --init (the others unknown)
    k = ["lat", "lon", "alt", "VN", "VE", "VD", "roll", "pitch", "heading"].index(field)
    partial = ",".join(value if i == k else "" for i in range(9))
    with pytest.raises(InputError) as e:
        parse_init_partial(partial)
    assert str(e.value).startswith(text)


def test_speed_bound_is_on_the_vector():
    # 1500 m/s north and east: each component is allowed, the speed 1500 sqrt 2 is not
    with pytest.raises(InputError) as e:
        parse_init(line(VN=1500, VE=1500))
    assert f"speed {1500 * math.sqrt(2):.6g} m/s is outside [0, 2000] m/s" in str(e.value)
    assert parse_init(line(VN=1200, VE=1600))["VN"] == 1200.0      # |v| = 2000 exactly


def test_longitude_0_360_is_normalised():
    assert parse_init(line(lon=283.5))["lon"] == pytest.approx(283.5 - 360.0, abs=0)
    assert parse_init(line(lon=-180))["lon"] == -180.0
    assert parse_init(line(lon=179.5))["lon"] == 179.5
    got = parse_init(line(lat=90, alt=-1000, pitch=-90, roll=-180, heading=360))
    assert (got["lat"], got["alt"], got["pitch"], got["heading"]) == (90, -1000, -90, 360)
