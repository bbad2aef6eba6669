"""UBX ESF-RAW / ESF-MEAS reader: generated streams (pyubx2 frames), the walk log (none)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from strapdown.errors import InputError

pyubx2 = pytest.importorskip("pyubx2", reason="pyubx2 not installed (extra 'ubx')")

from strapdown.io.ubx_esf import read_ubx_imu  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
WALK = ROOT.parent / "shared" / "data" / "rtklib-walk"


def pvt(itow_ms):
    """A NAV-PVT frame: other messages in the stream are skipped."""
    return pyubx2.UBXMessage(
        "NAV", "NAV-PVT", pyubx2.GET, iTOW=itow_ms, year=2025, month=8, day=28, hour=17,
        min=30, second=int(itow_ms / 1000) % 60, validDate=1, validTime=1, fixType=3,
        gnssFixOk=1, numSV=12, lon=-105.0, lat=40.0, height=1580000, hMSL=1601000,
        hAcc=1414, vAcc=2000, velN=1000, velE=-500, velD=100, sAcc=173, pDOP=1.2).serialize()



def esf_word(typ, value):
    return ((typ & 0xFF) << 24) | (value & 0xFFFFFF)


def esf_raw(tag, values):
    """ESF-RAW with one (data, sTtag) pair per (type, raw value)."""
    payload = b"\0" * 4 + b"".join(esf_word(t, v).to_bytes(4, "little") + tag.to_bytes(4, "little")
                                   for t, v in values)
    return pyubx2.UBXMessage("ESF", "ESF-RAW", pyubx2.GET, payload=payload).serialize()


def esf_meas(tag, values):
    payload = (tag.to_bytes(4, "little") + (len(values) << 11).to_bytes(2, "little")
               + b"\0\0" + b"".join(esf_word(t, v).to_bytes(4, "little") for t, v in values))
    return pyubx2.UBXMessage("ESF", "ESF-MEAS", pyubx2.GET, payload=payload).serialize()


# gyro x, y, z = +1, -2, 0.5 deg/s (2^-12 deg/s per count); accel = 1, 0, -9.8 m/s^2 (2^-10)
SAMPLE = [(14, 4096), (13, -8192), (5, 2048), (16, 1024), (17, 0), (18, round(-9.8 * 1024)),
          (12, 2500)]


def test_esf_raw_scaling_wrap_and_axes(tmp_path):
    start = 2 ** 32 - 25                                      # the 32-bit ms tag wraps
    frames = [esf_raw((start + 10 * k) % 2 ** 32, SAMPLE) for k in range(8)]
    p = tmp_path / "imu.ubx"
    p.write_bytes(frames[0] + pvt(408640000) + b"".join(frames[1:]))
    imu = read_ubx_imu(p)
    assert imu.kind == "rates" and len(imu) == 8
    assert np.allclose(imu.t, 0.01 * np.arange(8), rtol=0, atol=1e-12)
    assert np.allclose(imu.gyro[0], np.radians([1.0, -2.0, 0.5]), rtol=0, atol=1e-15)
    assert np.allclose(imu.accel[0], [1.0, 0.0, round(-9.8 * 1024) / 1024], rtol=0, atol=1e-15)
    flu = read_ubx_imu(p, imu_axes="FLU")                     # y left -> right, z up -> down
    assert np.allclose(flu.gyro[0], np.radians([1.0, 2.0, -0.5]))
    assert flu.imu_axes == "FLU"


def test_esf_incomplete_epoch_meas_and_errors(tmp_path):
    p = tmp_path / "m.ubx"
    p.write_bytes(b"".join(esf_meas(1000 + 10 * k, SAMPLE if k != 2 else SAMPLE[:4])
                           for k in range(5)))
    with pytest.warns(UserWarning, match="1 epochs with a gyro/accel type missing"):
        imu = read_ubx_imu(p, allow_gaps=True)
    assert len(imu) == 4 and np.allclose(imu.t, [0.0, 0.01, 0.03, 0.04])
    assert np.allclose(imu.gaps, [[0.01, 0.03]])
    with pytest.warns(UserWarning), pytest.raises(InputError, match=r"time gap .* allow_gaps"):
        read_ubx_imu(p)
    p.write_bytes(esf_raw(1000, SAMPLE) + esf_raw(1010, SAMPLE)[:20])
    with pytest.raises(InputError, match=r"truncated file: the UBX frame at byte offset \d+"):
        read_ubx_imu(p)
    p.write_bytes(esf_raw(1000, SAMPLE) + esf_raw(990, SAMPLE))
    with pytest.raises(InputError, match=r"ESF-RAW message 2 \(byte offset \d+\): sensor time "
                                         r"tag does not increase"):
        read_ubx_imu(p)
    p.write_bytes(pvt(408640000))
    with pytest.raises(InputError, match="no UBX ESF-MEAS message with IMU data"):
        read_ubx_imu(p)


@pytest.mark.skipif(not (WALK / "gnss_1730.ubx").is_file(),
                    reason=f"rtklib-walk data set not found at {WALK}")
def test_walk_has_no_esf():
    with pytest.raises(InputError, match=r"gnss_1730\.ubx: no UBX ESF-MEAS message"):
        read_ubx_imu(WALK / "gnss_1730.ubx")
