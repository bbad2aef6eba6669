"""Tests of the word-length emulation study (thesis Fig. 3.5): against float64, closed forms
and the 2^-N law of round-to-nearest."""
import math

import numpy as np
import pandas as pd
import pytest

from strapdown.analysis import wordlength as wl
from strapdown.mechanization.coning import coning_drift_theory

TH = math.radians(1.0)


def _frexp_round(x, n):
    m, e = np.frexp(x)
    return np.ldexp(np.round(m * 2.0 ** n), e - n)


@pytest.mark.parametrize("n", [8, 16, 24, 40, 52])
def test_float_rounding_is_round_to_nearest(n):
    rng = np.random.default_rng(n)
    x = rng.normal(size=4000) * 10.0 ** rng.uniform(-9, 4, 4000)
    r = wl.round_to_format(x, "float", n)
    # Veltkamp splitting equals frexp/ldexp round-half-even (random data has no ties)
    np.testing.assert_array_equal(r, _frexp_round(x, n))
    rel = np.abs(r - x) / np.abs(x)
    assert rel.max() <= 2.0 ** -n * (1 + 1e-12)
    assert rel.max() > 0.9 * 2.0 ** -n          # the bound is attained: really N bits


def test_float53_is_identity_and_fixed_grid():
    x = np.random.default_rng(1).normal(size=1000)
    np.testing.assert_array_equal(wl.round_to_format(x, "float", 53), x)
    r = wl.round_to_format(x, "fixed", 16)      # F = 14 fraction bits, |x| <= ~2
    k = r * 2 ** 14
    np.testing.assert_array_equal(k, np.round(k))
    top = (2 ** 15 - 1) / 2 ** 14                # largest 16-bit word
    assert np.max(np.abs(r - np.clip(x, -top, top))) <= 2.0 ** -15 + 1e-15
    assert wl.round_to_format(np.array([5.0, -5.0]), "fixed", 16).tolist() == [
        (2 ** 15 - 1) / 2 ** 14, -(2 ** 15 - 1) / 2 ** 14]      # saturation


@pytest.mark.parametrize("alg", wl.ALGORITHMS)
def test_n53_equals_float64_bit_for_bit(alg):
    for h in (5e-4, 4e-3):
        q53, qt = wl.run_algorithm(alg, h, 0.5, TH, 5.0, 1.0, "float", 53)
        q64, _ = wl.run_algorithm(alg, h, 0.5, TH, 5.0, 1.0, "float64", 53)
        np.testing.assert_array_equal(q53, q64)
    df = wl.wordlength_drift([1e-3], [53], freqs=(5.0,), phases=(0.0, 2.0), duration=0.5)
    assert (df["computational"] < 1e-9).all()        # float64 round-off of the angle formula
    np.testing.assert_allclose(df["total"], df["methodical"], rtol=1e-9)


def test_quaternion_kernel_matches_independent_float64_code():
    h, n, f = 2e-3, 300, 5.0
    q0 = wl.cone_quat(np.array([0.0]), TH, f)[0]
    dth = wl.cone_increments(0.0, h, n, TH, f)
    q = q0.copy()
    for d in dth:
        d2 = d @ d
        dq = np.r_[1 - d2 / 8, d * (0.5 - d2 / 48)]
        q = wl._qmul(q, dq)
        q = q * (1.5 - 0.5 * (q @ q))
    out = np.empty(4)
    wl.quat3_run_nb(q0, dth, wl.MODE_F64, 0.0, 0.0, out)
    np.testing.assert_allclose(out, q, atol=1e-14)


def test_cone_increments_integrate_the_rate():
    from strapdown.analysis.integration_errors import coning_motion
    rate, _ = coning_motion(TH, 7.0)
    x, w = np.polynomial.legendre.leggauss(12)
    t0, dt = 0.13, 3e-3
    tt = t0 + dt * 0.5 * (x + 1)
    ref = 0.5 * dt * (w[:, None] * rate(tt)).sum(0)
    np.testing.assert_allclose(wl.cone_increments(t0, dt, 1, TH, 7.0)[0], ref, rtol=1e-12,
                               atol=1e-18)


