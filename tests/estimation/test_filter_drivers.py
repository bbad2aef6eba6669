"""Every filter of ``integrate``: the numba kernels equal the reference classes.

``IntegrationConfig(engine="kernels")`` (default) drives the filters of
:mod:`strapdown.estimation.fast_filters` / :mod:`.fast_set_membership`;
``engine="python"`` the classes of :mod:`strapdown.estimation.filters`. On a
simulated car drive with GNSS noise, jumps (gated, then recovered by inflation or
reset), the other aids and the optional states, and on the first minutes of the
Kingston 2008 real drive, both give the same solution: positions to 1e-6 m,
every other output to 1e-9 of its scale, the same gate decisions and health.

The set-membership bound is the one exception, held to 1e-8: its shape depends
on the λ that minimises the weighted trace, and at a flat minimum a rounding
difference of 1e-16 in the objective moves the λ of Brent's search by ~1e-8
(sqrt of the machine epsilon), and the shape's entries with it, linearly,
while the trace itself changes only to second order.
"""
from __future__ import annotations

import dataclasses
import importlib.util
import math
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from strapdown.estimation.filter_drivers import ReferenceFilter, make_filter
from strapdown.estimation.integration import FILTERS, IntegrationConfig, integrate
from strapdown.imu import ImuModel, TriadErrors
from strapdown.motion.aiding import simulate_gnss
from strapdown.motion.profile import Profile
from strapdown.motion.segments import Accelerate, Cruise, Hold, Start, Turn

D = math.radians
RATE = 100.0
ROOT = Path(__file__).resolve().parents[2]
KINGSTON = ROOT.parent / "shared" / "data" / "kingston-2008"


@pytest.fixture(scope="module")
def drive():
    segs = [Hold(duration=20.0), Accelerate(speed=15.0, duration=15.0), Cruise(duration=20.0),
            Turn(angle=D(90), radius=100.0), Cruise(duration=20.0),
            Turn(angle=D(-120), radius=60.0), Cruise(duration=20.0)]
    prof = Profile(Start.from_deg(45.0, 7.0, 300.0, 0.0, 30.0), segs, vehicle="car")
    t = prof.t_start + np.arange(int(prof.duration * RATE)) / RATE
    inc = prof.imu_increments(t)
    ideal = (inc[["dtheta_x", "dtheta_y", "dtheta_z"]].to_numpy(),
             inc[["dv_x", "dv_y", "dv_z"]].to_numpy())
    imu = ImuModel(TriadErrors(bias_turn_on=D(1.0) / 3600, white_noise=D(0.15) / 60),
                   TriadErrors(bias_turn_on=7e-3, white_noise=0.07 / 60), RATE)
    g, a = imu.apply(t, *ideal, rng=np.random.default_rng(3))
    truth = prof.trajectory(t[::10])
    gnss = simulate_gnss(truth, {"rate": 1.0, "sigma_horizontal": 1.5, "sigma_vertical": 3.0,
                                 "sigma_velocity": 0.05,
                                 "outliers": {"epochs": [40.0, 41.0, 42.0, 43.0, 44.0, 45.0,
                                                         90.0], "magnitude": 40.0}},
                         np.random.default_rng(4))
    pva = dict(prof.pva(t[0]))
    pva["heading"] += 1.0
    pva["lat"] += 2.0 / 111e3
    baro = pd.DataFrame({"t": truth.index[::10], "alt": truth["alt"].to_numpy()[::10] + 0.5,
                         "sigma_alt": 1.0})
    zupt = pd.DataFrame({"t": np.arange(2.0, 19.0, 0.5)})
    return dict(imu=(t, g, a), gnss=gnss.drop(columns=["outlier"], errors="ignore"), pva=pva,
                baro=baro, zupt=zupt)


def _run(drive, engine, aids=True, **kw):
    cfg = IntegrationConfig(engine=engine, sigma_att=(D(0.5), D(0.5), D(2.0)), **kw)
    extra = dict(baro=drive["baro"], zupt=drive["zupt"]) if aids else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return integrate(drive["imu"], drive["gnss"], drive["pva"], cfg, **extra)


