"""Kingston 2008 real drive, first 15 minutes after the static period (benchmarks/kingston_drive.py).

Truth is the independent SPAN (HG1700 + NovAtel, tightly coupled, post-mission
quality) INSPVA solution, not our own output. Bounds:

- horizontal RMS < 3 m: the loosely coupled solution cannot be worse than the
  GNSS fixes it is aided with; their logged horizontal σ is ~2-3 m per axis
  (median sigma_n 3.0 m, sigma_e 2.0 m) and their actual error against SPAN is
  ~1 m (median, good epochs; see ``strapdown.io.kingston``). 3 m is the σ
  level; a wrong frame, sign or time alignment gives tens of metres.
- vertical RMS < 5 m: median sigma_d ~6 m, the geoid undulation spread 1.8 m.
- heading RMS < 1 deg: initialized from SPAN (σ 0.5 deg assumed in the filter),
  then kept by GNSS velocity (0.1 m/s at 5-15 m/s gives ~0.5 deg per epoch of
  observability in accelerations/turns) and a 3 deg/h gyro bias σ; a 1 deg/h
  unestimated bias over 15 min alone would give 0.25 deg, a wrong gyro sign or
  axis would diverge by degrees within the first turns.
- time alignment of the GNSS updates: with 2-sample attitude updates at 10 Hz
  the navigator is 0.11 s behind the whole-second epochs; the velocity
  innovations regressed on the SPAN acceleration must show an effective lag
  below 0.08 s (when ``integrate`` did not carry the velocity to the epoch the
  fitted lag was 0.12 s and the 60 s outage drift of the whole drive doubled,
  11.4 m against 6.0 m; the residual ~0.04 s is in the data, the same with one
  update per sample).
- outage drift: finite, positive, below 50 m (a tactical INS free for 60 s at
  car dynamics drifts a few metres; a broken mechanization drifts hundreds),
  and larger for 60 s than for 30 s outages (median over the outages).
"""
from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data" / "kingston-2008"

pytestmark = pytest.mark.skipif(not (DATA / "f_w_IMSseconds_dt.mat").is_file(),
                                reason=f"Kingston 2008 data set not found at {DATA}")


def _bench():
    spec = importlib.util.spec_from_file_location("kingston_drive",
                                                  ROOT / "benchmarks" / "kingston_drive.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def result():
    return _bench().run(str(DATA), duration=900.0, with_pyins=False)


def test_aided_accuracy_against_span(result):
    a = result["ours"]["aided"]
    assert a["epochs"] > 700
    assert a["horizontal_rms_m"] < 3.0
    assert a["vertical_rms_m"] < 5.0
    assert a["heading_rms_deg"] < 1.0


def test_initialization_uses_static_interval(result):
    init = result["init"]
    # levelling of the static accelerometer agrees with SPAN's roll/pitch to 0.1 deg
    assert abs(init["levelling_deg"]["roll"] - init["pva0"]["roll"]) < 0.1
    assert abs(init["levelling_deg"]["pitch"] - init["pva0"]["pitch"]) < 0.1


def test_gnss_velocity_time_aligned(result):
    ta = result["ours"]["time_alignment"]
    assert ta["epochs"] > 800
    assert 0.1 < ta["gnss_minus_nav_time_s"] < 0.12       # the gap the extrapolation bridges
    assert abs(ta["velocity_innovation_lag_s"]) < 0.08


def test_outage_drift_finite_and_growing(result):
    d30 = result["ours"]["outage_30s"]["drift"]
    d60 = result["ours"]["outage_60s"]["drift"]
    assert d30["n"] >= 2 and d60["n"] >= 2
    for d in (d30, d60):
        assert math.isfinite(d["median_m"]) and math.isfinite(d["max_m"])
        assert 0.0 < d["median_m"] <= d["max_m"] < 50.0
    assert d60["median_m"] > d30["median_m"]
    assert d60["growth_median_m"] > d30["growth_median_m"]


def test_nhc_with_estimated_mounting_reduces_outage_drift(result):
    """The non-holonomic constraint on the vehicle axes (mounting estimated from our own
    GNSS-aided solution, not from the reference) bridges the 60 s outages better than the
    INS alone (whole drive: median 2.1 m against 6 m)."""
    mount = result["settings"]["vehicle_mounting_deg"]
    assert abs(mount[1]) < 3.0 and abs(mount[2]) < 3.0      # a mounting, not a wrong axis
    d = result["ours"]["outage_60s"]["drift"]["median_m"]
    d_nhc = result["ours_nhc"]["outage_60s"]["drift"]["median_m"]
    assert d_nhc < 0.7 * d, (d_nhc, d)
    assert result["ours_nhc"]["aided"]["vertical_rms_m"] < 1.5 * result["ours"]["aided"][
        "vertical_rms_m"]
