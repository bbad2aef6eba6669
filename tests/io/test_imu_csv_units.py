"""Unit and kind plausibility of IMU CSV files (strapdown.io.plausibility.units_problem).

Truth: a static record in closed form -- specific force (0, 0, -g) [m/s²], Earth rate
only -- written as rates or increments (dv = f dt), and the same numbers under the
wrong headers or scaled by a unit factor.
"""
import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.imu_csv import read_imu

G = 9.80665


def static_file(tmp_path, kind="rates", rate=100.0, n=300, scale=1.0, headers=None,
                per_sample=False):
    """A static record; ``per_sample``: write rates values (f, w) under increment headers."""
    dt = 1.0 / rate
    t = np.arange(n) * dt
    w = np.array([7.29e-5 * 0.7, 0.0, -7.29e-5 * 0.7])
    f = np.array([0.01, -0.02, -G])
    if kind == "increments" and not per_sample:
        w, f = w * dt, f * dt
    names = headers or (["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
                        if kind == "rates" else
                        ["dtheta_x", "dtheta_y", "dtheta_z", "dv_x", "dv_y", "dv_z"])
    lines = ["t," + ",".join(names)]
    row = ",".join(repr(float(v)) for v in np.concatenate([w, f * scale]))
    lines += [f"{float(tk)!r},{row}" for tk in t]
    p = tmp_path / "imu.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


def message(path):
    with pytest.raises(InputError) as e:
        read_imu(path)
    return str(e.value)


def test_rates_with_forces_1000x_too_large(tmp_path):
    for rate in (1.0, 10.0, 100.0, 400.0):          # the right units pass at any rate
        assert read_imu(static_file(tmp_path, "rates", rate)).kind == "rates"
    p = static_file(tmp_path, "rates", scale=1000.0)
    msg = message(p)
    assert msg.startswith(f"{p}, column 'accel_x':")
    assert "median |f| = 9807 m/s²" in msg and "looks like mm/s²" in msg
    assert "--accel-unit '0.001 m/s^2'" in msg


@pytest.mark.parametrize("scale,unit", [(1000.0 / G, "mg or gal"), (1 / 0.3048, "ft/s²")])
def test_rates_in_other_units_are_named(tmp_path, scale, unit):
    assert f"looks like {unit}" in message(static_file(tmp_path, "rates", scale=scale))


@pytest.mark.parametrize("rate", [10.0, 100.0])
def test_rates_under_increment_headers(tmp_path, rate):
    for r in (1.0, rate, 400.0):                    # true increments pass at any rate
        assert read_imu(static_file(tmp_path, "increments", r)).kind == "increments"
    p = static_file(tmp_path, "increments", rate, per_sample=True)
    msg = message(p)
    assert msg.startswith(f"{p}, column 'dv_x':")
    # |dv| / dt = g * rate: 10 g at 10 Hz, 100 g at 100 Hz
    assert f"= {rate:.3g} g over lines 2-301" in msg
    assert "name the columns accel_x, accel_y, accel_z and gyro_x, gyro_y, gyro_z" in msg


def test_increments_under_rate_headers(tmp_path):
    p = static_file(tmp_path, "increments", 100.0,
                    headers=["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"])
    msg = message(p)
    assert msg.startswith(f"{p}, column 'accel_x':") and "name the columns dv_x" in msg


def test_increments_in_mm_per_s(tmp_path):
    msg = message(static_file(tmp_path, "increments", 100.0, scale=1000.0))
    assert "column 'dv_x'" in msg and "looks like mm/s" in msg


def test_one_sample_above_200_g_in_a_rates_file(tmp_path):
    p = static_file(tmp_path, "rates")
    lines = p.read_text().splitlines()
    cells = lines[11].split(",")
    cells[5] = "-2500.0"
    lines[11] = ",".join(cells)
    p.write_text("\n".join(lines) + "\n")
    msg = message(p)
    assert msg.startswith(f"{p}, line 12, column 'accel_y':") and "-2500.0 m/s²" in msg