def assert_same_result(a, b, tol=1e-9):
    """Positions to 1e-6 m, quaternions to ``tol`` (unit norm), the other outputs to
    ``tol`` of their column's scale."""
    ea, eb = a.epochs, b.epochs
    assert len(ea) == len(eb) and np.array_equal(ea.index, eb.index)
    r = 6.4e6
    dn = np.radians(ea["lat"].to_numpy() - eb["lat"].to_numpy()) * r
    de = np.radians(ea["lon"].to_numpy() - eb["lon"].to_numpy()) * r
    dh = ea["alt"].to_numpy() - eb["alt"].to_numpy()
    assert np.max(np.abs(np.r_[dn, de, dh])) < 1e-6
    q = ["q_w", "q_x", "q_y", "q_z"]
    assert np.max(np.abs(ea[q].to_numpy() - eb[q].to_numpy())) < tol
    for fa, fb in ((ea[["VN", "VE", "VD"]], eb[["VN", "VE", "VD"]]),
                   (a.sigma, b.sigma), (a.sensor_errors, b.sensor_errors)):
        x, y = fa.to_numpy(), fb.to_numpy()
        scale = np.maximum(np.max(np.abs(x), axis=0), 1e-300)
        assert np.max(np.abs(x - y) / scale) < tol
    ia, ib = a.innovations, b.innovations
    assert list(ia["type"]) == list(ib["type"])
    assert np.array_equal(ia["accepted"].to_numpy(), ib["accepted"].to_numpy())
    na, nb = ia["nis"].to_numpy(), ib["nis"].to_numpy()
    fin = np.isfinite(na)
    assert np.array_equal(fin, np.isfinite(nb))
    np.testing.assert_allclose(nb[fin], na[fin], rtol=1e-6, atol=1e-9)
    assert a.health["status"] == b.health["status"]
    assert list(a.events["action"]) == list(b.events["action"])


@pytest.mark.parametrize("name", FILTERS)
@pytest.mark.parametrize("states", [15, 21])
def test_kernels_equal_reference_classes(drive, name, states):
    ref = _run(drive, "python", filter=name, states=states)
    fast = _run(drive, "kernels", filter=name, states=states)
    assert_same_result(ref, fast, 1e-8 if name == "set-membership" else 1e-9)
    if name != "set-membership":        # the jumps are gated and reported
        assert (~ref.innovations["accepted"]).sum() >= 5


@pytest.mark.parametrize("kw", [dict(filter="adaptive", adaptive_window=0),
                                dict(filter="kf", smooth=True, dt_cov=0.01),
                                dict(filter="adaptive", feedback="open"),
                                dict(filter="jazwinski", misalignment=True,
                                     estimate_lever_arm=True),
                                dict(filter="sequential", gate_probability=None,
                                     nhc=True, estimate_latency=True)])
def test_kernels_equal_reference_variants(drive, kw):
    ref = _run(drive, "python", **kw)
    fast = _run(drive, "kernels", **kw)
    assert_same_result(ref, fast)
    if kw.get("smooth"):
        x, y = ref.smoothed.to_numpy(), fast.smoothed.to_numpy()
        scale = np.maximum(np.max(np.abs(x), axis=0), 1e-300)
        assert np.max(np.abs(x - y) / scale) < 1e-9


def test_comparison_can_fail(drive):
    """The growing mean and the 20-epoch window of the adaptive filter differ beyond the
    tolerance: the comparison detects a different filter."""
    a = _run(drive, "kernels", filter="adaptive", adaptive_window=20)
    b = _run(drive, "kernels", filter="adaptive", adaptive_window=3)
    with pytest.raises(AssertionError):
        assert_same_result(a, b)


def test_make_filter_engines():
    P0 = np.diag(np.arange(1.0, 16.0))
    ref = make_filter("jazwinski", P0, gate_probability=0.99, engine="python")
    assert isinstance(ref, ReferenceFilter) and not ref.inplace
    for name in FILTERS:
        f = make_filter(name, P0, gate_probability=0.99, smf_scale=2.0)
        assert f.x.shape == (15,) and f.P.shape == (15, 15)
        assert f.P.flags.c_contiguous
    with pytest.raises(ValueError, match="engine"):
        make_filter("kf", P0, gate_probability=None, engine="fortran")
    with pytest.raises(ValueError, match="adaptive_window"):
        IntegrationConfig(adaptive_window=-1)


@pytest.mark.skipif(not (KINGSTON / "f_w_IMSseconds_dt.mat").is_file(),
                    reason=f"Kingston 2008 data set not found at {KINGSTON}")
@pytest.mark.parametrize("name", ["kf", "sequential", "adaptive", "jazwinski"])
def test_kernels_equal_reference_on_the_kingston_drive(name):
    spec = importlib.util.spec_from_file_location("kingston_drive",
                                                  ROOT / "benchmarks" / "kingston_drive.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    inp = _kingston_input(mod)
    imu = (inp["t"], inp["dtheta"], inp["dv"])
    g = inp["gnss"].drop(columns=["large_sigma"])
    out = []
    for engine in ("python", "kernels"):
        cfg = dataclasses.replace(mod.config(), filter=name, engine=engine)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out.append(integrate(imu, g, inp["pva0"], cfg))
    assert len(out[0].epochs) > 250
    assert_same_result(*out)


_KINGSTON_CACHE: dict = {}


def _kingston_input(mod):
    if "inp" not in _KINGSTON_CACHE:
        _KINGSTON_CACHE["inp"] = mod.prepare(mod.read_kingston(str(KINGSTON)), 300.0)
    return _KINGSTON_CACHE["inp"]
