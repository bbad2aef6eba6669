"""Calibration sessions: segments files, validation messages, the six-position + rotation
run on a simulated Ferraris session and on the recorded imucal session."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from strapdown.calibration.model import PARAMETER_NAMES, TriadCalibration
from strapdown.calibration.session import calibrate_session, static_means
from strapdown.calibration.session_segments import Segment, read_segments, validate_segments
from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData
from strapdown.io.imucal import read_calibration_imu, read_session_imu

D2R = math.pi / 180
G0 = 9.81
DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "imucal-session"
CSV = DATA / "example_ferraris_session.csv"
LIST = DATA / "example_ferraris_session_list.json"
need_data = pytest.mark.skipif(not (CSV.exists() and LIST.exists()),
                               reason=f"recorded imucal session not found at {DATA}")

GYRO = TriadCalibration(
    "gyro", np.eye(3) + np.array([[2e-2, 1e-2, -6e-3], [-8e-3, -1.5e-2, 4e-3],
                                  [7e-3, 9e-3, 1e-2]]),
    np.array([0.5, -0.3, 0.1]) * D2R,
    np.array([[0.1, -0.05, 0.02], [0.03, 0.08, -0.04], [-0.06, 0.01, 0.12]]) * D2R / G0)
ACCEL = TriadCalibration(
    "accel", np.eye(3) + np.array([[3e-3, 2e-3, -1e-3], [-1e-3, -4e-3, 1.5e-3],
                                   [2e-3, 1e-3, 5e-3]]), np.array([0.05, -0.08, 0.12]))
ARW = 0.3 * D2R / 60          # rad/s/sqrt(Hz)
VRW = 1e-3                    # m/s^2/sqrt(Hz)


def simulate_session(rng: np.random.Generator, fs: float = 100.0, t_static: float = 15.0,
                     t_rot: float = 4.0, pad: float = 1.0, tilt_rot: float = 0.0):
    """Six statics (x up, x down, ... z down) then three signed full turns about x, y, z
    with that axis up (the imucal layout), full-rate samples; no Earth rate (the session
    neglects it). ``tilt_rot``: tilt [rad] of the y turn's axis toward z (bad data)."""
    dt = 1.0 / fs
    ns, nr, npad = int(t_static * fs), int(t_rot * fs), int(pad * fs)
    w_parts, f_parts, segs, pos = [], [], {}, 0
    gap = np.zeros((npad, 3))
    for name, ax, sgn in (("x_p", 0, 1), ("x_a", 0, -1), ("y_p", 1, 1), ("y_a", 1, -1),
                          ("z_p", 2, 1), ("z_a", 2, -1)):
        f = np.zeros(3)
        f[ax] = sgn * G0
        w_parts += [np.zeros((ns, 3))]
        f_parts += [np.tile(f, (ns, 1))]
        segs[name] = {"start": pos, "end": pos + ns}
        pos += ns
    k = np.arange(nr) + 0.5
    for name, ax, sgn in (("x_rot", 0, -1), ("y_rot", 1, -1), ("z_rot", 2, 1)):
        e = np.zeros(3)
        e[ax] = 1.0
        if name == "y_rot" and tilt_rot:
            e = np.array([0.0, math.cos(tilt_rot), math.sin(tilt_rot)])
        rate = sgn * 2 * np.pi / t_rot * (1 - np.cos(2 * np.pi * k / nr))
        w = np.vstack((gap, rate[:, None] * e, gap))
        f = np.zeros(3)
        f[ax] = G0
        w_parts.append(w)
        f_parts.append(np.tile(f, (len(w), 1)))
        segs[name] = {"start": pos, "end": pos + len(w)}
        pos += len(w)
    w = np.vstack(w_parts)
    f = np.vstack(f_parts)
    gyro = GYRO.apply(w, f) + ARW / math.sqrt(dt) * rng.standard_normal(w.shape)
    accel = ACCEL.apply(f) + VRW / math.sqrt(dt) * rng.standard_normal(f.shape)
    imu = ImuData(t=np.arange(len(w)) * dt, kind="rates", gyro=gyro, accel=accel,
                  source="sim.csv")
    return imu, segs


def _segments(tmp_path: Path, doc) -> list[Segment]:
    p = tmp_path / "segments.json"
    p.write_text(json.dumps(doc))
    return read_segments(p)


