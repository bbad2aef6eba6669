"""Tests of strapdown.motion.aiding: simulated GNSS, radar, baro and odometer measurements
(the configuration tables are tested in test_aiding_config.py).

Truth comes from the closed-form motions; errors are measured with independent
geometry (ECEF differences rotated to NED), never with the simulator's own helpers.
"""
import math

import numpy as np
import pandas as pd
import pytest

from strapdown import earth
from strapdown.config import ConfigError
from strapdown.errors import InputError
from strapdown.motion import aiding
from strapdown.motion.aiding_config import SENSORS, validate_aiding
from strapdown.motion.analytic import ConstantTurn, Stationary

LAT, LON, ALT = 45.0, 10.0, 100.0


def ned_error(fix: pd.DataFrame, lat_deg, lon_deg, alt):
    """NED displacement of the fixes from the reference points (exact ECEF difference)."""
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    d_e = earth.lla_to_ecef(np.radians(fix["lat"].to_numpy()), np.radians(fix["lon"].to_numpy()),
                            fix["alt"].to_numpy()) - earth.lla_to_ecef(lat, lon, alt)
    return np.einsum("...ji,...j->...i", earth.mat_en(lat, lon), d_e)


def stationary_truth(duration):
    return Stationary.from_deg(LAT, LON, ALT, 1.0, -2.0, 30.0).trajectory([0.0, duration])


def quiet(**extra):
    """GNSS parameters without noise (SI)."""
    p = {"rate": 1.0, "sigma_horizontal": 0.0, "sigma_vertical": 0.0, "sigma_velocity": 0.0,
         "report_sigma": False}
    p.update(extra)
    return p


# ----------------------------------------------------------------------------- GNSS noise
def test_gnss_white_noise_sigma_matches_configuration():
    cfg = validate_aiding({"gnss": {
        "rate": "1 Hz", "sigma_horizontal": "2 m", "sigma_vertical": "4 m",
        "sigma_velocity": "0.05 m/s", "sigma_velocity_vertical": "0.1 m/s"}})["gnss"]
    fix = aiding.simulate_gnss(stationary_truth(20000.0), cfg, np.random.default_rng(1))
    n = len(fix)
    assert n == 20001
    assert np.array_equal(fix.index.to_numpy(), np.arange(20001.0))
    err = ned_error(fix, LAT, LON, ALT)
    for k, s in enumerate((2.0, 2.0, 4.0)):
        assert abs(err[:, k].std() / s - 1) < 0.03
        assert abs(err[:, k].mean()) < 4 * s / math.sqrt(n)
    verr = fix[["VN", "VE", "VD"]].to_numpy()        # truth velocity is zero
    for k, s in enumerate((0.05, 0.05, 0.1)):
        assert abs(verr[:, k].std() / s - 1) < 0.03
    assert np.all(fix["sigma_n"] == 2.0) and np.all(fix["sigma_e"] == 2.0)
    assert np.all(fix["sigma_d"] == 4.0)
    assert np.all(fix["sigma_vn"] == 0.05) and np.all(fix["sigma_vd"] == 0.1)
    assert not fix["outlier"].any()
    assert "t_received" not in fix.columns


def test_gnss_gauss_markov_error_variance_and_correlation():
    tau = 20.0
    p = quiet(gauss_markov={"sigma_horizontal": 3.0, "sigma_vertical": 5.0, "tau": tau},
              report_sigma=True)
    fix = aiding.simulate_gnss(stationary_truth(60000.0), p, np.random.default_rng(2))
    err = ned_error(fix, LAT, LON, ALT)
    for k, s in enumerate((3.0, 3.0, 5.0)):
        x = err[:, k]
        assert abs(x.std() / s - 1) < 0.08
        for lag in (1, 20):
            rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
            assert abs(rho - math.exp(-lag / tau)) < 0.03
    assert np.all(fix["sigma_n"] == 3.0) and np.all(fix["sigma_d"] == 5.0)