def test_methodical_drift_matches_coning_theory():
    # one-sample non-commutativity error (Ignagni 1990): 1/2 Ω sin²θ (1 - sinΩh/(Ωh))
    f, h = 5.0, 2e-3
    df = wl.wordlength_drift([h], [53], ["quaternion"], freqs=(f,), phases=(0.0,),
                             duration=2.0)
    theory = coning_drift_theory(TH, f, h, 1) / wl.ARCSEC
    assert df["methodical"].iloc[0] == pytest.approx(theory, rel=0.02)
    rv = wl.wordlength_drift([h], [53], ["rotvec"], freqs=(f,), phases=(0.0,), duration=2.0)
    assert rv["methodical"].iloc[0] < theory / 100   # Savage's coning term removes it


def test_computational_drift_scales_as_two_to_minus_n():
    df = wl.wordlength_drift([1e-3, 4e-3], [20, 24, 28, 32, 36], freqs=(5.0, 10.0),
                             phases=(0.0, 2.1, 4.2), duration=1.0)
    sc = wl.bits_scaling(df)
    # measured slopes (docs): about -1.0 (quaternion) and -1.0 (rotvec) per bit
    assert sc["slope"].between(-1.25, -0.8).all(), sc


def test_minimum_exists_and_moves_to_shorter_cycles():
    df = wl.wordlength_drift(np.geomspace(2e-4, 2e-2, 9), [16, 20, 24], ["quaternion"],
                             freqs=(2.0, 5.0, 10.0), phases=(0.0, 2.1, 4.2), duration=1.0)
    mins = wl.drift_minima(df).sort_values("bits")
    assert mins["interior"].all(), mins
    best = mins["best_cycle"].to_numpy()
    assert np.all(np.diff(best) <= 0) and best[-1] < best[0], mins
    assert np.all(np.diff(mins["min_total"].to_numpy()) < 0)


def test_fixed_point_error_falls_with_word_length():
    df = wl.wordlength_drift([1e-3], [20, 28, 36], ["quaternion"], arithmetic="fixed",
                             freqs=(5.0,), phases=(0.0, 2.1), duration=0.5)
    c = df.sort_values("bits")["computational"].to_numpy()
    assert np.all(c > 0) and np.all(np.diff(np.log2(c)) < -4)     # ~8 bits → ~2^-8


def test_rotvec_intermediate_lowers_computational_error():
    df = wl.wordlength_drift(np.geomspace(3e-4, 1e-2, 5), [24, 32], freqs=(5.0, 10.0),
                             phases=(0.0, 2.1), duration=1.0)
    imp = wl.rotvec_improvement(df)
    assert np.nanmedian(imp["same_cycle"]) > 3
    assert np.nanmedian(imp["same_methodical"]) > np.nanmedian(imp["same_cycle"])


def test_optimal_pair_picks_shortest_word_meeting_requirement():
    minima = pd.DataFrame({"algorithm": ["a"] * 3, "arithmetic": ["float"] * 3,
                           "bits": [16, 24, 32], "best_cycle": [1e-2, 1e-3, 1e-4],
                           "min_total": [1.0, 0.05, 0.001], "interior": [True] * 3})
    opt = wl.optimal_pair(minima, 0.1)
    assert opt["bits"].iloc[0] == 24 and opt["cycle"].iloc[0] == 1e-3
    assert np.isnan(wl.optimal_pair(minima, 1e-6)["bits"].iloc[0])


@pytest.mark.parametrize("kw", [dict(cycles=[-1.0]), dict(bits=[60]), dict(arithmetic="x"),
                                dict(duration=0.0), dict(bits=[])])
def test_invalid_arguments(kw):
    args = dict(cycles=[1e-3], bits=[24], arithmetic="float", duration=0.1)
    args.update(kw)
    with pytest.raises(ValueError):
        wl.wordlength_drift(args.pop("cycles"), args.pop("bits"), **args)
