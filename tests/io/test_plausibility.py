"""Tests of strapdown.io.plausibility: whole-input checks (GNSS frame, --init against the
fixes, IMU units for any format), of the output-is-an-input check of strapdown.io.atomic,
and of their use in the workflows.

Truth: closed-form tracks (constant velocity on a sphere of the mean Earth radius), white
noise of known σ, exact distances on that sphere; real fixes of ../shared/data shifted
near lat 0.7°, lon 1.5° (skipped where the data are absent).
"""
import math
import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError, OptionError
from strapdown.io.gnss_csv import write_gnss
from strapdown.io.imu_csv import ImuData, write_imu
from strapdown.io.atomic import check_output_not_input
from strapdown.io.plausibility import (check_gnss_frame, check_imu, check_init_against_gnss,
                                       robust_scatter)

R = 6371008.8
DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"


def track(lat0=45.0, lon0=7.0, n=200, vn=10.0, ve=5.0, sigma=1.0, velocity=True,
          declared=None, seed=3):
    """Constant-velocity fixes at 1 Hz with white position noise ``sigma`` [m]."""
    rng = np.random.default_rng(seed)
    t = np.arange(n, dtype=float) + 100.0
    north = vn * (t - t[0]) + sigma * rng.standard_normal(n)
    east = ve * (t - t[0]) + sigma * rng.standard_normal(n)
    lat = lat0 + np.degrees(north / R)
    lon = lon0 + np.degrees(east / (R * math.cos(math.radians(lat0))))
    d = {"lat": lat, "lon": lon, "alt": 200.0 + sigma * rng.standard_normal(n)}
    s = sigma if declared is None else declared
    d.update(sigma_n=np.full(n, s), sigma_e=np.full(n, s), sigma_d=np.full(n, s))
    if velocity:
        d.update(VN=np.full(n, vn), VE=np.full(n, ve), VD=np.zeros(n))
    return pd.DataFrame(d, index=pd.Index(t, name="t"))


# ------------------------------------------------------------------------------ GNSS frame
def test_clean_fixes_pass_without_warning():
    assert check_gnss_frame(track(), "g.csv") == []


def test_radians_are_refused_when_the_velocities_settle_it():
    g = track()
    g["lat"], g["lon"] = np.radians(g["lat"]), np.radians(g["lon"])
    with pytest.raises(InputError) as e:
        check_gnss_frame(g, "g.csv")
    msg = str(e.value)
    assert msg.startswith("g.csv, column 'lat':") and "radians" in msg and "180/pi" in msg
    # closed form of the fit scale: read as degrees, north shrinks by a = pi/180 and east
    # by b = pi/180 / cos(45 deg) (the cosine of 0.785 deg instead of 45 deg), so
    # s = (vn^2 a + ve^2 b) / (vn^2 + ve^2)
    a = math.pi / 180
    b = a / math.cos(math.radians(45.0))
    scale = float(msg.split("fixes move ")[1].split(" x")[0])
    assert scale == pytest.approx((100 * a + 25 * b) / 125, rel=0.01)


def test_degrees_near_lat_0_lon_1_are_not_refused():
    # the same track in degrees inside |lat| <= pi/2, |lon| <= pi (Gulf of Guinea)
    assert check_gnss_frame(track(lat0=0.7, lon0=1.5), "g.csv") == []
    assert check_gnss_frame(track(lat0=0.7, lon0=1.5, velocity=False), "g.csv") == []


def test_radians_without_velocity_give_a_warning_only():
    g = track(velocity=False, sigma=2.0)
    g["lat"], g["lon"] = np.radians(g["lat"]), np.radians(g["lon"])
    got = check_gnss_frame(g, "g.csv")
    assert len(got) == 1 and "may be radians" in got[0] and "g.csv" in got[0]