# ----------------------------------------------------------------------------- geometry
def test_lever_arm_moves_antenna_on_a_circle():
    rate = math.radians(10.0)                       # 36 s per revolution, at a fixed point
    motion = ConstantTurn.from_deg(LAT, LON, ALT, 0.0, 10.0, 20.0)
    t = 0.013 + 0.05 * np.arange(800)               # truth not at the fix epochs
    lever = np.array([1.5, 0.5, -0.3])
    fix = aiding.simulate_gnss(motion.trajectory(t), quiet(rate=4.0, lever_arm=lever),
                               np.random.default_rng(0))
    tf = fix.index.to_numpy()
    d = ned_error(fix, LAT, LON, ALT)
    radius = math.hypot(1.5, 0.5)
    assert np.allclose(np.hypot(d[:, 0], d[:, 1]), radius, atol=1e-6, rtol=0)
    assert np.allclose(d[:, 2], -0.3, atol=1e-6, rtol=0)
    angle = math.radians(20.0) + rate * tf + math.atan2(0.5, 1.5)
    assert np.allclose(d[:, 0], radius * np.cos(angle), atol=1e-6, rtol=0)
    assert np.allclose(d[:, 1], radius * np.sin(angle), atol=1e-6, rtol=0)
    v = fix[["VN", "VE", "VD"]].to_numpy()          # omega x l: tangential, |v| = omega r
    assert np.allclose(v[:, 0], -rate * radius * np.sin(angle), atol=1e-6, rtol=0)
    assert np.allclose(v[:, 1], rate * radius * np.cos(angle), atol=1e-6, rtol=0)
    assert np.allclose(v[:, 2], 0.0, atol=1e-6)
    # the same with the body rate given as gyro output (w_ib_b) instead of differentiating
    gyro = motion.imu_rates(t)
    fix2 = aiding.simulate_gnss(motion.trajectory(t), quiet(rate=4.0, lever_arm=lever),
                                np.random.default_rng(0), body_rate=gyro)
    assert np.allclose(fix2[["VN", "VE", "VD"]].to_numpy(), v, atol=1e-7, rtol=0)


def test_truth_interpolation_is_accurate_between_samples():
    motion = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 15.0, 200.0)
    t = 0.037 + 0.1 * np.arange(1200)
    fix = aiding.simulate_gnss(motion.trajectory(t), quiet(), np.random.default_rng(0))
    ref = motion.trajectory(fix.index.to_numpy())
    d = ned_error(fix, ref["lat"].to_numpy(), ref["lon"].to_numpy(), ref["alt"].to_numpy())
    assert np.abs(d).max() < 1e-6
    dv = fix[["VN", "VE", "VD"]].to_numpy() - ref[["VN", "VE", "VD"]].to_numpy()
    assert np.abs(dv).max() < 1e-6


def test_truth_at_the_epochs_is_used_exactly():
    motion = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 15.0, 200.0)
    truth = motion.trajectory(np.arange(0.0, 30.0001, 0.5))
    fix = aiding.simulate_gnss(truth, quiet(), np.random.default_rng(0))
    ref = truth.loc[fix.index]
    for c in ("lat", "lon"):
        assert np.allclose(fix[c], ref[c], rtol=0, atol=1e-13)
    assert np.allclose(fix["alt"], ref["alt"], rtol=0, atol=1e-8)
    assert np.allclose(fix[["VN", "VE", "VD"]], ref[["VN", "VE", "VD"]], rtol=0, atol=1e-12)


# ----------------------------------------------------------------------------- timing
def test_latency_time_tags():
    motion = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 10.0, 100.0)
    truth = motion.trajectory(np.arange(0.0, 60.0001, 0.1))
    tagged = aiding.simulate_gnss(truth, quiet(latency=0.05), np.random.default_rng(3))
    assert np.allclose(tagged["t_received"] - tagged.index.to_numpy(), 0.05, rtol=0, atol=1e-12)
    ref = motion.trajectory(tagged.index.to_numpy())
    assert np.abs(ned_error(tagged, ref["lat"], ref["lon"], ref["alt"])).max() < 1e-6
    stale = aiding.simulate_gnss(truth, quiet(latency=0.05, time_tag="reception"),
                                 np.random.default_rng(3))
    assert np.allclose(stale.index.to_numpy(), tagged.index.to_numpy() + 0.05, rtol=0,
                       atol=1e-12)
    assert np.array_equal(stale["lat"].to_numpy(), tagged["lat"].to_numpy())
    # tagged at reception: the fix is the truth of 50 ms earlier (~0.5 m behind at 10 m/s)
    at_tag = motion.trajectory(stale.index.to_numpy())
    lag = np.linalg.norm(ned_error(stale, at_tag["lat"], at_tag["lon"], at_tag["alt"]), axis=1)
    assert np.allclose(lag, 0.5, atol=1e-3)