@pytest.fixture(scope="module")
def sim():
    return simulate_session(np.random.default_rng(7))


# ----------------------------------------------------------------------------- simulated
def test_simulated_session_recovers_gyro_and_accel_within_3_sigma(sim, tmp_path):
    imu, doc = sim
    cal = calibrate_session(imu, _segments(tmp_path, doc))
    g = cal.gyro
    x = np.r_[g.matrix.ravel(), g.bias, g.g_sensitivity.ravel()]
    t = np.r_[GYRO.matrix.ravel(), GYRO.bias, GYRO.g_sensitivity.ravel()]
    z = (x - t) / np.sqrt(np.diagonal(g.covariance))
    assert np.all(np.abs(z) < 3), dict(zip(PARAMETER_NAMES, z.round(2)))
    a = cal.accel
    za = (np.r_[a.matrix.ravel(), a.bias] - np.r_[ACCEL.matrix.ravel(), ACCEL.bias]) \
        / np.sqrt(np.diagonal(a.covariance))
    assert np.all(np.abs(za) < 3), za.round(2)
    # the K errors themselves are recovered well below their size (2 %)
    assert np.max(np.abs(g.matrix - GYRO.matrix)) < 1e-3


def test_generic_segments_form(sim, tmp_path):
    imu, doc = sim
    generic = [{"name": n, "kind": "rotation" if n.endswith("rot") else "static",
                "start": r["start"], "stop": r["end"]} for n, r in doc.items()]
    generic[0]["orientation"] = "x_up"
    generic[6]["axis"] = "x"
    segs = _segments(tmp_path, generic)
    assert segs[0].up.tolist() == [1, 0, 0] and segs[1].up is None
    cal = calibrate_session(imu, segs)
    ref = calibrate_session(imu, _segments(tmp_path, doc))
    np.testing.assert_allclose(cal.gyro.matrix, ref.gyro.matrix, rtol=0, atol=1e-12)
    # the inferred orientation of x_a (no 'orientation') is x down
    assert static_means(imu, segs)["up"][1].tolist() == [-1, 0, 0]


# ----------------------------------------------------------------------------- bad input
def _check(tmp_path, imu, doc, match):
    segs = _segments(tmp_path, doc)
    with pytest.raises(InputError, match=match) as exc:
        validate_segments(segs, imu)
    assert "segments.json" in str(exc.value)
    return str(exc.value)


def test_range_outside_file(sim, tmp_path):
    imu, doc = sim
    bad = dict(doc, z_rot={"start": doc["z_rot"]["start"], "end": len(imu) + 10})
    msg = _check(tmp_path, imu, bad, "segment 'z_rot': sample range .* outside the IMU data")
    assert f"samples 0..{len(imu)}" in msg


def test_negative_or_empty_range(sim, tmp_path):
    imu, doc = sim
    _check(tmp_path, imu, dict(doc, x_p={"start": -5, "end": 100}), "segment 'x_p'.*outside")
    _check(tmp_path, imu, dict(doc, x_p={"start": 100, "end": 100}), "segment 'x_p'.*empty")


def test_overlapping_segments(sim, tmp_path):
    imu, doc = sim
    bad = dict(doc, x_a={"start": doc["x_p"]["end"] - 50, "end": doc["x_a"]["end"]})
    _check(tmp_path, imu, bad, "segment 'x_a': overlaps segment 'x_p'")


def test_too_short_segment(sim, tmp_path):
    imu, doc = sim
    bad = dict(doc, y_p={"start": doc["y_p"]["start"], "end": doc["y_p"]["start"] + 5})
    _check(tmp_path, imu, bad, r"segment 'y_p': too short: 5 samples .*at least 20")


def test_static_segment_with_motion(sim, tmp_path):
    imu, doc = sim
    # let z_a run into the x rotation (delete the x_rot segment so nothing overlaps)
    bad = {k: v for k, v in doc.items() if k != "x_rot"}
    bad["z_a"] = {"start": doc["z_a"]["start"], "end": doc["x_rot"]["end"]}
    _check(tmp_path, imu, bad, "segment 'z_a': static segment with motion: rate scatter")


