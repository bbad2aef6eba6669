"""Kalman-filter fine alignment on a stationary base (one and two positions).

Truth: exact stationary increments (:class:`strapdown.motion.analytic.Stationary`;
the two-position record adds an exact turn in place,
:func:`strapdown.alignment.fine.two_position_increments`) with the white noise of
the ``stim300`` / ``nav_grade`` presets and random-constant biases drawn from
the filter's own prior (so the filter model is the truth model).

Bounds:
- consistency: over 12 seeds the rms of heading error / filter σ is below 1.5
  (1.0 expected, ±0.2 from 12 samples; measured 1.16 and 1.26 here, 1.2 and 1.06
  over 30 seeds) and every error is within 3.5 σ (the largest |z| of 12 normal
  samples exceeds 3 with 3 % probability; the navigation-grade seed 3 is at 3.19);
- the final heading σ within 15 % of the analytic one-position gyrocompass σ
  ``sqrt(ARW²/T + σ_bg²)/(u cos φ)`` (combined with its tiny accelerometer
  term), which the filter cannot beat in one position (and should not miss by
  more than the information its heading prior adds, ~5 %);
- two positions: the σ of the *east* gyro bias (``sin psi bg_x + cos psi bg_y``
  of the first position) falls below 0.5 of its prior, while in one position
  it stays above 0.9 of it (heading and east bias inseparable; the north bias
  is observable in one position already, through the north tilt drift);
  the σ of both body-axis horizontal biases falls below 0.5 only with two;
- time to a heading σ: between 1.0 and 1.6 times the white-noise
  gyrocompass time ``(ARW / (u cos φ) / σ)²`` (the filter must first learn the
  tilt before it can read its drift; measured 1.33).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.alignment.fine import (fine_alignment, gyrocompass_sigma, time_to_accuracy,
                                      two_position_increments)
from strapdown.errors import InputError
from strapdown.imu import ImuModel
from strapdown.imu.triad import TriadErrors
from strapdown.motion.analytic import ConstantTurn, Stationary

DEG_H = math.radians(1.0) / 3600
RATE = 100.0


def _noise(preset):
    p = ImuModel.from_preset(preset)
    return float(p.gyro.white_noise[0]), float(p.accel.white_noise[0])


CASES = [("stim300", 30.0, 30.0, 300.0, 0.5 * DEG_H, 5e-4),
         ("nav_grade", 50.0, 120.0, 300.0, 0.0035 * DEG_H, 25e-6 * 9.80665)]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_fine_heading_consistent_with_filter_sigma(case):
    preset, lat, psi, T, sbg, sba = case
    arw, vrw = _noise(preset)
    t = np.arange(int(T * RATE) + 1) / RATE
    inc = Stationary.from_deg(lat, 10.0, 100.0, 0.0, 0.0, psi).imu_increments(t).to_numpy()
    z = []
    for seed in range(12):
        rng = np.random.default_rng(seed)
        m = ImuModel(TriadErrors(bias=rng.normal(0, sbg, 3), white_noise=arw),
                     TriadErrors(bias=rng.normal(0, sba, 3), white_noise=vrw), RATE)
        g, a = m.apply(t, inc[:, :3], inc[:, 3:], rng=rng)
        r = fine_alignment(t=t, dtheta=g, dv=a, lat=lat, lon=10.0, alt=100.0, arw=arw, vrw=vrw,
                           gyro_bias_sigma=sbg, accel_bias_sigma=sba)
        e = (r.heading - math.radians(psi) + math.pi) % (2 * math.pi) - math.pi
        z.append(e / r.sigma[2])
    z = np.array(z)
    gc = float(gyrocompass_sigma(T, math.radians(lat), arw, sbg, sba))
    print(f"\n{preset}: heading sigma {math.degrees(r.sigma[2]):.4g} deg, gyrocompass "
          f"{math.degrees(gc):.4g} deg, rms(err/sigma) {np.sqrt(np.mean(z ** 2)):.3f}, "
          f"max {np.abs(z).max():.3f}")
    assert np.abs(z).max() < 3.5
    assert np.sqrt(np.mean(z ** 2)) < 1.5
    assert abs(r.sigma[2] / gc - 1) < 0.15
    # levelling far better than heading; sigma history decreasing overall
    sig = r.extra["sigma"]
    assert sig["heading"].iloc[-1] < 0.5 * sig["heading"].iloc[0]
    assert r.sigma[0] < 0.05 * r.sigma[2]


def test_time_to_accuracy_nav_grade():
    arw, vrw = _noise("nav_grade")
    lat = 45.0
    t = np.arange(int(600 * RATE) + 1) / RATE
    inc = Stationary.from_deg(lat, 0.0, 0.0, 0.0, 0.0, 10.0).imu_increments(t).to_numpy()
    m = ImuModel(TriadErrors(white_noise=arw), TriadErrors(white_noise=vrw), RATE)
    g, a = m.apply(t, inc[:, :3], inc[:, 3:], rng=np.random.default_rng(3))
    acc = math.radians(0.05)
    r = fine_alignment(t=t, dtheta=g, dv=a, lat=lat, arw=arw, vrw=vrw,
                       gyro_bias_sigma=0.001 * DEG_H, accel_bias_sigma=1e-4,
                       heading_accuracy=acc)
    tta = r.extra["time_to_accuracy"]
    # white-noise gyrocompass: T = (ARW / (u cos lat) / acc)^2 ~ 250 s
    expect = (arw / (7.292115e-5 * math.cos(math.radians(lat))) / acc) ** 2
    print(f"\ntime to 0.05 deg: {tta:.1f} s (analytic {expect:.1f} s)")
    assert 1.0 * expect < tta < 1.6 * expect
    assert time_to_accuracy(r.extra["sigma"], 1e-12) == math.inf


def test_two_position_makes_horizontal_gyro_biases_observable():
    preset = "stim300"
    arw, vrw = _noise(preset)
    lat, psi, sbg, sba = 40.0, 20.0, 1.0 * DEG_H, 5e-4
    t, g0, a0, truth = two_position_increments(math.radians(lat), 0.0, 0.0, math.radians(psi),
                                               t_static=300.0, t_turn=10.0, rate=RATE)
    rng = np.random.default_rng(7)
    m = ImuModel(TriadErrors(bias=rng.normal(0, sbg, 3), white_noise=arw),
                 TriadErrors(bias=rng.normal(0, sba, 3), white_noise=vrw), RATE)
    g, a = m.apply(t, g0, a0, rng=rng)
    kw = dict(lat=lat, arw=arw, vrw=vrw, gyro_bias_sigma=sbg, accel_bias_sigma=sba)
    two = fine_alignment(t=t, dtheta=g, dv=a, coarse_duration=60.0, method="two-position",
                         **kw)
    one = fine_alignment(t=t, dtheta=g, dv=a, duration=300.0, **kw)
    s2 = two.extra["sigma"].iloc[-1]
    s1 = one.extra["sigma"].iloc[-1]
    h = np.zeros(15)
    h[9:11] = [math.sin(math.radians(psi)), math.cos(math.radians(psi))]   # east bias, pos. 1
    e1 = math.sqrt(h @ one.extra["covariance"] @ h)
    e2 = math.sqrt(h @ two.extra["covariance"] @ h)
    print(f"\nbg sigma / prior: one position x {s1['bg_x'] / sbg:.3f}, y {s1['bg_y'] / sbg:.3f},"
          f" east {e1 / sbg:.3f}; two positions x {s2['bg_x'] / sbg:.3f}, y "
          f"{s2['bg_y'] / sbg:.3f}, east {e2 / sbg:.3f}; heading sigma "
          f"{math.degrees(s1['heading']):.3f} -> {math.degrees(s2['heading']):.3f} deg")
    assert e1 > 0.9 * sbg and e2 < 0.5 * sbg
    assert max(s1["bg_x"], s1["bg_y"]) > 0.5 * sbg
    assert s2["bg_x"] < 0.5 * sbg and s2["bg_y"] < 0.5 * sbg
    assert s2["heading"] < 0.7 * s1["heading"]
    err = (two.heading - truth["heading"].iloc[-1] + math.pi) % (2 * math.pi) - math.pi
    assert abs(err) < 3 * two.sigma[2]


def test_fine_rejects_bad_input():
    t = np.arange(0, 60.0 + 1e-9, 0.01)
    inc = ConstantTurn.from_deg(45.0, 0.0, 0.0, 0.0, 1.0, 0.0).imu_increments(t).to_numpy()
    with pytest.raises(InputError, match="not stationary"):
        fine_alignment(t=t, dtheta=inc[:, :3], dv=inc[:, 3:], lat=45.0)
    inc = Stationary.from_deg(45.0, 0.0).imu_increments(t).to_numpy()
    with pytest.raises(InputError, match="outside"):
        fine_alignment(t=t, dtheta=inc[:, :3], dv=inc[:, 3:], lat=-91.0)
    with pytest.raises(InputError, match="fewer than 2 updates"):
        fine_alignment(t=t, dtheta=inc[:, :3], dv=inc[:, 3:], lat=45.0, duration=1.5)


# ----------------------------------------------------------------------------- real data
from pathlib import Path  # noqa: E402

_LG = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "psins-lasergyro" \
    / "lasergyro.imu"


@pytest.mark.skipif(not _LG.is_file(), reason=f"psins-lasergyro data set not found at {_LG}")
def test_lasergyro_windows_analytic_vs_fine():
    """Navigation-grade RLG on a vehicle with disturbances, six successive 300 s windows.

    Tolerance: a navigation-grade gyro (ARW ~0.003 deg/sqrt(h)) alone would give a
    gyrocompass heading σ of ~0.05 deg over 300 s at 34.2 deg; the base motion
    ("vehicle with disturbances") dominates, so each method's σ is taken from the
    data (scatter of the block means, :mod:`strapdown.alignment.analytic`) and the
    two headings of a window must agree within 3 hypot(σ_analytic, σ_fine)
    (conservative: both use the same data, their errors are correlated). The quiet
    windows (analytic σ < 1 deg: 600-900 s and 1200-1500 s) must also agree with
    each other within 1 deg and with the file's nominal heading (90.6 deg, "maybe
    inaccurate") within 1 deg; roll and pitch of all windows within 0.2 deg of their
    mean (the log's tilt drifts by ~0.15 deg over the 30 minutes).
    """
    from strapdown.alignment.analytic import analytic_alignment
    from strapdown.io.lasergyro import read_lasergyro

    imu, hdr = read_lasergyro(_LG)
    rows, quiet = [], []
    for w in range(6):
        kw = dict(lat=hdr.lat, alt=hdr.alt, t_start=300.0 * w, duration=300.0)
        a = analytic_alignment(imu, **kw)
        f = fine_alignment(imu, lon=hdr.lon, gyro_bias_sigma=0.01 * DEG_H,
                           accel_bias_sigma=1e-4 * 9.8, **kw)
        d = (f.heading - a.heading + math.pi) % (2 * math.pi) - math.pi
        tol = 3 * math.hypot(a.sigma[2], f.sigma[2])
        rows.append((*a.rph_deg, math.degrees(a.sigma[2]), *f.rph_deg,
                     math.degrees(f.sigma[2]), math.degrees(d)))
        assert abs(d) < tol, (w, math.degrees(d), math.degrees(tol))
        if a.sigma[2] < math.radians(1.0):
            quiet.append(f.rph_deg[2])
    rows = np.array(rows)
    print("\nwindow: analytic roll pitch heading sigma | fine roll pitch heading sigma | diff")
    for w, r in enumerate(rows):
        print(f"{300 * w:5d} s: " + " ".join(f"{v:8.3f}" for v in r))
    print("spread (std) analytic r/p/h:", np.round(rows[:, :3].std(axis=0), 3),
          "fine r/p/h:", np.round(rows[:, 4:7].std(axis=0), 3))
    assert len(quiet) >= 2
    assert np.ptp(quiet) < 1.0
    assert np.all(np.abs(np.array(quiet) - hdr.heading0) < 1.0)
    for col in (0, 1, 4, 5):
        assert np.abs(rows[:, col] - rows[:, col].mean()).max() < 0.2


def test_one_position_fine_checks_the_whole_interval():
    """Quiet for the coarse minute, then a turn: rejected for 'fine', accepted for
    'two-position' (whose turn is intended)."""
    t, g, a, _ = two_position_increments(math.radians(45.0), 0.0, 0.0, 0.0, t_static=90.0,
                                         t_turn=10.0, rate=RATE)
    with pytest.raises(InputError, match="not stationary.*two-position"):
        fine_alignment(t=t, dtheta=g, dv=a, lat=45.0)
    r = fine_alignment(t=t, dtheta=g, dv=a, lat=45.0, method="two-position")
    assert abs((r.heading - math.pi + math.pi) % (2 * math.pi) - math.pi) < 3 * r.sigma[2]
