"""Chunked IMU reading (:mod:`strapdown.io.imu_stream`) against the whole-file reader."""
from __future__ import annotations

import math

import numpy as np
import pytest

from strapdown.errors import InputError
from strapdown.io.imu_csv import ImuData, write_imu
from strapdown.io.imu_stream import open_imu_stream
from strapdown.io.load import ImuOptions
from strapdown.io.imu_calibrated import read_imu_calibrated


def _file(tmp_path, n=5000, kind="increments"):
    rng = np.random.default_rng(3)
    t = 10.0 + np.arange(n) * 0.005
    g = rng.normal(0, 1e-4, (n, 3))
    a = rng.normal(0, 1e-3, (n, 3)) + [0, 0, -0.049]
    if kind == "rates":
        g, a = g * 200, a * 200
    p = tmp_path / "imu.csv"
    write_imu(ImuData(t=t, kind=kind, gyro=g, accel=a), p)
    return p


@pytest.mark.parametrize("kind", ["increments", "rates"])
@pytest.mark.parametrize("opts", [ImuOptions(), ImuOptions(axes="RFU", mounting="1,2,3"),
                                  ImuOptions(columns="t=t", gyro_unit="deg/s")])
def test_chunks_equal_whole_file(tmp_path, kind, opts):
    p = _file(tmp_path, kind=kind)
    if opts.gyro_unit and kind == "increments":
        opts = ImuOptions(columns="t=t", gyro_unit="deg")
    ref = read_imu_calibrated(p, options=opts)
    s = open_imu_stream(p, opts, prefix=1000, block_bytes=7000)
    parts = list(s.chunks(997))
    assert [c.start for c in parts] == list(range(0, len(ref.t), 997))
    for name, col in (("t", 1), ("gyro", 2), ("accel", 3)):
        got = np.concatenate([c[col] for c in parts])
        assert np.array_equal(got, getattr(ref, name)), name
    assert s.t_last() == ref.t[-1] and s.kind == kind


def test_parquet_batches_equal_whole_file(tmp_path):
    p = _file(tmp_path, kind="rates")
    pq = tmp_path / "imu.parquet"
    read_imu_calibrated(p).to_frame().to_parquet(pq)
    ref = read_imu_calibrated(pq)
    s = open_imu_stream(pq, None, prefix=1000, block_bytes=64 * 700)
    got = np.vstack([c.gyro for c in s.chunks(997)])
    assert np.array_equal(got, ref.gyro) and s.t_last() == ref.t[-1]


def test_increment_unit_check_at_a_block_boundary(tmp_path):
    """The first increment of a later block is checked over its own interval (the
    sample before the block prepended): 1 rad over 5 ms is 200 rad/s > 50 rad/s."""
    p = _file(tmp_path)
    lines = p.read_text().splitlines(keepends=True)
    s = open_imu_stream(p, None, prefix=1000, block_bytes=7000)
    it = s.chunks(10 ** 9)
    # the first line of the third piece: find it from the line map of a clean read
    from strapdown.io import imu_stream as mod
    src = mod._CsvSource(str(p), None, 7000)
    blocks = list(src.blocks())
    first_line = int(blocks[3].lines[0])
    f = lines[first_line - 1].split(",")
    f[1] = "1.0"
    lines[first_line - 1] = ",".join(f)
    p.write_text("".join(lines))
    s = open_imu_stream(p, None, prefix=1000, block_bytes=7000)
    with pytest.raises(InputError) as exc:
        list(s.chunks(997))
    assert f"line {first_line}" in str(exc.value) and "dtheta_x" in str(exc.value)
    del it


def test_first_piece_not_kept_once_served(tmp_path):
    """The stream does not keep the first piece for the whole run: once the chunks
    have moved past it, its arrays are freed (peak memory independent of the record)."""
    import gc
    import weakref
    p = _file(tmp_path, n=5000)
    s = open_imu_stream(p, None, prefix=1000, block_bytes=7000)
    ref = weakref.ref(s.prefix().gyro)
    seen = 0
    for c in s.chunks(300):
        seen += len(c.t)
        del c
        if seen > 2000:
            break
    gc.collect()
    assert ref() is None


class _StandIn:
    """A calibration as the readers see it (duck-typed, no TOML): a scale and an offset on
    rates, a bias times the interval on increments (row 0 unchanged)."""

    bias = np.array([1e-3, -2e-3, 3e-3])

    def correct_rates(self, gyro, accel):
        return 2.0 * gyro + self.bias, accel - self.bias

    def correct_increments(self, t, gyro, accel):
        dt = np.r_[0.0, np.diff(t)][:, None]
        return gyro - self.bias * dt, accel + self.bias * dt


@pytest.mark.parametrize("kind", ["increments", "rates"])
def test_loaded_calibration_applied_per_piece(tmp_path, kind):
    """The calibration is a loaded object; streamed in pieces (its previous sample
    prepended) and read whole it gives the correction of the raw record."""
    p = _file(tmp_path, kind=kind)
    raw = read_imu_calibrated(p)
    if kind == "rates":
        gyro, accel = 2.0 * raw.gyro + _StandIn.bias, raw.accel - _StandIn.bias
    else:
        dt = np.r_[0.0, np.diff(raw.t)][:, None]
        gyro, accel = raw.gyro - _StandIn.bias * dt, raw.accel + _StandIn.bias * dt
    whole = read_imu_calibrated(p, calibration=_StandIn())
    s = open_imu_stream(p, None, _StandIn(), prefix=1000, block_bytes=7000)
    parts = list(s.chunks(997))
    for got in (whole, ImuData(t=np.concatenate([c.t for c in parts]), kind=kind,
                               gyro=np.vstack([c.gyro for c in parts]),
                               accel=np.vstack([c.accel for c in parts]))):
        np.testing.assert_allclose(got.gyro, gyro, rtol=1e-15, atol=1e-18)
        np.testing.assert_allclose(got.accel, accel, rtol=1e-15, atol=1e-18)


def test_imucal_session_read_whole_with_loaded_calibration(tmp_path):
    p = tmp_path / "s.csv"
    p.write_text("n_samples,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z\n"
                 "0,90,0,0,0,0,9.8\n1,90,0,0,0,0,9.8\n2,90,0,0,0,0,9.8\n")
    s = open_imu_stream(p, None, _StandIn())
    c = s.read_all()
    assert not s.streamed and s.kind == "rates"
    np.testing.assert_allclose(c.t, np.arange(3) / 102.4)
    np.testing.assert_allclose(c.gyro, [[math.pi + 1e-3, -2e-3, 3e-3]] * 3)
    np.testing.assert_allclose(c.accel, [[-1e-3, 2e-3, 9.8 - 3e-3]] * 3)