def test_static_segment_that_is_a_constant_rate_turn_is_named(sim, tmp_path):
    """Pose y_a (y down) recorded while turning at a constant 30 deg/s about the vertical:
    no scatter, so only its mean rate (bias + 30 deg/s about y, where every other static
    reads the bias) betrays it. The error names y_a -- not the x rotation whose off-axis
    angle the spoiled bias would inflate -- and the turn, 30 deg/s x 15 s = 450 deg."""
    imu, doc = sim
    imu = ImuData(t=imu.t, kind="rates", gyro=imu.gyro.copy(), accel=imu.accel,
                  source=imu.source)
    s, e = doc["y_a"]["start"], doc["y_a"]["end"]
    w = np.zeros((e - s, 3))
    w[:, 1] = 30 * D2R
    f = np.tile([0.0, -G0, 0.0], (e - s, 1))
    imu.gyro[s:e] += GYRO.apply(w, f) - GYRO.apply(np.zeros_like(w), f)
    text = _check(tmp_path, imu, doc, "segment 'y_a': static segment turns at a constant rate")
    turn = float(text.split("it turns by ")[1].split(" deg")[0])
    assert abs(turn - 30 * 15 * GYRO.matrix[1, 1]) < 15     # scale factor, cross-axis: few deg
    assert "x_rot" not in text


def test_static_limits_from_the_data_hand_held(sim, tmp_path):
    """Hand-held poses (1.2 deg/s of tremor on every static) pass with the limit taken from
    the data, fail with the bench limit of 1 deg/s; a turn inside a static still fails,
    and the message says it turns."""
    from dataclasses import replace
    from strapdown.calibration.session_segments import static_limits
    imu, doc = sim
    rng = np.random.default_rng(3)
    segs = _segments(tmp_path, doc)
    tremor = np.zeros_like(imu.gyro)
    for sg in segs:
        if sg.kind == "static":
            tremor[sg.start:sg.stop] = math.radians(1.2) * rng.standard_normal((sg.n, 3))
    shaky = replace(imu, gyro=imu.gyro + tremor)
    lim_g, _ = static_limits(segs, shaky)
    assert math.radians(4.0) < lim_g < math.radians(6.0)      # 4 x the median 1.2 deg/s
    validate_segments(segs, shaky)
    with pytest.raises(InputError, match=r"limit 1\b.*--static-gyro-limit"):
        validate_segments(segs, shaky, static_gyro_std=math.radians(1.0))
    bad = {k: v for k, v in doc.items() if k != "x_rot"}
    bad["z_a"] = {"start": doc["z_a"]["start"], "end": doc["x_rot"]["end"]}
    msg = _check(tmp_path, shaky, bad, "segment 'z_a': static segment with motion")
    assert "turns by 3" in msg                                # the 360 deg x turn


def test_turn_direction_in_the_imucal_form(sim, tmp_path):
    """The imucal segments form may give the signed turn (angle_deg) like the generic one;
    a direction the data contradict is a named error, the right one calibrates."""
    imu, doc = sim
    signs = {"x_rot": -360, "y_rot": -360, "z_rot": 360}      # as simulated
    good = {k: (dict(v, angle_deg=signs[k]) if k in signs else v) for k, v in doc.items()}
    segs = _segments(tmp_path, good)
    assert [math.degrees(s.angle) for s in segs if s.kind == "rotation"] == [-360, -360, 360]
    validate_segments(segs, imu)
    bad = dict(good, z_rot=dict(doc["z_rot"], angle_deg=-360))
    _check(tmp_path, imu, bad, "segment 'z_rot': rotation about z integrates to 36.* the turn "
                               "direction")
    with pytest.raises(InputError, match="'angle_deg' must be a non-zero number"):
        _segments(tmp_path, dict(doc, x_rot=dict(doc["x_rot"], angle_deg=0)))


def test_rotation_not_about_one_axis(tmp_path):
    imu, doc = simulate_session(np.random.default_rng(1), tilt_rot=math.radians(30))
    msg = _check(tmp_path, imu, doc, "segment 'y_rot': rotation not about one axis")
    assert "off-axis" in msg


