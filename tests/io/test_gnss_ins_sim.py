"""gnss-ins-sim motion definitions -> scenario documents, simulated through Scenario."""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown import earth
from strapdown.errors import InputError
from strapdown.io.gnss_ins_sim import read_motion_def
from strapdown.workflows.simulate import Scenario

HEAD = ("ini lat (deg),ini lon (deg),ini alt (m),ini vx_body (m/s),ini vy_body (m/s),"
        "ini vz_body (m/s),ini yaw (deg),ini pitch (deg),ini roll (deg)\n")
CMD = ("command type,yaw (deg),pitch (deg),roll (deg),vx_body (m/s),vy_body (m/s),"
       "vz_body (m/s),command duration (s),GPS visibility\n")
MOTION = HEAD + "32,120,100,0,0,0,0,0,0\n" + CMD + """\
1,0,0,0,0,0,0,10,1
1,0,0,0,2,0,0,10,1
1,9,0,0,0,0,0,10,1
3,0,5,0,0,0,0,5,1
1,0,0,0,0,0,0,20,0
5,0,-5,0,20,0,0,5,0
2,90,0,0,20,0,0,10,1
3,0,0,20,0,0,0,2,1
1,0,0,0,0,0,0,3,1
4,90,0,0,0,0,0,2,1
"""


def write(tmp_path, text, name="motion_def.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_acceleration_turn_climb_end_state(tmp_path):
    doc = read_motion_def(write(tmp_path, MOTION), gnss={"rate": "1 Hz"})
    types = [s["type"] for s in doc["trajectory"]["segments"]]
    assert types == ["hold", "accelerate", "turn", "climb", "cruise", "roll"]
    assert doc["gnss"]["outages"] == [["35.0 s", "60.0 s"]]
    sc = Scenario(doc, "motion_def.csv")
    prof = sc.profile
    assert prof.duration == pytest.approx(77.0, abs=1e-9)
    t = np.array([0.0, 20.0, 30.0, 60.0, 70.0, 73.5, 77.0])
    tr = prof.trajectory(t)
    r_m, r_n = earth.radii_of_curvature(math.radians(32.0))
    north = np.radians(tr["lat"] - 32.0) * (r_m + tr["alt"])
    east = np.radians(tr["lon"] - 120.0) * (r_n + tr["alt"]) * np.cos(np.radians(tr["lat"]))
    # straight acceleration 0 -> 20 m/s in 10 s: 100 m north, like a constant 2 m/s^2
    assert north.iloc[1] == pytest.approx(100.0, abs=1e-4) and abs(east.iloc[1]) < 1e-6
    assert tr["VN"].iloc[1] == pytest.approx(20.0, abs=1e-9)
    # level turn of 90 deg to the right in 10 s: heading 90, speed unchanged
    assert tr["heading"].iloc[2] == pytest.approx(90.0, abs=1e-9)
    assert tr["VE"].iloc[2] == pytest.approx(20.0, abs=1e-9)
    assert tr["alt"].iloc[2] == pytest.approx(100.0, abs=1e-9)
    # climb: pitch 0 -> 5 deg in 5 s, 20 s at 5 deg, back in 5 s, at 20 m/s along the body
    th = math.radians(5.0)
    dh = 2 * 20.0 * 5.0 * (1 - math.cos(th)) / th + 20.0 * 20.0 * math.sin(th)
    assert tr["alt"].iloc[3] - 100.0 == pytest.approx(dh, abs=1e-6)
    assert tr["VD"].iloc[3] == pytest.approx(0.0, abs=1e-9)
    # cruise and roll manoeuvre east at 20 m/s: 20 m per second, heading kept
    assert east.iloc[6] - east.iloc[3] == pytest.approx(20.0 * 17.0, rel=1e-6)
    assert tr["roll"].iloc[5] == pytest.approx(20.0, abs=1e-9)     # mid roll hold
    assert tr["roll"].iloc[6] == pytest.approx(0.0, abs=1e-9)
    assert tr["heading"].iloc[6] == pytest.approx(90.0, abs=1e-9)
    assert tr["VE"].iloc[6] == pytest.approx(20.0, abs=1e-9)
    assert tr["alt"].iloc[6] == pytest.approx(100.0 + dh, abs=1e-6)


def test_motion_def_without_gnss_has_no_outages(tmp_path):
    doc = read_motion_def(write(tmp_path, MOTION), rate=200.0)
    assert "gnss" not in doc and doc["run"]["rate"] == "200.0 Hz"
    assert doc["trajectory"]["start"]["heading"] == "0.0 deg"


@pytest.mark.parametrize("row, line, match", [
    ("1,0,0,0,2,0,0", 4, r"line 4, column 'command duration \(s\)': 7 fields"),
    ("1,0,0,zero,2,0,0,10,1", 4, r"line 4, column 'roll \(deg\)': not a number: 'zero'"),
    ("7,0,0,0,2,0,0,10,1", 4, r"line 4, column 'command type': command type 7"),
    ("1,1,0,0,2,0,0,10,1", 4, r"line 4, column 'yaw \(deg\)': a yaw and a speed change"),
    ("1,0,1,0,0,0,0,10,1", 4, r"line 4, column 'pitch \(deg\)': pitching at rest"),
])
def test_malformed_one_line(tmp_path, row, line, match):
    p = write(tmp_path, HEAD + "32,120,0,0,0,0,0,0,0\n" + CMD + row + "\n")
    with pytest.raises(InputError, match=match) as e:
        read_motion_def(p)
    assert str(e.value).startswith(str(p)) and "\n" not in str(e.value)


def test_group_not_closed_and_initial_pitch(tmp_path):
    p = write(tmp_path, HEAD + "32,120,0,10,0,0,0,0,0\n" + CMD + "3,0,5,0,0,0,0,5,1\n")
    with pytest.raises(InputError, match=r"line 4.*ends with pitch 5 deg"):
        read_motion_def(p)
    p = write(tmp_path, HEAD + "32,120,0,10,0,0,0,3,0\n" + CMD + "1,0,0,0,0,0,0,5,1\n")
    with pytest.raises(InputError, match=r"line 2, column 'ini pitch \(deg\)'"):
        read_motion_def(p)