def test_outages_produce_no_fixes():
    outages = [[100.0, 160.0], [300.5, 300.7], [400.0, 400.0]]
    fix = aiding.simulate_gnss(stationary_truth(1000.0), {"rate": 10.0, "outages": outages},
                               np.random.default_rng(4))
    t = fix.index.to_numpy()
    for t0, t1 in outages:
        assert not np.any((t >= t0 - 1e-9) & (t <= t1 + 1e-9))
    assert len(fix) == 10001 - 601 - 3 - 1
    assert np.any(np.isclose(t, 99.9)) and np.any(np.isclose(t, 160.1))
    # the noise of the other fixes does not depend on the outages
    full = aiding.simulate_gnss(stationary_truth(1000.0), {"rate": 10.0},
                                np.random.default_rng(4))
    assert np.array_equal(full.loc[fix.index, "lat"].to_numpy(), fix["lat"].to_numpy())


def test_outliers_at_the_configured_rate_and_magnitude():
    p = quiet(sigma_horizontal=0.0,
              outliers={"probability": 0.05, "magnitude": 30.0, "velocity_magnitude": 2.0,
                        "epochs": [10.2, 20.0]})
    fix = aiding.simulate_gnss(stationary_truth(20000.0), p, np.random.default_rng(5))
    n, prob = len(fix), 0.05
    flagged = fix["outlier"].to_numpy()
    count = flagged.sum()
    assert abs(count - n * prob) < 4 * math.sqrt(n * prob * (1 - prob)) + 2
    assert flagged[10] and flagged[20]
    size = np.linalg.norm(ned_error(fix, LAT, LON, ALT), axis=1)
    assert np.allclose(size[flagged], 30.0, atol=1e-6, rtol=0)
    assert np.all(size[~flagged] < 1e-6)
    vsize = np.linalg.norm(fix[["VN", "VE", "VD"]].to_numpy(), axis=1)
    assert np.allclose(vsize[flagged], 2.0, rtol=1e-12) and np.all(vsize[~flagged] == 0.0)
    # directions are isotropic: the mean unit vector is near zero
    unit = ned_error(fix, LAT, LON, ALT)[flagged] / 30.0
    assert np.all(np.abs(unit.mean(axis=0)) < 4 / math.sqrt(count))
    with pytest.raises(ConfigError, match="outliers.epochs"):
        aiding.simulate_gnss(stationary_truth(100.0), quiet(outliers={"epochs": [500.0]}),
                             np.random.default_rng(5))


def test_jumps_are_cumulative_steps():
    p = quiet(jumps=[{"t": 50.0, "offset": (5.0, 0.0, 0.0)},
                     {"t": 70.0, "offset": (0.0, -2.0, 1.0)}])
    fix = aiding.simulate_gnss(stationary_truth(100.0), p, np.random.default_rng(6))
    d = ned_error(fix, LAT, LON, ALT)
    t = fix.index.to_numpy()
    expected = np.zeros((t.size, 3))
    expected[t >= 50] += [5, 0, 0]
    expected[t >= 70] += [0, -2, 1]
    assert np.allclose(d, expected, atol=1e-6, rtol=0)


def test_reproducible_with_the_same_seed():
    truth = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 10.0,
                                     100.0).trajectory(np.arange(0.0, 100.0001, 0.1))
    cfg = validate_aiding({
        "gnss": {"rate": "2 Hz", "outliers": {"probability": 0.1, "magnitude": "30 m"},
                 "gauss_markov": {"sigma_horizontal": "1 m", "tau": "30 s"},
                 "lever_arm": ["0.5 m", "0 m", "-1 m"], "latency": "50 ms"},
        "radar": {"rate": "1 Hz", "station": {"lat": "45.01 deg", "lon": "10 deg"}},
        "baro": {"rate": "5 Hz", "gauss_markov": {"sigma": "1 m"}},
        "odometer": {"rate": "10 Hz", "scale_factor": "1 %"}})
    a = aiding.simulate_aiding(truth, cfg, np.random.default_rng(42))
    b = aiding.simulate_aiding(truth, cfg, np.random.default_rng(42))
    c = aiding.simulate_aiding(truth, cfg, np.random.default_rng(43))
    assert set(a) == {"gnss", "radar", "baro", "odometer"}
    for k in a:
        pd.testing.assert_frame_equal(a[k], b[k], check_exact=True)
        assert not a[k].equals(c[k])
    # each sensor has its own stream: disabling the others leaves the GNSS noise unchanged
    only = aiding.simulate_aiding(truth, {"gnss": cfg["gnss"]}, np.random.default_rng(42))
    assert set(only) == {"gnss"}
    pd.testing.assert_frame_equal(only["gnss"], a["gnss"], check_exact=True)
    # or one generator per sensor
    streams = {s: np.random.default_rng(ss)
               for s, ss in zip(SENSORS, np.random.SeedSequence(7).spawn(4))}
    d = aiding.simulate_aiding(truth, cfg, streams)
    again = {s: np.random.default_rng(ss)
             for s, ss in zip(SENSORS, np.random.SeedSequence(7).spawn(4))}
    e = aiding.simulate_aiding(truth, {"baro": cfg["baro"]}, {"baro": again["baro"]})
    pd.testing.assert_frame_equal(d["baro"], e["baro"], check_exact=True)
    with pytest.raises(TypeError, match="gnss"):
        aiding.simulate_aiding(truth, cfg, {"baro": again["baro"]})


