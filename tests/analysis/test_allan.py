"""Tests of the Allan analysis (strapdown.analysis.allan, allan_variance, allan_fit, allan_plot)
against noise processes of known Allan deviation."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import minimize_scalar
from scipy.signal import lfilter

from strapdown.analysis import allan_fit
from strapdown.analysis.allan import allan_from_file
from strapdown.analysis.allan_fit import fit_noise_terms
from strapdown.analysis.allan_plot import plot_allan
from strapdown.analysis.allan_variance import allan_deviation
from strapdown.config import parse_quantity
from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData, write_imu

RATE = 100.0
DT = 1.0 / RATE


def white(n, N, rng, k=None):
    """Samples of white rate noise of density N (each the mean over its interval)."""
    shape = (n,) if k is None else (n, k)
    return N / math.sqrt(DT) * rng.standard_normal(shape)


def rate_random_walk(n, K, rng):
    """Interval means of y(t) = K W(t), W a Wiener process (exact joint simulation).

    Over an interval h the Wiener increment a ~ N(0, h) and the integral of W relative
    to its start, I = a h/2 + c with c ~ N(0, h^3/12) independent of a. The interval
    means are then exactly the cluster averages of the continuous process, whose Allan
    variance is K^2 tau / 3 for every tau = m h.
    """
    a = rng.standard_normal(n) * math.sqrt(DT)
    c = rng.standard_normal(n) * math.sqrt(DT ** 3 / 12.0)
    w_start = np.concatenate(([0.0], np.cumsum(a)))[:-1]
    return K * (w_start + (a * DT / 2.0 + c) / DT)


def gm_adev(tau, sigma, tc):
    """ADEV of a first-order Gauss-Markov rate of variance sigma^2 and correlation time tc:
    sigma_A^2 = sigma^2 (tc/tau)^2 (2 tau/tc - 3 + 4 exp(-tau/tc) - exp(-2 tau/tc))."""
    x = np.asarray(tau) / tc
    return sigma * np.sqrt((2 * x - 3 + 4 * np.exp(-x) - np.exp(-2 * x)) / x ** 2)


def test_white_noise_recovers_n():
    N = 0.01                                     # rad/s/sqrt(Hz) = rad/sqrt(s)
    df = allan_deviation(white(200_000, N, np.random.default_rng(0), 3), RATE, sensor="gyro")
    assert list(df.columns[:4]) == ["tau", "m", "n_clusters", "n_terms"]
    assert {"adev_x", "lower_y", "upper_z", "edf_x", "alpha_x"} <= set(df.columns)
    tau = df["tau"].to_numpy()
    assert tau[0] == DT and tau[-1] <= 200_000 * DT / 9 and tau[-1] > 200_000 * DT / 12
    assert np.all(np.diff(np.log10(tau)) > 0)
    assert np.all(df["alpha_x"].iloc[:20] == 0)           # white frequency noise identified
    fit = fit_noise_terms(df)
    assert set(fit) == {"x", "y", "z"}
    for axis in "xyz":
        term = fit[axis]["terms"]["white"]
        assert abs(term["value"] / N - 1) < 0.05
        assert term["tau_read"] == 1.0 and term["share"] > 0.99
        assert term["catalogue_unit"] == "deg/sqrt(h)"
        assert term["catalogue"] == pytest.approx(term["value"] / parse_quantity(
            "1 deg/sqrt(h)", "rad/s**0.5"), rel=1e-12)
        # the straight line N / sqrt(tau) goes through the measured points
        assert np.all(np.abs(df[f"adev_{axis}"].iloc[:25] * np.sqrt(tau[:25]) / N - 1) < 0.05)


def test_random_walk_recovers_k():
    K = 1e-3                                    # rad/s/sqrt(s)
    df = allan_deviation(rate_random_walk(200_000, K, np.random.default_rng(1)), RATE,
                         sensor="gyro")
    assert list(df.columns[4:]) == ["adev", "lower", "upper", "edf", "alpha"]
    fit = fit_noise_terms(df)
    rw = fit["terms"]["random_walk"]
    assert abs(rw["value"] / K - 1) < 0.15
    assert rw["tau_read"] == 3.0 and rw["share"] > 0.99
    assert np.all(df["alpha"].iloc[:20] == -2)
    # the closed form K sqrt(tau/3) holds point by point at short tau (many clusters)
    tau = df["tau"].to_numpy()[:20]
    assert np.all(np.abs(df["adev"].to_numpy()[:20] / (K * np.sqrt(tau / 3)) - 1) < 0.05)


def test_gauss_markov_peak():
    # the closed form has its maximum 0.6174 sigma at tau = 1.8926 tc: "0.62 sigma at 1.89 tc"
    best = minimize_scalar(lambda x: -gm_adev(x, 1.0, 1.0), bounds=(0.5, 5.0), method="bounded")
    assert best.x == pytest.approx(1.89, abs=0.01)
    assert -best.fun == pytest.approx(0.618, abs=0.002)
    sigma, tc, n = 0.5, 1.0, 500_000
    rng = np.random.default_rng(2)
    phi = math.exp(-DT / tc)
    u = sigma * math.sqrt(1 - phi ** 2) * rng.standard_normal(n)
    u[0] = sigma * rng.standard_normal()
    df = allan_deviation(lfilter([1.0], [1.0, -phi], u), RATE)
    tau, adev = df["tau"].to_numpy(), df["adev"].to_numpy()
    near = np.abs(np.log(tau / (1.89 * tc))) < 0.15
    assert near.any()
    assert np.all(np.abs(adev[near] / (0.618 * sigma) - 1) < 0.05)
    peak = tau[np.argmax(adev)]
    assert 1.3 * tc < peak < 2.8 * tc
    mid = (tau > 0.05) & (tau < 30)
    assert np.all(np.abs(adev[mid] / gm_adev(tau[mid], sigma, tc) - 1) < 0.08)


def test_quantization_recovered_on_quantized_data():
    q = 1e-3                                     # rad per count
    n = 200_000
    rng = np.random.default_rng(3)
    # true angle: constant rate plus white rate noise (angle steps of 1 count rms, enough
    # for the quantization errors to be independent and uniform); output = whole counts
    theta = np.concatenate(([0.0], np.cumsum(0.37 * q + q * rng.standard_normal(n))))
    counts = np.diff(np.floor(theta / q))
    increments = q * counts
    assert np.all(counts == np.round(counts))
    df = allan_deviation(increments, RATE, kind="increments", sensor="gyro")
    fit = fit_noise_terms(df)
    Q = fit["terms"]["quantization"]
    assert abs(Q["value"] / (q / math.sqrt(12)) - 1) < 0.10        # Q = step / sqrt(12)
    assert Q["unit"] == "rad" and Q["catalogue_unit"] == "arcsec"
    assert Q["catalogue"] == pytest.approx(math.degrees(Q["value"]) * 3600, rel=1e-12)
    assert Q["share"] > 0.1              # ~1/5 of the variance at tau = dt (3Q²/dt² : N²/dt)
    assert abs(fit["terms"]["white"]["value"] / (q / math.sqrt(DT)) - 1) < 0.05


def test_increments_and_rates_give_the_same_adev():
    rng = np.random.default_rng(4)
    rates = white(50_000, 0.01, rng, 3) + rate_random_walk(50_000, 1e-3, rng)[:, None] + 0.3
    a = allan_deviation(rates, RATE, kind="rates")
    b = allan_deviation(rates * DT, RATE, kind="increments")
    assert np.array_equal(a["tau"], b["tau"])
    for axis in "xyz":
        assert np.allclose(a[f"adev_{axis}"], b[f"adev_{axis}"], rtol=1e-9, atol=0)
        assert np.allclose(a[f"upper_{axis}"], b[f"upper_{axis}"], rtol=1e-9, atol=0)


def test_confidence_bounds_contain_estimate_and_narrow_with_more_data():
    taus = np.array([0.01, 0.1, 1.0, 5.0])
    rng = np.random.default_rng(5)
    small = allan_deviation(white(20_000, 0.01, rng), RATE, taus=taus)
    large = allan_deviation(white(200_000, 0.01, rng), RATE, taus=taus)
    for df in (small, large):
        assert np.all(df["lower"] < df["adev"]) and np.all(df["adev"] < df["upper"])
    width = lambda df: ((df["upper"] - df["lower"]) / df["adev"]).to_numpy()
    assert np.all(width(large) < width(small))
    assert np.all(np.diff(width(large)) > 0)           # fewer clusters at longer tau
    assert np.array_equal(small["tau"], taus)


def test_confidence_interval_coverage():
    """About 68 % of the 1-sigma intervals contain the true ADEV N / sqrt(tau)."""
    N, taus = 0.01, np.array([0.05, 2.0])
    rng = np.random.default_rng(6)
    hits = np.zeros(2)
    trials = 300
    for _ in range(trials):
        df = allan_deviation(white(2_000, N, rng), RATE, taus=taus)
        true = N / np.sqrt(taus)
        hits += (df["lower"].to_numpy() <= true) & (true <= df["upper"].to_numpy())
    cover = hits / trials
    assert np.all(np.abs(cover - 0.683) < 0.09), cover


def test_fit_on_the_exact_model_curve():
    Q, N, B, K, R = 2e-6, 1e-4, 3e-6, 2e-7, 5e-9
    tau = np.logspace(-2, 4, 61)
    adev = np.sqrt(3 * Q ** 2 / tau ** 2 + N ** 2 / tau + (0.664 * B) ** 2 + K ** 2 * tau / 3
                   + R ** 2 * tau ** 2 / 2)
    df = pd.DataFrame({"tau": tau, "adev": adev, "n_clusters": np.maximum(9, 1e6 / tau)})
    fit = fit_noise_terms(df, sensor="accel")
    t = fit["terms"]
    assert t["quantization"]["value"] == pytest.approx(Q, rel=1e-6)
    assert t["white"]["value"] == pytest.approx(N, rel=1e-6)
    assert t["bias_instability"]["fit_value"] == pytest.approx(B, rel=1e-6)
    assert t["random_walk"]["value"] == pytest.approx(K, rel=1e-6)
    assert t["ramp"]["value"] == pytest.approx(R, rel=1e-6)
    # B read at the minimum is >= the flat term (the others add to it there)
    assert t["bias_instability"]["value"] >= B and t["bias_instability"]["bound"] is None
    assert t["bias_instability"]["value"] == pytest.approx(adev.min() / 0.664)
    assert fit["rms_log_residual"] < 1e-6
    assert fit["unit"] == "m/s^2"
    # catalogue units, checked against pint
    for name, text, si in (("white", "1 m/s/sqrt(h)", "m/s**1.5"),
                           ("bias_instability", "1 ug", "m/s**2"),
                           ("random_walk", "1 ug/sqrt(h)", "m/s**2.5"),
                           ("ramp", "1 ug/h", "m/s**3")):
        assert t[name]["catalogue"] == pytest.approx(
            t[name]["value"] / parse_quantity(text, si), rel=1e-9), name
    only = fit_noise_terms(df, terms=("white", "random_walk"))
    assert set(only["terms"]) == {"white", "random_walk"}
    assert only["terms"]["white"]["catalogue"] is None            # no sensor: SI only
    with pytest.raises(ValueError, match="unknown noise term"):
        fit_noise_terms(df, terms=("flicker",))


def test_gyro_catalogue_units_against_pint():
    for name, text, si in (("white", "1 deg/sqrt(h)", "rad/s**0.5"),
                           ("bias_instability", "1 deg/h", "rad/s"),
                           ("random_walk", "1 deg/h/sqrt(h)", "rad/s**1.5"),
                           ("ramp", "1 deg/h**2", "rad/s**2"),
                           ("quantization", "1 arcsec", "rad")):
        factor = allan_fit._UNITS["gyro"][name][2]
        assert factor * parse_quantity(text, si) == pytest.approx(1.0, rel=1e-12), name


def test_input_errors():
    with pytest.raises(InputError, match="not finite"):
        allan_deviation(np.array([1.0, np.nan, 2.0, 3.0]), RATE)
    with pytest.raises(ValueError, match="outside"):
        allan_deviation(np.zeros(100), RATE, taus=[10.0])
    with pytest.raises(ValueError, match="kind"):
        allan_deviation(np.zeros(100), RATE, kind="phase")
    with pytest.raises(ValueError, match="rate"):
        allan_deviation(np.zeros(100), 0.0)


def test_plot_allan_draws_curves_and_fit():
    df = allan_deviation(white(20_000, 0.01, np.random.default_rng(7)), RATE, sensor="gyro")
    fig = plot_allan(df, fit_noise_terms(df))
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert len(ax.lines) >= 3                      # data, fitted total, the white term
    # the plot is in the text's unit (deg/h for gyros), not rad/s
    assert "[deg/h]" in ax.get_ylabel()
    y = ax.lines[-2].get_ydata()                   # the fitted total (dashed)
    tau = ax.lines[-2].get_xdata()
    deg_h = 180.0 / math.pi * 3600.0
    np.testing.assert_allclose(y * np.sqrt(tau), 0.01 * deg_h, rtol=0.05)  # N / sqrt(tau)
    si = plot_allan(df, fit_noise_terms(df), catalogue=False).axes[0]
    assert "rad/s" in si.get_ylabel()


def test_allan_from_file(tmp_path):
    rng = np.random.default_rng(8)
    n, N_g, N_a = 60_000, 2e-3, 5e-4
    t = np.arange(n) * DT
    gyro = white(n, N_g, rng, 3)
    accel = white(n, N_a, rng, 3) + [0.0, 0.0, -9.8]
    rates = tmp_path / "imu.csv"
    write_imu(ImuData(t=t, kind="rates", gyro=gyro, accel=accel), rates)
    png = tmp_path / "allan.png"
    out = allan_from_file(rates, plot=png)
    json.dumps(out, allow_nan=False)
    assert out["rate"] == pytest.approx(RATE, rel=1e-9) and out["rate_source"] == "file"
    assert out["kind"] == "rates" and out["n_samples"] == n
    assert out["plot"] == str(png) and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert list(out["axes"]) == ["gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"]
    gx = out["axes"]["gyro_x"]
    assert gx["sensor"] == "gyro" and gx["axis"] == "x" and gx["unit"] == "rad/s"
    assert len(gx["tau"]) == len(gx["adev"]) == len(gx["upper"])
    assert set(out["fit"]) == {"gyro", "accel"} and set(out["fit"]["gyro"]) == {"x", "y", "z"}
    for axis in "xyz":
        assert abs(out["fit"]["gyro"][axis]["white"]["value"] / N_g - 1) < 0.05
        white_a = out["fit"]["accel"][axis]["white"]
        assert abs(white_a["value"] / N_a - 1) < 0.05
        assert white_a["catalogue_unit"] == "m/s/sqrt(h)"
    az = out["axes"]["accel_z"]
    # increments file: first row dropped, same ADEV as the rates of the same samples
    inc = tmp_path / "inc.csv"
    write_imu(ImuData(t=np.arange(n + 1) * DT, kind="increments",
                      gyro=np.vstack([np.zeros(3), gyro * DT]),
                      accel=np.vstack([np.zeros(3), accel * DT])), inc)
    out2 = allan_from_file(inc, rate=RATE, columns="gyro_x,dv_z", fit=False)
    assert out2["kind"] == "increments" and out2["rate_source"] == "given"
    assert list(out2["axes"]) == ["dtheta_x", "dv_z"] and out2["fit"] == {}
    assert out2["plot"] is None
    assert np.allclose(out2["axes"]["dtheta_x"]["adev"], gx["adev"], rtol=1e-9)
    assert np.allclose(out2["axes"]["dv_z"]["adev"], az["adev"], rtol=1e-9)
    with pytest.raises(InputError, match="unknown IMU column") as info:
        allan_from_file(rates, columns=["mag_x"])
    assert info.value.column == "mag_x"
    with pytest.raises(InputError, match="does not exist"):
        allan_from_file(rates, columns="gyro_z", plot=tmp_path / "no" / "x.png")


def test_write_noise_config(tmp_path):
    from strapdown.analysis.allan import write_noise_config
    with pytest.raises(ValueError, match="no noise fit"):
        write_noise_config({"fit": {}, "rate": 10.0}, tmp_path / "n.toml")
    terms = {"white": {"coefficient": 1e-10, "power": -1, "value": 1e-5},
             "bias_instability": {"coefficient": (0.664 * 1e-6) ** 2, "power": 0,
                                  "value": 1e-6, "fit_value": 1e-6}}
    result = {"file": "x.csv", "rate": 10.0,
              "fit": {"gyro": {a: terms for a in "xyz"}, "accel": {a: terms for a in "xyz"}}}
    out = write_noise_config(result, tmp_path / "n.toml")
    text = (tmp_path / "n.toml").read_text()
    assert out["file"] == str(tmp_path / "n.toml") and "[integration]" in text
    assert out["si"]["arw"] >= 1e-5 and out["si"]["gyro_bias_instability"] > 0
    with pytest.raises(InputError, match="does not exist"):
        write_noise_config(result, tmp_path / "nodir" / "n.toml")


# ----------------------------------------------------------------------------- record length
def flicker(n, B, rng, dt=DT):
    """Flicker (1/f) rate noise of bias instability B: S_y(f) = B^2 / (2 pi f),
    whose ADEV is flat at B sqrt(2 ln 2 / pi) = 0.664 B (IEEE Std 952, Annex C)."""
    f = np.fft.rfftfreq(n, dt)
    spec = np.zeros(f.size, complex)
    amp = np.sqrt(B ** 2 / (2 * np.pi * f[1:]) / 2)
    spec[1:] = (rng.standard_normal(f.size - 1) + 1j * rng.standard_normal(f.size - 1)) * amp
    return np.fft.irfft(spec, n) * np.sqrt(n / dt)


def test_short_record_reports_no_rate_random_walk():
    # 20 min of white noise (0.15 deg/sqrt(h)) plus bias instability (10 deg/h), no RRW:
    # ~10 clusters at the longest tau, where a scatter upwards used to be fitted as a
    # rate random walk of 30-60 deg/h/sqrt(h) in a third of the records
    N, B = math.radians(0.15) / 60, math.radians(10.0) / 3600
    rate, n = 10.0, 20 * 60 * 10
    flagged = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        y = N * math.sqrt(rate) * rng.standard_normal(n) + flicker(n, B, rng, 1.0 / rate)
        df = allan_deviation(y, rate, sensor="gyro")
        fit = fit_noise_terms(df)
        rw = fit["terms"]["random_walk"]
        assert rw["coefficient"] == 0.0 and rw["value"] == 0.0, seed
        if rw.get("dropped"):
            flagged += 1
            assert rw["significance"] < allan_fit.Z_MIN and rw["unsupported_value"] > 0
            assert rw["n_clusters"] <= 20
            assert any("rate random walk" in w and "too short" in w for w in fit["warnings"])
        # the bias instability is still read from the flat part
        assert 0.6 < fit["terms"]["bias_instability"]["value"] / B < 1.6
    assert flagged >= 1


def test_long_record_keeps_a_known_rate_random_walk():
    # 1 h at 10 Hz, white noise plus RRW K = 30 deg/h/sqrt(h) (crossover near 30 s): the
    # term dominates from ~40 s to the end (400 s) and must be kept, within the
    # confidence of the ADEV where it is read (relative sigma 1/sqrt(2 edf))
    N, K = math.radians(0.15) / 60, math.radians(30.0) / 3600 / 60
    rng = np.random.default_rng(4)
    n = 36_000
    rate = 10.0
    y = N * math.sqrt(rate) * rng.standard_normal(n)
    a = rng.standard_normal(n) / math.sqrt(rate)
    c = rng.standard_normal(n) * math.sqrt(1.0 / rate ** 3 / 12.0)
    y += K * (np.concatenate(([0.0], np.cumsum(a)))[:-1] + (a / rate / 2.0 + c) * rate)
    df = allan_deviation(y, rate, sensor="gyro")
    fit = fit_noise_terms(df)
    rw = fit["terms"]["random_walk"]
    assert not rw.get("dropped")
    assert not any("random walk" in w for w in fit["warnings"])
    assert rw["significance"] >= allan_fit.Z_MIN
    lo, hi = rw["tau_dominant"]
    dom = (df["tau"] >= lo) & (df["tau"] <= hi)
    rel = 1.0 / np.sqrt(2.0 * df.loc[dom, "edf"].to_numpy())
    assert abs(rw["value"] / K - 1.0) < 2.0 * rel.max()


def test_allan_cli_short_file_and_warning(tmp_path):
    from typer.testing import CliRunner

    from strapdown.cli import app

    runner = CliRunner()
    rng = np.random.default_rng(2)
    t = np.arange(5) * DT
    short = tmp_path / "short.csv"
    write_imu(ImuData(t=t, kind="rates", gyro=1e-3 * rng.standard_normal((5, 3)),
                      accel=[0.0, 0.0, -9.8] + 1e-3 * rng.standard_normal((5, 3))), short)
    res = runner.invoke(app, ["allan", str(short)])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.output
    assert str(short) in lines[0] and "5 data rows" in lines[0] and "at least 90" in lines[0]
