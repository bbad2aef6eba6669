"""Streamed ``navigate`` (pure inertial and GNSS-aided): small chunks and blocks give the
bytes of one chunk, and the file equals the in-memory result computed here through
:class:`Navigator` / :func:`integrate` directly (a stationary record: the IMU measures
gravity and the Earth rate at a known place, so the reference does not come from the
streamed code)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from strapdown import earth
from strapdown.errors import InputError
from strapdown.estimation.integration import integrate
from strapdown.io.gnss_csv import write_gnss
from strapdown.io.imu_csv import ImuData, write_imu
from strapdown.io.save import write_solution
from strapdown.io.trajectory_csv import parse_init
from strapdown.mechanization.navigator import (Navigator, NavigatorConfig, prepend_initial,
                                               trajectory_with_initial)
from strapdown.workflows import navigate as nv
from strapdown.workflows.navigate_aided import GIVEN_ATTITUDE_SIGMA, sidecar_paths
from strapdown.workflows.navigate_config import data_integration_config, load_navigate_config
from strapdown.workflows.navigate_gnss import prepare_gnss
from strapdown.workflows.navigate_memory import _merge_epochs, _run_navigate_aided_memory

LAT, LON, ALT = 45.0, 7.0, 300.0
INIT = f"{LAT},{LON},{ALT},0,0,0,0,0,30"


def _record(tmp_path, n=3000, rate=100.0, kind="increments"):
    """Stationary FRD IMU at (LAT, LON, ALT), heading 30 deg (closed form)."""
    lat = math.radians(LAT)
    g = float(np.linalg.norm(earth.gravity_ned(lat, ALT))) if hasattr(earth, "gravity_ned") \
        else 9.80665
    psi = math.radians(30.0)
    w_n = earth.OMEGA_E * np.array([math.cos(lat), 0.0, -math.sin(lat)]) if hasattr(
        earth, "OMEGA_E") else 7.292115e-5 * np.array([math.cos(lat), 0.0, -math.sin(lat)])
    c, s = math.cos(psi), math.sin(psi)
    mat_bn = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    w_b, f_b = mat_bn @ w_n, np.array([0.0, 0.0, -g])
    rng = np.random.default_rng(7)
    t = 1000.0 + np.arange(n) / rate
    dt = 1.0 / rate
    gyro = np.tile(w_b * dt, (n, 1)) + rng.normal(0, 1e-6, (n, 3))
    accel = np.tile(f_b * dt, (n, 1)) + rng.normal(0, 1e-4, (n, 3))
    gyro[0] = accel[0] = 0.0
    if kind == "rates":
        gyro, accel = gyro / dt, accel / dt
        gyro[0], accel[0] = w_b, f_b
    imu = ImuData(t=t, kind=kind, gyro=gyro, accel=accel)
    path = tmp_path / "imu.csv"
    write_imu(imu, path)
    tg = np.arange(math.ceil(t[0]) + 0.5, t[-1], 1.0)
    gnss = pd.DataFrame({"lat": LAT + rng.normal(0, 1e-6, tg.size),
                         "lon": LON + rng.normal(0, 1e-6, tg.size),
                         "alt": ALT + rng.normal(0, 0.5, tg.size),
                         "sigma_n": 1.0, "sigma_e": 1.0, "sigma_d": 2.0},
                        index=pd.Index(tg, name="t"))
    gpath = tmp_path / "gnss.csv"
    write_gnss(gnss, gpath)
    return imu, path, gnss, gpath


@pytest.fixture
def small_blocks(monkeypatch):
    """Prefix of 1000 samples and blocks of ~20 kB: several pieces of every kind."""
    from strapdown.io import imu_stream
    orig = imu_stream.open_imu_stream

    def opened(*a, **k):
        k.setdefault("prefix", 1000)
        k.setdefault("block_bytes", 20_000)
        return orig(*a, **k)

    monkeypatch.setattr(imu_stream, "open_imu_stream", opened)


@pytest.mark.parametrize("kind", ["increments", "rates"])
def test_inertial_stream_equals_navigator(tmp_path, small_blocks, kind):
    imu, path, _, _ = _record(tmp_path, kind=kind)
    cfg = NavigatorConfig()
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    nv.run_navigate(path, INIT, a, cfg, chunk=997)
    nv.run_navigate(path, INIT, b, cfg, chunk=1 << 20)
    assert a.read_bytes() == b.read_bytes()
    pva = parse_init(INIT)
    rows = Navigator(pva, cfg, kind).process_arrays(imu.t, imu.gyro, imu.accel)
    ref = tmp_path / "ref.csv"
    write_solution(trajectory_with_initial(pva, imu.t[0], rows), ref)
    assert a.read_bytes() == ref.read_bytes()


def test_inertial_parquet_in_and_out(tmp_path, small_blocks):
    imu, path, _, _ = _record(tmp_path)
    pq = tmp_path / "imu.parquet"
    imu.to_frame().to_parquet(pq)
    cfg = NavigatorConfig()
    nv.run_navigate(pq, INIT, tmp_path / "a.parquet", cfg, chunk=997)
    nv.run_navigate(path, INIT, tmp_path / "b.parquet", cfg, chunk=1 << 20)
    assert (tmp_path / "a.parquet").read_bytes() == (tmp_path / "b.parquet").read_bytes()


def test_error_in_a_later_block_names_the_line_and_leaves_nothing(tmp_path, small_blocks):
    _, path, _, _ = _record(tmp_path)
    lines = path.read_text().splitlines(keepends=True)
    bad = 2500                                   # 1-based line, far past the first block
    fields = lines[bad - 1].split(",")
    fields[3] = "abc"
    lines[bad - 1] = ",".join(fields)
    path.write_text("".join(lines))
    out = tmp_path / "out.csv"
    with pytest.raises(InputError) as exc:
        nv.run_navigate(path, INIT, out, NavigatorConfig(), chunk=997)
    assert f"line {bad}" in str(exc.value) and "dtheta_z" in str(exc.value)
    assert list(tmp_path.glob("out*")) == [] and list(tmp_path.glob(".out*")) == []


def test_decreasing_time_across_a_block_boundary(tmp_path, small_blocks):
    imu, _, _, _ = _record(tmp_path)
    t = imu.t.copy()
    t[1800:] -= 0.5                                 # t goes back at sample 1800
    path = tmp_path / "imu2.csv"
    write_imu(ImuData(t=t, kind="increments", gyro=imu.gyro, accel=imu.accel), path)
    with pytest.raises(InputError) as exc:
        nv.run_navigate(path, INIT, tmp_path / "o.csv", NavigatorConfig(), chunk=997)
    assert f"line {1800 + 2}" in str(exc.value)     # header is line 1, sample k: line k + 2
    assert not (tmp_path / "o.csv").exists()


def test_aided_stream_equals_integrate(tmp_path, small_blocks):
    imu, path, gnss, gpath = _record(tmp_path, n=4000)
    table = load_navigate_config(None)[1]
    table.update(gnss_sigma_horizontal=None)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    nv.run_navigate_aided(path, INIT, gpath, a, {}, table, {}, chunk=997)
    nv.run_navigate_aided(path, INIT, gpath, b, {}, table, {}, chunk=1 << 20)
    assert a.read_bytes() == b.read_bytes()
    for k in ("sigma", "innovations", "sensor_errors"):
        assert (tmp_path / f"a_{k}.csv").read_bytes() == (tmp_path / f"b_{k}.csv").read_bytes()
    # the in-memory result, through integrate() on the whole record
    t, dth, dv = imu.increments()
    g, _ = prepare_gnss(gpath, t[0], t[-1], table)
    # the settings from the data come from the prefix (here 1000 samples), by design
    cfg, _ = data_integration_config(t[:1000], dth[:1000], dv[:1000], g, table, {})
    from dataclasses import replace
    cfg = replace(cfg, sigma_att=GIVEN_ATTITUDE_SIGMA)
    pva = parse_init(INIT)
    res = integrate((t, dth, dv), g, pva, cfg)
    traj = _merge_epochs(prepend_initial(pva, t[0], res.trajectory), res.epochs)
    ref = tmp_path / "ref.csv"
    write_solution(traj, ref)
    assert a.read_bytes() == ref.read_bytes()


def test_integrate_stream_equals_integrate(tmp_path):
    """IntegrationRun fed in chunks of 997 (boundaries on and between the GNSS epochs)
    gives every number of integrate() on the whole record."""
    from strapdown.estimation.integration import integrate_stream
    imu, _, gnss, _ = _record(tmp_path, n=4000)
    t, dth, dv = imu.increments()
    pva = parse_init(INIT)
    ref = integrate((t, dth, dv), gnss, pva)
    rows = []
    pieces = ((t[i:i + 997], dth[i:i + 997], dv[i:i + 997]) for i in range(0, len(t), 997))
    res = integrate_stream(pieces, gnss, pva, dt_imu=float(np.median(np.diff(t))),
                           t_end=float(t[-1]), sink=rows.append)
    from strapdown.mechanization.navigator import trajectory_frame
    assert trajectory_frame(np.vstack(rows)).equals(ref.trajectory)
    assert res.epochs.equals(ref.epochs) and res.sigma.equals(ref.sigma)
    assert res.innovations.equals(ref.innovations)


def _aids(tmp_path, imu):
    """Baro heights (2 Hz) and odometer speeds (5 Hz) of the stationary record."""
    rng = np.random.default_rng(11)
    tb = np.arange(math.ceil(imu.t[0]) + 0.25, imu.t[-1], 0.5)
    baro = tmp_path / "baro.csv"
    pd.DataFrame({"t": tb, "alt": ALT + rng.normal(0, 0.3, tb.size)}).to_csv(baro, index=False)
    to = np.arange(math.ceil(imu.t[0]) + 0.1, imu.t[-1], 0.2)
    odo = tmp_path / "odo.csv"
    pd.DataFrame({"t": to, "speed": np.abs(rng.normal(0, 0.01, to.size)),
                  "sigma_speed": 0.05}).to_csv(odo, index=False)
    return baro, odo


def _sidecars(out):
    return {k: p.read_bytes() for k, p in sidecar_paths(out).items() if p.exists()}


@pytest.mark.parametrize("fmt", ["csv", "parquet"])
def test_aided_baro_odometer_stream_equals_memory(tmp_path, monkeypatch, fmt):
    """Aided with baro and odometer, the IMU as CSV or Parquet: chunks of 997 samples
    and blocks of ~20 kB give the bytes (trajectory and every sidecar) of the in-memory
    workflow, which reads the record whole and runs integrate() on it (the record is
    shorter than the first piece, so the data-derived settings are the same)."""
    from strapdown.io import imu_stream
    orig = imu_stream.open_imu_stream
    monkeypatch.setattr(imu_stream, "open_imu_stream",
                        lambda *a, **k: orig(*a, **{"block_bytes": 20_000, **k}))
    imu, path, _, gpath = _record(tmp_path, n=4000)
    if fmt == "parquet":
        path = tmp_path / "imu.parquet"
        imu.to_frame().to_parquet(path)
    baro, odo = _aids(tmp_path, imu)
    table = load_navigate_config(None)[1]
    args = dict(baro_path=baro, odometer_path=odo)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    sa = nv.run_navigate_aided(path, INIT, gpath, a, {}, table, {}, chunk=997, **args)
    _run_navigate_aided_memory(path, INIT, gpath, b, {}, table, {}, **args)
    assert sa["baro_epochs_used"] > 0 and sa["odometer_epochs_used"] > 0
    assert sa["measurements"]["by_type"].keys() >= {"gnss_pos", "baro", "odometer"}
    assert a.read_bytes() == b.read_bytes()
    side_a, side_b = _sidecars(a), _sidecars(b)
    assert side_a.keys() == side_b.keys() and side_a == side_b


def test_gap_after_the_first_piece_counts_up_to_its_block(tmp_path, small_blocks):
    """A gap past the first piece: the message counts the gaps up to the end of the
    block read (not "in the file": the lines after it are unread); a record that is
    one piece says "in the file", as the in-memory reader does."""
    imu, _, _, _ = _record(tmp_path)
    t = imu.t.copy()
    t[2000:] += 0.5                                  # one gap, then two more later
    t[2700:] += 0.5
    t[2900:] += 0.5
    path = tmp_path / "gap.csv"
    write_imu(ImuData(t=t, kind="increments", gyro=imu.gyro, accel=imu.accel), path)
    with pytest.raises(InputError) as exc:
        nv.run_navigate(path, INIT, tmp_path / "o.csv", NavigatorConfig(), chunk=997)
    msg = str(exc.value)
    assert f"line {2000 + 2}" in msg and "the file)" not in msg
    # blocks of ~20 kB hold ~130 lines: the block with line 2002 ends before line 2702
    end = int(msg.split("gap up to line ")[1].split(",")[0])
    assert 2002 <= end < 2702 and msg.count(" gap ") == 1
    # a gap in the first piece (1000 samples) of a longer record: not "in the file"
    t2 = imu.t.copy()
    t2[500:] += 0.5
    t2[2700:] += 0.5
    path2 = tmp_path / "gap2.csv"
    write_imu(ImuData(t=t2, kind="increments", gyro=imu.gyro, accel=imu.accel), path2)
    with pytest.raises(InputError) as exc:
        nv.run_navigate(path2, INIT, tmp_path / "o.csv", NavigatorConfig(), chunk=997)
    assert f"line {500 + 2}" in str(exc.value)
    assert "(1 gap up to line 1001, where this block" in str(exc.value)
    # the whole record in the first piece: every gap of the file counted
    from strapdown.io import imu_stream
    s = imu_stream.open_imu_stream(path, None, prefix=10 ** 6)
    with pytest.raises(InputError) as exc:
        s.prefix()
    assert "(3 gaps in the file)" in str(exc.value)


def test_aided_stream_sidecars_written_as_it_goes(tmp_path, monkeypatch):
    """GNSS with outliers (rejected fixes), baro and odometer, chunks of 997 samples:
    the per-epoch stores of the run are drained after every chunk (they never hold more
    than a chunk's epochs: memory flat in the record), the sidecars are the bytes of the
    in-memory workflow, and the summary's health, counts and final σ are its values."""
    from strapdown.estimation import pipeline
    from strapdown.io import imu_stream
    orig = imu_stream.open_imu_stream
    monkeypatch.setattr(imu_stream, "open_imu_stream",
                        lambda *a, **k: orig(*a, **{"block_bytes": 20_000, **k}))
    imu, path, gnss, _ = _record(tmp_path, n=6000)
    bad = gnss.copy()
    m_deg = 111_000.0
    bad.iloc[10:40:6, bad.columns.get_loc("lat")] += 60.0 / m_deg   # 60 m jumps: gated
    gpath = tmp_path / "gnss_bad.csv"
    write_gnss(bad, gpath)
    baro, odo = _aids(tmp_path, imu)
    held = []
    feed = pipeline.IntegrationRun.feed

    def watched(self, *a):
        held.append(len(self.innov) + len(self.ep_rows) + len(self.rejected))
        return feed(self, *a)

    monkeypatch.setattr(pipeline.IntegrationRun, "feed", watched)
    table = load_navigate_config(None)[1]
    args = dict(baro_path=baro, odometer_path=odo)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    sa = nv.run_navigate_aided(path, INIT, gpath, a, {}, table, {}, chunk=997, **args)
    n_stream_feeds = len(held)
    sb = _run_navigate_aided_memory(path, INIT, gpath, b, {}, table, {}, **args)
    # ~10 s of data a chunk: at most a chunk's updates (GNSS 1, baro 2, odometer 5 Hz)
    n_upd = sb["measurements"]["accepted"] + sb["measurements"]["rejected"]
    assert n_stream_feeds >= 5 and max(held[:n_stream_feeds]) <= 10 * 8 + 20 < n_upd / 3
    side_a, side_b = _sidecars(a), _sidecars(b)
    assert a.read_bytes() == b.read_bytes()
    assert side_a.keys() == side_b.keys() and side_a == side_b
    n_rej = side_a["rejected"].count(b"\n") - 1
    assert n_rej >= 3 and sa["measurements"]["rejected"] == n_rej
    assert side_a["innovations"].count(b"\n") - 1 == n_upd
    for key in ("measurements", "final_sigma", "health", "final"):
        assert sa[key] == sb[key], key


def test_table_stream_equals_write_csv_atomic(tmp_path):
    """Pieces of a frame with a text column, integers, booleans, NaN, -0.0 and
    infinities give the bytes the whole-frame writer (Python ``%.17g`` formatting for
    this few rows) gives; an aborted stream leaves nothing."""
    from strapdown.io._csv_write import write_csv_atomic
    from strapdown.io.save_stream import TableStream
    rng = np.random.default_rng(5)
    n = 300
    x = rng.normal(0, 1e3, n)
    x[[3, 7, 11]] = [np.nan, -0.0, np.inf]
    frame = pd.DataFrame({"t": np.arange(n) * 0.1, "type": rng.choice(["gnss_pos", "baro",
                                                                        'a "q", b'], n),
                          "row": np.arange(n, dtype=np.int64) - 5, "ok": x > 0, "x": x})
    ref = tmp_path / "ref.csv"
    write_csv_atomic(frame, ref, "%.17g")
    got = tmp_path / "got.csv"
    with TableStream(got, frame.columns) as s:
        for lo, hi in ((0, 1), (1, 1), (1, 137), (137, n)):
            s.write(frame.iloc[lo:hi])
    assert got.read_bytes() == ref.read_bytes()
    empty = tmp_path / "empty.csv"
    TableStream(empty, frame.columns).close()
    write_csv_atomic(frame.iloc[:0], ref, "%.17g")
    assert empty.read_bytes() == ref.read_bytes()
    gone = tmp_path / "gone.csv"
    with pytest.raises(RuntimeError):
        with TableStream(gone, frame.columns) as s:
            s.write(frame)
            raise RuntimeError("later failure")
    assert list(tmp_path.glob("*gone*")) == []


def test_aided_run_does_not_import_scipy_signal(tmp_path):
    """A streamed aided run that chooses the sensor class from a static start (the
    preset models, some with a Butterworth bandwidth) imports none of scipy.signal,
    stats, interpolate (tens of MB of the run's floor)."""
    import subprocess
    import sys
    imu, path, _, gpath = _record(tmp_path, n=4000)
    code = ("import sys; from strapdown.workflows import navigate as nv; "
            "from strapdown.workflows.navigate_config import load_navigate_config; "
            "t = load_navigate_config(None)[1]; "
            f"s = nv.run_navigate_aided({str(path)!r}, {INIT!r}, {str(gpath)!r}, "
            f"{str(tmp_path / 'o.csv')!r}, {{}}, t, {{}}); "
            "print(sorted(m for m in ('scipy.signal', 'scipy.stats', 'scipy.interpolate') "
            "if m in sys.modules)); print(s['sensor'])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.splitlines()
    assert out[0] == "[]", out
    assert "class" in out[1], out


def test_inertial_solution_leaving_the_envelope_fails(tmp_path):
    """An unaided run that ends 69 km below the ellipsoid is judged failed (warning, exit
    3; --allow-degraded exits 0), not reported as a result: a stationary IMU navigated
    from a heading 90 deg off leaves the envelope of real vehicles (|h| <= 100 km,
    speed <= 2 km/s) within minutes -- the drift of an unaided INS, in closed form the
    tilt error g * dpsi * w_ie * cos(lat) * t^2 / 2 growing into the vertical channel."""
    from typer.testing import CliRunner

    from strapdown.cli import app
    from strapdown.io.imu_csv import write_imu
    from strapdown.motion.analytic import Stationary
    motion = Stationary.from_deg(45.0, 30.0, 100.0, 0.0, 0.0, 0.0)
    t = np.arange(0, 1800.0 + 1e-9, 0.05)
    write_imu(motion.imu_increments(t), tmp_path / "imu.csv")
    args = ["navigate", "--imu", str(tmp_path / "imu.csv"), "--out", str(tmp_path / "o.csv"),
            "--init", "45,30,100,0,0,0,0,0,90"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 3, res.output
    assert "left the plausible envelope" in res.stderr
    res = CliRunner().invoke(app, args + ["--allow-degraded"])
    assert res.exit_code == 0, res.output
    # a good --init: the same record stays inside and exits 0 without a warning
    res = CliRunner().invoke(app, args[:-1] + ["45,30,100,0,0,0,0,0,0"])
    assert res.exit_code == 0 and "warning" not in res.stderr, res.output