# ----------------------------------------------------------------------------- radar
STATION = (45.02, 10.01, 50.0)


def station_geometry(fix_or_lla, station=STATION):
    """Range, bearing, elevation of points from the station (independent geometry)."""
    lat_s, lon_s = np.radians(station[0]), np.radians(station[1])
    if isinstance(fix_or_lla, pd.DataFrame):
        r = earth.lla_to_ecef(np.radians(fix_or_lla["lat"].to_numpy()),
                              np.radians(fix_or_lla["lon"].to_numpy()),
                              fix_or_lla["alt"].to_numpy())
    else:
        r = earth.lla_to_ecef(*fix_or_lla)
    d = (r - earth.lla_to_ecef(lat_s, lon_s, station[2])) @ earth.mat_en(lat_s, lon_s)
    d = np.atleast_2d(d)
    return (np.linalg.norm(d, axis=1), np.arctan2(d[:, 1], d[:, 0]),
            np.arctan2(-d[:, 2], np.hypot(d[:, 0], d[:, 1])))


def radar_params(**extra):
    p = {"rate": 1.0, "station": {"lat": math.radians(STATION[0]),
                                  "lon": math.radians(STATION[1]), "alt": STATION[2]},
         "sigma_range": 5.0, "sigma_bearing": math.radians(0.1),
         "sigma_elevation": math.radians(0.2)}
    p.update(extra)
    return p


def test_radar_polar_errors_match_sigmas():
    fix = aiding.simulate_radar(stationary_truth(20000.0), radar_params(),
                                np.random.default_rng(7))
    rho0, beta0, eps0 = station_geometry((math.radians(LAT), math.radians(LON), ALT))
    rho, beta, eps = station_geometry(fix)
    assert abs((rho - rho0).std() / 5.0 - 1) < 0.03
    assert abs((beta - beta0).std() / math.radians(0.1) - 1) < 0.03
    assert abs((eps - eps0).std() / math.radians(0.2) - 1) < 0.03
    # (to the round-off of the geodetic round trip, ~1e-9 m)
    assert np.allclose(fix["range"], rho, rtol=1e-11)
    assert np.allclose(np.radians(fix["bearing"]), beta, rtol=0, atol=1e-11)
    assert np.allclose(np.radians(fix["elevation"]), eps, rtol=0, atol=1e-11)
    # reported covariance agrees with the sample covariance of the NED errors
    err = ned_error(fix, LAT, LON, ALT)
    sample = np.cov(err.T)
    reported = np.array([[fix["sigma_n"].pow(2).mean(), fix["cov_ne"].mean(), fix["cov_nd"].mean()],
                         [0, fix["sigma_e"].pow(2).mean(), fix["cov_ed"].mean()],
                         [0, 0, fix["sigma_d"].pow(2).mean()]])
    reported = np.triu(reported) + np.triu(reported, 1).T
    scale = np.sqrt(np.outer(np.diag(sample), np.diag(sample)))
    assert np.all(np.abs(sample - reported) / scale < 0.04)