@pytest.mark.skipif(not (DATA / "kingston-2008").is_dir(), reason="../shared/data absent")
def test_real_fixes_near_lat_0_are_accepted_and_in_radians_refused():
    from strapdown.io.load import load_gnss
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        g = load_gnss(DATA / "kingston-2008" / "rover" / "Mat" / "BESTGPSPOS.mat")
    g = g[~g["stale"].to_numpy()].drop(columns="stale")
    assert check_gnss_frame(g, "k") == []
    near = g.copy()
    near["lat"] += 0.7 - near["lat"].iloc[0]
    near["lon"] += 1.5 - near["lon"].iloc[0]
    assert check_gnss_frame(near, "k") == []
    rad = g.copy()
    rad["lat"], rad["lon"] = np.radians(rad["lat"]), np.radians(rad["lon"])
    with pytest.raises(InputError, match="radians"):
        check_gnss_frame(rad, "k")


def test_velocity_columns_inconsistent_with_positions():
    g = track()
    g[["VN", "VE"]] /= 10.0                 # positions move 10 x their velocities
    with pytest.raises(InputError, match=r"column 'VN'") as e:
        check_gnss_frame(g, "g.csv")
    # WGS-84 radii here against the sphere of the track: 10 within 0.5 %
    assert float(str(e.value).split("fixes move ")[1].split(" x")[0]) == pytest.approx(
        10.0, rel=5e-3)


@pytest.mark.parametrize("col,value,text", [("alt", 5.0e5, "outside [-1000, 100000] m"),
                                            ("alt", -3000.0, "outside [-1000, 100000] m"),
                                            ("lat", 95.0, "outside [-90, 90] deg"),
                                            ("lon", 400.0, "outside [-180, 360] deg")])
def test_impossible_values(col, value, text):
    g = track()
    g.iloc[7, g.columns.get_loc(col)] = value
    with pytest.raises(InputError) as e:
        check_gnss_frame(g, "g.csv")
    assert str(e.value).startswith(f"g.csv, column '{col}':") and text in str(e.value)
    assert "t = 107 s" in str(e.value)


def test_sigma_far_below_the_scatter_is_a_warning():
    got = check_gnss_frame(track(sigma=2.0, declared=0.01), "g.csv")
    assert len(got) == 3 and all("below the fixes' own scatter" in w for w in got)
    assert "column 'sigma_n'" in got[0]


def test_robust_scatter_of_white_noise_on_a_quadratic():
    rng = np.random.default_rng(5)
    t = np.arange(2000.0)
    x = 0.3 * t ** 2 - 4.0 * t + 2.5 * rng.standard_normal(t.size)
    x[::97] += 500.0                                 # outliers: ignored by the MAD
    assert robust_scatter(x, t) == pytest.approx(2.5, rel=0.06)
    assert math.isnan(robust_scatter(x[:8], t[:8]))