def test_rotation_not_a_full_turn(sim, tmp_path):
    imu, doc = sim
    r = doc["x_rot"]
    half = {"start": r["start"], "end": (r["start"] + r["end"]) // 2}
    _check(tmp_path, imu, dict(doc, x_rot=half), "segment 'x_rot': rotation about x integrates "
           "to .* expected a full turn")


def test_segments_file_errors(tmp_path):
    p = tmp_path / "segments.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match="segments.json: not valid JSON"):
        read_segments(p)
    with pytest.raises(InputError, match="segment 'w_p': unknown imucal segment name"):
        _segments(tmp_path, {"w_p": {"start": 0, "end": 10}})
    with pytest.raises(InputError, match="segment 'a': 'kind' must be one of"):
        _segments(tmp_path, [{"name": "a", "kind": "moving", "start": 0, "stop": 10}])
    with pytest.raises(InputError, match="segment 'a': 'start' must be an integer"):
        _segments(tmp_path, [{"name": "a", "kind": "static", "start": "x", "stop": 10}])
    with pytest.raises(InputError, match="segment 'a': orientation 'up' not understood"):
        _segments(tmp_path, [{"name": "a", "kind": "static", "start": 0, "stop": 10,
                              "orientation": "up"}])


# ----------------------------------------------------------------------------- recorded
@need_data
def test_x_p_is_x_axis_up():
    imu = read_calibration_imu(CSV)
    assert imu.t[1] - imu.t[0] == pytest.approx(1 / 102.4)
    st = static_means(imu, read_segments(LIST))
    inferred = np.sign(st["accel"][np.arange(6), [0, 0, 1, 1, 2, 2]])
    assert inferred.tolist() == [1, -1, 1, -1, 1, -1]           # x_p: +g on x -> x up


#: Tolerances of the recorded-session checks (module docstring of the CLI workflow):
#: |f| at rest vs g: the site latitude is unknown, g = 9.81 is used; the normal gravity
#: spans 9.780-9.832 m/s^2, so |f| of a correct calibration is within 0.03 of 9.81 plus the
#: position-fit residual (~0.015): tolerance 0.05 m/s^2 (raw errors: 0.13-0.67 m/s^2).
ABS_F_TOL = 0.05
#: Turn angle after calibration: 0.05 deg (raw errors 0.8-12 deg). K is fitted to these
#: turns, so this is an in-sample consistency check of the correction path.
TURN_TOL_DEG = 0.05


@need_data
def test_recorded_session_calibrated_beats_raw():
    from strapdown.workflows.calibrate import session_checks
    imu = read_calibration_imu(CSV)
    segs = read_segments(LIST)
    cal = calibrate_session(imu, segs)
    c = session_checks(imu, segs, cal, 9.81)
    raw_f, cal_f = c["static_abs_f_error_raw_m_s2"], c["static_abs_f_error_calibrated_m_s2"]
    assert np.max(cal_f) < ABS_F_TOL
    assert np.min(raw_f) > 2 * np.max(cal_f)                   # raw is clearly worse
    raw_t, cal_t = c["rotation_angle_error_raw_deg"], c["rotation_angle_error_calibrated_deg"]
    assert np.max(cal_t) < TURN_TOL_DEG
    assert np.min(raw_t) > 10 * TURN_TOL_DEG
    assert np.max(c["rotation_off_axis_calibrated_deg"]) < TURN_TOL_DEG
    # plausible MEMS coefficients: scale factors within 5 %, biases below 1 deg/s
    assert np.all(np.abs(np.diagonal(cal.gyro.matrix) - 1) < 0.05)
    assert np.all(np.abs(cal.gyro.bias) < 1 * D2R)


# ----------------------------------------------------------------------------- issue 15
from strapdown.calibration.session import EARTH_RATE  # noqa: E402
from strapdown.calibration.session_input import read_session  # noqa: E402


def write_annotated(path: Path, restart: bool = False, acc_scale: float = 1.0,
                    gyr_scale: float = 1.0) -> dict:
    """The recorded session in imucal's annotated form (``ferraris_regions_from_df``
    input): ``part, samples, acc_*, gyr_*``, the parts in alphabetical order (as pandas'
    groupby writes them), optionally counters restarting per part and scaled to counts."""
    import pandas as pd
    raw = pd.read_csv(CSV)
    doc = json.loads(LIST.read_text())
    rows = []
    for name in sorted(doc):
        r = doc[name]
        part = raw.iloc[r["start"]:r["end"]].copy()
        part.insert(0, "part", name)
        part["samples"] = np.arange(len(part)) if restart else part["n_samples"]
        rows.append(part)
    df = pd.concat(rows)
    for c in ("acc_x", "acc_y", "acc_z"):
        df[c] = df[c] * acc_scale
    for c in ("gyr_x", "gyr_y", "gyr_z"):
        df[c] = df[c] * gyr_scale
    df[["part", "samples", "acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"]].to_csv(
        path, index=False)
    return doc


@need_data
@pytest.mark.parametrize("restart", [False, True])
def test_annotated_session_segments_from_part_labels(tmp_path, restart):
    p = tmp_path / "annotated.csv"
    doc = write_annotated(p, restart=restart)
    imu, segs = read_session(p, 102.4)
    ref = read_session_imu(CSV)
    by = {s.name: s for s in segs}
    assert sorted(by) == sorted(doc)
    for name, r in doc.items():
        s = by[name]
        assert s.n == r["end"] - r["start"]
        np.testing.assert_array_equal(imu.accel[s.start:s.stop],
                                      ref.accel[r["start"]:r["end"]])
    assert np.all(np.diff(imu.t) > 0)
    if not restart:      # recording order restored from the counter: t = sample / rate
        assert [s.name for s in segs] == list(doc)
        assert imu.t[by["x_a"].start] == pytest.approx(doc["x_a"]["start"] / 102.4)
    cal = calibrate_session(imu, segs, method="pairs")
    cal_ref = calibrate_session(ref, read_segments(LIST), method="pairs")
    np.testing.assert_allclose(cal.accel.matrix, cal_ref.accel.matrix, atol=1e-12)
    np.testing.assert_allclose(cal.gyro.matrix, cal_ref.gyro.matrix, atol=1e-9)


def test_annotated_session_errors(tmp_path):
    p = tmp_path / "a.csv"
    head = "part,samples,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n"
    p.write_text(head + "x_p,0,9.8,0,0,0,0,0\nx_p,1,9.8,0,0,0,0,0\nx_a,5,-9.8,0,0,0,0,0\n"
                 "x_p,2,9.8,0,0,0,0,0\n")
    with pytest.raises(InputError, match=r"a.csv, line 5, column 'part': part 'x_p' appears "
                                         r"in two separate blocks \(lines 2-3"):
        read_session(p)
    p.write_text(head + "x_p,0,9.8,0,0,0,0,0\nw_q,1,9.8,0,0,0,0,0\n")
    with pytest.raises(InputError, match=r"line 3, column 'part': part label 'w_q' not "
                                         "understood"):
        read_session(p)
    p.write_text(head + "x_p,0,9.8,0,0,0,0,0\nx_p,2,9.8,0,0,0,0,0\n")
    with pytest.raises(InputError, match=r"line 3, column 'samples': samples jumps from 0 to "
                                         "2 within part 'x_p'"):
        read_session(p)
    with pytest.raises(InputError, match="--rate"):
        read_session(p, require_rate=True)


def test_earth_rate_removed_with_latitude(sim, tmp_path):
    imu, doc = sim
    lat = 60.0
    w_up = EARTH_RATE * math.sin(math.radians(lat))
    gyro = imu.gyro.copy()
    for name in ("x_p", "x_a", "y_p", "y_a", "z_p", "z_a"):
        r = doc[name]
        up = np.mean(imu.accel[r["start"]:r["end"]], axis=0)
        up = up / np.linalg.norm(up)
        gyro[r["start"]:r["end"]] += GYRO.matrix @ (w_up * up)      # vertical Earth rate
    imu_e = ImuData(t=imu.t, kind="rates", gyro=gyro, accel=imu.accel, source="sim.csv")
    segs = _segments(tmp_path, doc)
    with_lat = calibrate_session(imu_e, segs, lat=lat)
    without = calibrate_session(imu_e, segs)
    base = calibrate_session(imu, segs).gyro.g_sensitivity        # no Earth rate at all
    d_with = np.diagonal(with_lat.gyro.g_sensitivity - base)
    d_without = np.diagonal(without.gyro.g_sensitivity - base)
    # without the latitude the vertical Earth rate goes into diag(G): w_up / g each
    np.testing.assert_allclose(d_without, w_up / G0, rtol=0.05)
    assert np.all(np.abs(d_with) < 0.05 * w_up / G0)
    assert "removed" in with_lat.info["earth_rate"]