def test_radar_position_mode_range_dependent_sigma_and_max_range():
    fix = aiding.simulate_radar(stationary_truth(20000.0), radar_params(mode="position"),
                                np.random.default_rng(8))
    rho0 = station_geometry((math.radians(LAT), math.radians(LON), ALT))[0][0]
    s_h = math.hypot(5.0, rho0 * math.radians(0.1))
    s_v = math.hypot(5.0, rho0 * math.radians(0.2))
    assert np.allclose(fix["sigma_n"], s_h) and np.allclose(fix["sigma_d"], s_v)
    err = ned_error(fix, LAT, LON, ALT)
    for k, s in enumerate((s_h, s_h, s_v)):
        assert abs(err[:, k].std() / s - 1) < 0.03
    far = aiding.simulate_radar(stationary_truth(100.0),
                                radar_params(max_range=0.5 * rho0), np.random.default_rng(8))
    assert len(far) == 0
    near = aiding.simulate_radar(stationary_truth(100.0),
                                 radar_params(max_range=2 * rho0), np.random.default_rng(8))
    assert len(near) == 101


# ----------------------------------------------------------------------------- baro, odometer
def test_baro_bias_drift_and_noise():
    p = {"rate": 1.0, "sigma": 0.5, "bias": 3.0, "gauss_markov": {"sigma": 1.0, "tau": 50.0}}
    baro = aiding.simulate_baro(stationary_truth(40000.0), p, np.random.default_rng(9))
    err = baro["alt"].to_numpy() - ALT
    assert abs(err.mean() - 3.0) < 0.25
    assert abs(err.std() / math.hypot(0.5, 1.0) - 1) < 0.07
    assert np.all(baro["sigma_alt"] == math.hypot(0.5, 1.0))
    # white part: the lag-1 correlation is that of the GM share only
    rho = np.corrcoef(err[:-1], err[1:])[0, 1]
    assert abs(rho - math.exp(-1 / 50) / 1.25) < 0.03


def test_odometer_scale_factor_noise_and_rest():
    motion = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 12.0, 100.0)
    truth = motion.trajectory(np.arange(0.0, 2000.0001, 0.5))
    odo = aiding.simulate_odometer(truth, {"rate": 10.0, "sigma": 0.02, "scale_factor": 0.01},
                                   np.random.default_rng(10))
    n = len(odo)
    assert abs(odo["speed"].mean() - 12.0 * 1.01) < 4 * 0.02 / math.sqrt(n)
    assert abs(odo["speed"].std() / 0.02 - 1) < 0.03
    # wheel 1 m to the right, inside a right turn of 100 m radius: v = V (1 - 1/100)
    wheel = aiding.simulate_odometer(truth, {"rate": 1.0, "sigma": 0.0,
                                             "lever_arm": (0.0, 1.0, 0.0)},
                                     np.random.default_rng(10))
    assert np.allclose(wheel["speed"], 12.0 * 0.99, rtol=0, atol=1e-6)
    still = aiding.simulate_odometer(stationary_truth(100.0), {"rate": 10.0, "sigma": 0.02},
                                     np.random.default_rng(10))
    assert len(still) == 1001 and np.all(still["speed"].to_numpy() == 0.0)


def test_python_parameters_unknown_key_and_missing_rate():
    with pytest.raises(ConfigError, match="unknown key") as info:
        aiding.simulate_gnss(stationary_truth(10.0), {"rate": 1.0, "sigma": 2.0},
                             np.random.default_rng(0))
    assert info.value.key == "gnss.sigma"
    with pytest.raises(ConfigError) as info:
        aiding.simulate_baro(stationary_truth(10.0), None, np.random.default_rng(0))
    assert info.value.key == "baro.rate"
    with pytest.raises(TypeError, match="Generator"):
        aiding.simulate_gnss(stationary_truth(10.0), {"rate": 1.0}, 42)


def test_truth_errors():
    truth = stationary_truth(10.0)
    with pytest.raises(InputError, match="VN"):
        aiding.simulate_gnss(truth.drop(columns="VN"), {"rate": 1.0}, np.random.default_rng(0))
    no_att = truth.drop(columns=["q_w", "q_x", "q_y", "q_z", "roll", "pitch", "heading"])
    assert len(aiding.simulate_gnss(no_att, {"rate": 1.0}, np.random.default_rng(0))) == 11
    with pytest.raises(InputError, match="attitude"):
        aiding.simulate_odometer(no_att, {"rate": 1.0}, np.random.default_rng(0))
    with pytest.raises(InputError, match="attitude"):
        aiding.simulate_gnss(no_att, {"rate": 1.0, "lever_arm": (1.0, 0.0, 0.0)},
                             np.random.default_rng(0))
    with pytest.raises(InputError, match="increasing"):
        aiding.simulate_gnss(truth.iloc[::-1], {"rate": 1.0}, np.random.default_rng(0))


