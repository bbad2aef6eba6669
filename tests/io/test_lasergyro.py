"""PSINS text IMU reader (``psins-lasergyro`` data set; skipped where absent)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.lasergyro import read_lasergyro, read_psins_imu

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT.parent / "shared" / "data" / "psins-lasergyro" / "lasergyro.imu"
needs_data = pytest.mark.skipif(not DATA.is_file(),
                                reason=f"psins-lasergyro data set not found at {DATA}")

HEADER = """% PSINS-format SIMU log file.
% 1st line: [pitch0, roll0, yaw0, VE0, VN0, VU0]
% 2nd line: [lat0, lon0, h0, t0, ts(ms), g]
% 3rd line: [gf_x, gf_y, gf_z, af_x, af_y, af_z]

0.0 0.0 -90.6 0 0 0
34.2 108.9 380.0 0.0 10.0 9.78
0.1 0.1 0.1 125 125 125
"""


def _write(tmp_path, body, header=HEADER):
    p = tmp_path / "x.imu"
    p.write_text(header + body)
    return p


def test_synthetic_file_units_and_axes(tmp_path):
    # gyro x (right) 10 counts, accel z (up) 80 counts per 10 ms
    p = _write(tmp_path, "10 0 0 0 0 80\n10 0 0 0 0 80\n0 20 0 0 0 80\n")
    imu, hdr = read_psins_imu(p)
    assert imu.kind == "increments" and len(imu) == 4
    assert np.allclose(imu.t, [0.0, 0.01, 0.02, 0.03])
    assert np.allclose(imu.gyro[0], 0) and np.allclose(imu.accel[0], 0)
    arcsec = math.pi / 180 / 3600
    # sensor x = right -> FRD y; sensor y = forward -> FRD x; z up -> -z down
    assert np.allclose(imu.gyro[1], [0.0, 1.0 * arcsec, 0.0])
    assert np.allclose(imu.gyro[3], [2.0 * arcsec, 0.0, 0.0])
    assert np.allclose(imu.accel[1], [0.0, 0.0, -80 * 125e-6 * 9.78])
    assert hdr.heading0 == pytest.approx(90.6) and hdr.lat == pytest.approx(34.2)
    assert hdr.dt == pytest.approx(0.01)


@pytest.mark.parametrize("body, header, match, row", [
    ("1 2 3 4 5\n", HEADER, "six integer counts", 9),
    ("1 2 3 4 5 6\n1 2 x 4 5 6\n", HEADER, "six integer counts", 10),
    ("1 2 3 4 5 6.5\n1 2 3 4 5 6\n", HEADER, "integers", 9),
    ("", HEADER, "no data rows", None),
    ("1 2 3 4 5 6\n", HEADER.replace("34.2 108.9", "134.2 108.9"), "latitude", 7),
    ("1 2 3 4 5 6\n", HEADER.replace("0.0 10.0 9.78", "0.0 0.0 9.78"), "sampling interval", 7),
    ("1 2 3 4 5 6\n", HEADER.replace("0.1 0.1 0.1 125", "0.1 0.1 125"), "expected 6 numbers", 8),
    ("1 2 3 4 5 6\n", HEADER.replace("%", "#"), "not a PSINS", 1),
])
def test_bad_files_name_the_line(tmp_path, body, header, match, row):
    p = _write(tmp_path, body, header)
    with pytest.raises(InputError, match=match) as exc:
        read_psins_imu(p)
    assert str(p) in str(exc.value)
    if row is not None:
        assert f"line {row}" in str(exc.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        read_psins_imu(tmp_path / "none.imu")


@needs_data
def test_real_file_header_and_statics():
    imu, hdr = read_lasergyro(DATA)
    assert len(imu) == 184_719 and imu.t[-1] == pytest.approx(1847.18)   # 184,718 rows + t0
    assert hdr.lat == pytest.approx(34.246048) and hdr.alt == pytest.approx(380.0)
    T = imu.t[-1] - imu.t[0]
    w = imu.gyro[1:].sum(axis=0) / T
    f = imu.accel[1:].sum(axis=0) / T
    # at rest: |f| = local gravity to 0.1 %, |w| = Earth rate to 2 %, vertical
    # rate u sin(lat) downwards (FRD z) -> the axis conversion is right
    assert np.linalg.norm(f) == pytest.approx(9.7955, rel=1e-3)
    assert f[2] < -9.7
    assert np.linalg.norm(w) == pytest.approx(7.292115e-5, rel=0.02)
    assert w[2] == pytest.approx(-7.292115e-5 * math.sin(math.radians(hdr.lat)), rel=0.02)
