"""Tests of strapdown.calibration.static_detect on simulated hand-held sessions."""
import numpy as np
import pytest
from handheld import simulate

from strapdown.calibration.static_detect import detect_static_intervals
from strapdown.errors import InputError


def _match(intervals, poses):
    """Index of the true pose holding each detected interval (>= 90 % inside), or -1."""
    out = []
    for t0, t1, _, _ in intervals:
        inside = [min(t1, b) - max(t0, a) for a, b in poses]
        j = int(np.argmax(inside))
        out.append(j if inside[j] >= 0.9 * (t1 - t0) else -1)
    return out


@pytest.mark.parametrize("seed", range(6))
def test_every_pose_found_no_false(seed):
    s = simulate(seed, n_poses=16)
    det = detect_static_intervals(s.t, s.gyro, s.accel)
    m = _match(det.intervals, s.poses)
    assert m == list(range(len(s.poses)))                  # one per pose, in order
    cover = [(b - a) / (e - c) for (a, b, _, _), (c, e) in zip(det.intervals, s.poses)]
    assert min(cover[1:]) > 0.7                             # most of each pose kept
    assert det.init_static[1] > 25.0                        # the 30 s initial interval
    # the data-driven gyro limit is above the 1-2 deg/s hand tremor, not a fixed 1 deg/s
    assert np.rad2deg(det.limits["gyro_scatter"]) > 1.0
    tab = det.table
    assert {"start", "end", "duration", "samples", "mean_f", "accel_std_x", "gyro_std_z",
            "reason"} <= set(tab.columns)
    assert tab["accepted"].sum() == len(det.intervals)
    d = det.to_dict()
    assert len(d["intervals"]) == len(s.poses)


def test_slow_rotation_is_flagged():
    s = simulate(3, n_poses=12)
    # pose 5 turns slowly about the vertical: accel unchanged, gyro shows it
    a, b = s.poses[5]
    sel = (s.t > a) & (s.t < b)
    up = s.f_true[sel] / np.linalg.norm(s.f_true[sel], axis=1, keepdims=True)
    gyro = s.gyro.copy()
    gyro[sel] += np.deg2rad(3.0) * up
    det = detect_static_intervals(s.t, gyro, s.accel)
    m = _match(det.intervals, s.poses)
    assert 5 not in m and len(m) == len(s.poses) - 1
    rej = det.table[~det.table["accepted"]]
    assert rej["reason"].str.contains("gyro mean rate").any()


def test_fixed_threshold_and_init():
    s = simulate(1, n_poses=12)
    det = detect_static_intervals(s.t, s.gyro, s.accel, init_static=20.0, threshold=8.0)
    assert det.threshold == 8.0 and det.init_static[1] <= 20.0
    assert _match(det.intervals, s.poses) == list(range(len(s.poses)))


def test_no_initial_static():
    s = simulate(1, n_poses=12)
    i = np.searchsorted(s.t, 29.0)
    with pytest.raises(InputError, match="no initial static interval"):
        detect_static_intervals(s.t[i:], s.gyro[i:], s.accel[i:])
