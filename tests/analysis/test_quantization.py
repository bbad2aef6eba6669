"""Quantization study (thesis Fig. 3.4) against closed forms."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from strapdown.analysis.bandwidth import ARCSEC
from strapdown.analysis.quantization import (coning_angle, quantization_drift,
                                             quantization_drift_case, quantized_increments)
from strapdown.mechanization.coning import coning_drift_theory
from strapdown.motion.inertial_coning import coning_inertial_increments

TH = math.radians(1.0)
OMZ = 2 * math.pi * 2 * math.sin(TH / 2) ** 2 / ARCSEC    # Ω(1 - cos θ) [arcsec/s], 1 Hz


@pytest.fixture(scope="module")
def fig34():
    _, s = quantization_drift(lsbs_arcsec=(0.0, 0.01, 0.1, 1.0, 5.0),
                              cycles_ms=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0), periods=10, runs=3,
                              workers=2, progress=False)
    return s


def test_cumulative_angle_and_quantizers():
    t = 1e-3 * np.arange(2001)
    theta = coning_angle(TH, 1.0, t)
    ref = np.cumsum(coning_inertial_increments(TH, 1.0, t), axis=0)
    np.testing.assert_allclose(theta, ref, atol=1e-15)
    q = 1.0 * ARCSEC
    r0 = np.array([0.3, -0.2, 0.45]) * q
    inc = quantized_increments(theta, q, r0)
    counts = inc / q
    np.testing.assert_allclose(counts, np.rint(counts), atol=1e-9)
    # residual carried: the summed output never departs from the true angle by > q
    err = np.cumsum(inc, axis=0) - theta[1:]
    assert np.max(np.abs(err)) <= q
    # without carry the z reading (0.197" per ms) is rounded to zero every time
    lost = quantized_increments(theta, q, carry=False)
    assert np.all(lost[:, 2] == 0.0)
    np.testing.assert_array_equal(quantized_increments(theta, 0.0), np.diff(theta, axis=0))


def test_zero_lsb_is_the_algorithm_residual(fig34):
    zero = fig34[fig34["lsb_arcsec"] == 0.0]
    np.testing.assert_allclose(zero["drift_mean"], zero["residual"], rtol=0, atol=0)
    assert np.all(zero["quantization_drift_mean"] < 1e-12)
    # the residual of kutta3 with one reading per cycle is the single-sample coning drift
    for _, r in zero.iterrows():
        theory = coning_drift_theory(TH, 1.0, r["cycle_ms"] * 1e-3, 1) / ARCSEC
        assert r["residual"] == pytest.approx(theory, rel=0.02)


def test_without_carry_the_drift_falls_as_the_cycle_lengthens(fig34):
    nc = fig34[~fig34["carry"] & (fig34["lsb_arcsec"] > 0)]
    for q, g in nc.groupby("lsb_arcsec"):
        g = g.sort_values("cycle_ms")
        d = g["quantization_drift_mean"].to_numpy()
        h = g["cycle_ms"].to_numpy() * 1e-3
        # it is a sawtooth in h (the z reading's rounding error, below) under a falling
        # envelope, so compare the ends and the halves of the range
        assert d[-1] < d[0], q
        assert d[len(d) // 2:].max() <= d[:len(d) // 2].max(), q
        # first-order bound: each reading is off by at most q/2 on each axis
        assert np.all(d <= math.sqrt(3) * q / (2 * h) * 1.05), q
    # a z reading below q/2 is never seen: the whole coning rate Ω(1 - cos θ) is lost
    for q in (1.0, 5.0):
        g = nc[(nc["lsb_arcsec"] == q) & (OMZ * nc["cycle_ms"] * 1e-3 < q / 2)]
        assert len(g) >= 3
        np.testing.assert_allclose(g["quantization_drift_mean"], OMZ, rtol=0.1)
    # with big transverse increments the drift is the z rounding error per second
    fine = nc[nc["increment_arcsec"] > 50 * nc["lsb_arcsec"]]
    h = fine["cycle_ms"] * 1e-3
    q = fine["lsb_arcsec"]
    law = np.abs(OMZ * h - q * np.rint(OMZ * h / q)) / h
    big = law > 0.05
    assert big.sum() >= 4
    np.testing.assert_allclose(fine["quantization_drift_mean"][big], law[big], rtol=0.1)


def test_with_carry_the_drift_is_bounded_and_small(fig34):
    c = fig34[fig34["carry"] & (fig34["lsb_arcsec"] > 0)]
    duration = 10.0
    # the attitude error stays within the bounded angle error (≈ √3 q/2): a fitted
    # slope over the run cannot exceed about 6 × that / duration
    bound = 6 * math.sqrt(3) * c["lsb_arcsec"] / 2 / duration
    assert np.all(c["quantization_drift_max"] < bound)
    nc = fig34[~fig34["carry"] & (fig34["lsb_arcsec"] == 1.0) & (fig34["cycle_ms"] == 1.0)]
    wc = c[(c["lsb_arcsec"] == 1.0) & (c["cycle_ms"] == 1.0)]
    assert wc["drift_mean"].iloc[0] < 1e-3 * nc["drift_mean"].iloc[0]


def test_monte_carlo_is_reproducible_and_seeded():
    kw = dict(lsbs_arcsec=(1.0,), cycles_ms=(2.0,), periods=4, runs=3, carry=(True,),
              progress=False)
    a, _ = quantization_drift(workers=1, seed=5, **kw)
    b, _ = quantization_drift(workers=2, seed=5, **kw)
    pd.testing.assert_frame_equal(a, b)
    assert a["drift"].nunique() == 3
    one = quantization_drift_case(1.0, 2e-3, periods=4, seed=int(a["seed"].iloc[1]))
    assert one["drift"] == a["drift"].iloc[1]
    with pytest.raises(ValueError):
        quantization_drift_case(1.0, -1.0)
    with pytest.raises(ValueError):
        quantization_drift(lsbs_arcsec=(-1.0,), progress=False)


def test_study_and_command():
    import json

    import typer
    from typer.testing import CliRunner

    from strapdown.cli.study import register
    app = typer.Typer()
    study = typer.Typer()
    app.add_typer(study, name="study")
    register(study)
    res = CliRunner().invoke(app, ["study", "quantization", "--lsbs", "0,1", "--cycles",
                                   "1,10", "--periods", "3", "--runs", "2", "--workers", "1",
                                   "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    rows = out["fig_3_4"]
    assert len(rows) == 8 and out["resolution"]["cycles_ms"] == [1.0, 10.0]
    res = CliRunner().invoke(app, ["study", "quantization", "--carry", "maybe"])
    assert res.exit_code == 2 and "--carry" in res.output