# ------------------------------------------------------------------------------ --init
def test_init_far_from_the_first_fix():
    g = track()
    lat1, lon1 = float(g["lat"].iloc[0]), float(g["lon"].iloc[0])
    init = {"lat": lat1 - math.degrees(1100e3 / R), "lon": lon1, "VN": 0.0, "VE": 0.0,
            "VD": 0.0}
    with pytest.raises(InputError) as e:
        check_init_against_gnss(init, g, "g.csv")
    msg = str(e.value)
    assert msg.startswith("g.csv, column 'lat': --init position") and "1100.0 km" in msg
    # 3 km off: accepted, distance on the sphere exact
    init["lat"] = lat1 - math.degrees(3000.0 / R)
    assert check_init_against_gnss(init, g, "g.csv") == pytest.approx(3000.0, rel=1e-9)
    # 20 km off, 1000 s before the first fix at rest: 5 km + 50 m/s x 1000 s allowed
    seq = [lat1 - math.degrees(20e3 / R), lon1, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    assert check_init_against_gnss(seq, g, "g.csv", t0=float(g.index[0]) - 1000.0) > 19e3
    with pytest.raises(InputError, match="20.0 km"):
        check_init_against_gnss(seq, g, "g.csv")


def test_init_against_radian_fixes_says_so():
    g = track()
    init = {"lat": float(g["lat"].iloc[0]), "lon": float(g["lon"].iloc[0])}
    g["lat"], g["lon"] = np.radians(g["lat"]), np.radians(g["lon"])
    with pytest.raises(InputError, match="read as radians the fix is 0.0 km away"):
        check_init_against_gnss(init, g, "g.csv", init_source="--init")


# ------------------------------------------------------------------------------ outputs
def test_output_equal_to_an_input(tmp_path):
    src = tmp_path / "imu.csv"
    src.write_text("x\n")
    for same in (src, tmp_path / "." / "imu.csv", str(src)):
        with pytest.raises(OptionError) as e:
            check_output_not_input(same, [None, src])
        assert str(e.value).startswith("option '--out':") and "never overwritten" in str(
            e.value)
    os.link(src, tmp_path / "hard.csv")
    os.symlink(src, tmp_path / "soft.csv")
    for other in ("hard.csv", "soft.csv"):
        with pytest.raises(OptionError):
            check_output_not_input(tmp_path / other, [src])
    check_output_not_input(tmp_path / "new.csv", [src])
    check_output_not_input(None, [src])


def test_workflows_refuse_to_overwrite_their_input(tmp_path):
    from strapdown.workflows.calibrate import run_apply
    from strapdown.workflows.convert import run_convert
    t = np.arange(50) * 0.01
    imu = ImuData(t=t, kind="rates", gyro=np.zeros((50, 3)),
                  accel=np.tile([0.0, 0.0, -9.81], (50, 1)))
    p = tmp_path / "imu.csv"
    write_imu(imu, p)
    before = p.read_bytes()
    with pytest.raises(OptionError, match="option '--out'"):
        run_apply(p, tmp_path / "cal.toml", p)
    with pytest.raises(OptionError, match="option 'OUT'"):
        run_convert(p, tmp_path / "." / "imu.csv")
    assert p.read_bytes() == before


# ------------------------------------------------------------------------------ IMU
def test_check_imu_any_format():
    n = 200
    t = np.arange(n) * 0.1
    f = np.tile([0.0, 0.0, -9.80665], (n, 1))
    ok = ImuData(t=t, kind="rates", gyro=np.zeros((n, 3)), accel=f, source="k.mat")
    check_imu(ok)
    with pytest.raises(InputError) as e:
        check_imu(ImuData(t=t, kind="rates", gyro=np.zeros((n, 3)), accel=1000 * f,
                          source="k.mat"))
    assert str(e.value).startswith("k.mat, column 'accel_x':") and "mm/s²" in str(e.value)
    # rates stored as increments: |dv| = g per 0.1 s sample is 10 g
    with pytest.raises(InputError, match="column 'dv_x'.*accel_x, accel_y, accel_z"):
        check_imu(ImuData(t=t, kind="increments", gyro=np.zeros((n, 3)), accel=f,
                          source="k.mat"))
    check_imu(ImuData(t=t, kind="increments", gyro=np.zeros((n, 3)), accel=f * 0.1))


def test_prepare_gnss_refuses_radians_and_reports_checks(tmp_path):
    from strapdown.workflows.navigate_gnss import prepare_gnss
    TABLE = {"gnss_sigma_velocity": 0.1}
    g = track()
    g["lat"], g["lon"] = np.radians(g["lat"]), np.radians(g["lon"])
    write_gnss(g, tmp_path / "rad.csv")
    with pytest.raises(InputError, match="rad.csv, column 'lat': lat/lon look like radians"):
        prepare_gnss(tmp_path / "rad.csv", 0.0, 1e4, TABLE)
    write_gnss(track(sigma=2.0, declared=0.01), tmp_path / "opt.csv")
    _, info = prepare_gnss(tmp_path / "opt.csv", 0.0, 1e4, TABLE)
    assert len(info["checks"]) == 3 and "sigma_n" in info["checks"][0]
    write_gnss(track(), tmp_path / "ok.csv")
    assert prepare_gnss(tmp_path / "ok.csv", 0.0, 1e4, TABLE)[1]["checks"] == []