# ----------------------------------------------------------------------------- differenced velocity
def test_differenced_velocity_sigma_and_correlation_on_stationary_truth():
    """σ_v = √2 σ_p / (2Δt) in the interior, √2 σ_p / Δt at the ends; lag-2 correlation -1/2;
    the velocity error equals the central difference of the position error (independent
    geometry: ECEF differences of the fixes rotated to NED)."""
    rate, sp, sd = 20.0, 0.02, 0.04
    cfg = validate_aiding({"gnss": {
        "rate": "20 Hz", "sigma_horizontal": "2 cm", "sigma_vertical": "4 cm",
        "velocity": "differenced"}})["gnss"]
    assert cfg["velocity"] == "differenced"
    fix = aiding.simulate_gnss(stationary_truth(2000.0), cfg, np.random.default_rng(11))
    dt = 1.0 / rate
    verr = fix[["VN", "VE", "VD"]].to_numpy()        # truth velocity is zero
    sig = fix[["sigma_vn", "sigma_ve", "sigma_vd"]].to_numpy()
    inner = verr[1:-1]
    for k, s in enumerate((sp, sp, sd)):
        expected = math.sqrt(2.0) * s / (2.0 * dt)
        assert np.allclose(sig[1:-1, k], expected, rtol=1e-12)
        assert np.allclose(sig[[0, -1], k], math.sqrt(2.0) * s / dt, rtol=1e-12)
        assert abs(inner[:, k].std() / expected - 1) < 0.03
        rho2 = np.corrcoef(inner[:-2, k], inner[2:, k])[0, 1]
        assert abs(rho2 + 0.5) < 0.03
        rho1 = np.corrcoef(inner[:-1, k], inner[1:, k])[0, 1]
        assert abs(rho1) < 0.03
    perr = ned_error(fix, LAT, LON, ALT)
    central = (perr[2:] - perr[:-2]) / (2.0 * dt)
    assert np.max(np.abs(central - inner)) < 1e-6
    assert np.max(np.abs((perr[1] - perr[0]) / dt - verr[0])) < 1e-6


def test_differenced_velocity_tracks_a_moving_truth_and_never_spans_an_outage():
    motion = ConstantTurn.from_radius(math.radians(LAT), math.radians(LON), ALT, 10.0, 100.0)
    truth = motion.trajectory(np.arange(0.0, 60.001, 0.01))
    fix = aiding.simulate_gnss(truth, quiet(rate=10.0, velocity="differenced",
                                            outages=[[20.0, 25.0]]),
                               np.random.default_rng(3))
    ref = motion.trajectory(fix.index.to_numpy())
    verr = fix[["VN", "VE", "VD"]].to_numpy() - ref[["VN", "VE", "VD"]].to_numpy()
    # noise-free: the secant of a circle, |error| = O(v ω² Δt²) (central), O(v ω Δt) one-sided
    t = fix.index.to_numpy()
    around = (np.abs(t - 19.9) < 1e-9) | (np.abs(t - 25.1) < 1e-9) | (t == t[0]) | (t == t[-1])
    assert np.max(np.abs(verr[~around])) < 1e-3
    assert np.max(np.abs(verr[around])) < 0.1
    assert not ((t > 20.0) & (t < 25.0)).any()


def test_differenced_velocity_gauss_markov_sigma_and_bad_values():
    p = quiet(rate=1.0, velocity="differenced", report_sigma=True,
              gauss_markov={"sigma_horizontal": 3.0, "sigma_vertical": 0.0, "tau": 10.0})
    fix = aiding.simulate_gnss(stationary_truth(10.0), p, np.random.default_rng(4))
    expected = math.sqrt(2 * 9.0 * (1 - math.exp(-2.0 / 10.0))) / 2.0
    assert fix["sigma_vn"].iloc[3] == pytest.approx(expected, rel=1e-12)
    assert fix["sigma_vd"].iloc[3] == 0.0
    with pytest.raises(ConfigError, match="velocity"):
        validate_aiding({"gnss": {"rate": "1 Hz", "velocity": "doppler"}})
    with pytest.raises(ConfigError, match="no neighbouring fix"):
        aiding.simulate_gnss(stationary_truth(10.0),
                             quiet(velocity="differenced", outages=[[0.0, 4.5], [5.5, 10.0]]),
                             np.random.default_rng(5))
