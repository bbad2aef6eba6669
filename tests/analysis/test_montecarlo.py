"""Monte Carlo runner: bit-identical ensembles on every executor, resume after a kill."""
from __future__ import annotations

import functools
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from strapdown.analysis import montecarlo as mc
from strapdown.errors import InputError
from strapdown.workflows.montecarlo import scenario_run

pytest.importorskip("pyarrow")

#: a short scenario (25 s at 100 Hz) so that a run takes ~0.1 s
SHORT = {
    "seed": 3, "name": "short car",
    "run": {"rate": "100 Hz"},
    "trajectory": {"vehicle": "car",
                   "start": {"lat": "50 deg", "lon": "30 deg", "alt": "150 m", "heading": "0 deg"},
                   "segments": [{"type": "hold", "duration": "10 s"},
                                {"type": "accelerate", "speed": "10 m/s", "duration": "15 s"}]},
    "imu": {"preset": "stim300", "gyro": {"bandwidth": False}, "accel": {"bandwidth": False}},
    "gnss": {"rate": "1 Hz", "sigma_horizontal": "1.5 m", "sigma_vertical": "3 m",
             "sigma_velocity": "0.05 m/s"},
    "integration": {"filter": "kf", "states": 15},
}
RUN = functools.partial(scenario_run, SHORT)


def _tables(out: Path, n: int) -> list[pd.DataFrame]:
    return [mc.read_run(out, i)[1] for i in range(n)]


def _assert_same(a: Path, b: Path, n: int) -> None:
    for x, y in zip(_tables(a, n), _tables(b, n)):
        pd.testing.assert_frame_equal(x, y, check_exact=True)
    pd.testing.assert_frame_equal(pd.read_parquet(a / "summary.parquet"),
                                  pd.read_parquet(b / "summary.parquet"), check_exact=True)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    res = mc.run_montecarlo(RUN, 4, 11, out, progress=False)
    return out, res


def test_serial_ensemble_files_and_statistics(serial):
    out, res = serial
    assert res.executed == [0, 1, 2, 3] and res.skipped == []
    assert sorted(p.name for p in (out / "runs").iterdir()) == [
        f"run_{i:06d}.parquet" for i in range(4)]
    assert list(res.summary["run"]) == [0, 1, 2, 3]
    assert {"horizontal_rms_m", "vertical_max_m", "velocity_final_mps", "attitude_rms_deg",
            "nees_mean"} <= set(res.summary.columns)
    # independent seeds: the runs differ
    assert res.summary["horizontal_rms_m"].nunique() == 4
    st = mc.ensemble_statistics(out)
    assert st.index.name == "t" and (st[("north", "count")] == 4).all()
    tabs = _tables(out, 4)
    north = np.stack([t["north"].to_numpy() for t in tabs])
    np.testing.assert_allclose(st[("north", "mean")].to_numpy(), north.mean(0), rtol=1e-12)
    np.testing.assert_allclose(st[("north", "p50")].to_numpy(), np.median(north, 0),
                               rtol=1e-12)
    np.testing.assert_allclose(st[("north", "std")].to_numpy(), north.std(0, ddof=1),
                               rtol=1e-12)


def test_run_i_gets_child_i_whatever_n(serial, tmp_path):
    out, _ = serial
    # a smaller ensemble with the same seed: the same first runs
    mc.run_montecarlo(RUN, 2, 11, tmp_path, progress=False)
    for a, b in zip(_tables(out, 2), _tables(tmp_path, 2)):
        pd.testing.assert_frame_equal(a, b, check_exact=True)


def test_processes_bit_identical(serial, tmp_path):
    out, _ = serial
    mc.run_montecarlo(RUN, 4, 11, tmp_path, executor="processes", workers=2, progress=False)
    _assert_same(out, tmp_path, 4)


def test_dask_localcluster_bit_identical(serial, tmp_path):
    pytest.importorskip("distributed")
    out, _ = serial
    mc.run_montecarlo(RUN, 4, 11, tmp_path, executor="dask", workers=2, progress=False)
    _assert_same(out, tmp_path, 4)


def test_resume_after_deleted_and_half_written_files(serial, tmp_path):
    out, _ = serial
    mc.run_montecarlo(RUN, 4, 11, tmp_path, progress=False)
    (tmp_path / "runs" / "run_000002.parquet").unlink()
    # a half-written file of a killed writer: never taken for a run
    (tmp_path / "runs" / "run_000003.parquet.999.tmp").write_bytes(b"PAR1 garbage")
    (tmp_path / "runs" / "run_000003.parquet").unlink()
    kept = {i: (tmp_path / "runs" / f"run_{i:06d}.parquet").stat().st_mtime_ns for i in (0, 1)}
    res = mc.run_montecarlo(RUN, 4, 11, tmp_path, resume=True, progress=False)
    assert res.executed == [2, 3] and res.skipped == [0, 1]
    assert kept == {i: (tmp_path / "runs" / f"run_{i:06d}.parquet").stat().st_mtime_ns
                    for i in (0, 1)}
    _assert_same(out, tmp_path, 4)


def test_resume_refuses_another_seed(serial, tmp_path):
    mc.run_montecarlo(RUN, 1, 11, tmp_path, progress=False)
    with pytest.raises(ValueError, match="cannot resume"):
        mc.run_montecarlo(RUN, 1, 12, tmp_path, resume=True, progress=False)


_KILL_SCRIPT = textwrap.dedent("""
    import sys, time, functools
    sys.path.insert(0, {tests!r})
    from test_montecarlo import RUN
    from strapdown.analysis import montecarlo as mc
    mc.run_montecarlo(RUN, 40, 11, sys.argv[1], executor="serial", progress=False)
""")


def test_resume_after_sigkill(serial, tmp_path):
    out, _ = serial
    script = tmp_path / "job.py"
    script.write_text(_KILL_SCRIPT.format(tests=str(Path(__file__).parent)))
    job = tmp_path / "job"
    proc = subprocess.Popen([sys.executable, str(script), str(job)])
    runs = job / "runs"
    deadline = time.monotonic() + 40
    while time.monotonic() < deadline:
        if runs.exists() and len(list(runs.glob("run_*.parquet"))) >= 3:
            break
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    done = sorted(runs.glob("run_*.parquet"))
    assert 3 <= len(done) < 40
    mtimes = {p.name: p.stat().st_mtime_ns for p in done}
    # finish a 4-run ensemble from what the killed 40-run job left (its first runs)
    n = len(done) + 2
    res = mc.run_montecarlo(RUN, n, 11, job, resume=True, progress=False)
    assert res.skipped == list(range(len(done)))
    assert res.executed == list(range(len(done), n))
    assert mtimes == {p.name: p.stat().st_mtime_ns for p in done}
    ref = tmp_path / "ref"
    mc.run_montecarlo(RUN, n, 11, ref, progress=False)
    _assert_same(ref, job, n)
    pd.testing.assert_frame_equal(mc.ensemble_statistics(ref), mc.ensemble_statistics(job),
                                  check_exact=True)


def test_dask_missing_message(monkeypatch, tmp_path):
    import builtins
    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "distributed":
            raise ImportError("no")
        return real(name, *a, **k)
    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(ImportError, match=r"pip install 'strapdown\[distributed\]'"):
        mc.run_montecarlo(RUN, 1, 1, tmp_path, executor="dask", progress=False)


def test_throughput_measurement(capsys):
    # a measurement for the benchmark, not a timed assert
    r1 = mc.throughput(2, 1, "serial", run_fn=RUN)
    r2 = mc.throughput(2, 2, "processes", run_fn=RUN)
    assert r1["runs_per_s"] > 0 and r2["runs_per_s"] > 0
    print(f"serial {r1['runs_per_s']:.2f} runs/s, 2 processes {r2['runs_per_s']:.2f} runs/s")


def _failing_run(ss):
    if ss.spawn_key[-1] == 2:
        raise RuntimeError("boom")
    return RUN(ss)


def _listing(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_failing_run_leaves_folder_as_it_was(serial, tmp_path):
    """A run that raises: a fresh folder is removed; an existing ensemble is restored byte
    for byte (overwritten run files, manifest and summary put back, new files removed)."""
    fresh = tmp_path / "fresh"
    with pytest.raises(mc.MonteCarloRunError, match="run 2 failed: RuntimeError: boom"):
        mc.run_montecarlo(_failing_run, 4, 11, fresh, progress=False)
    assert not fresh.exists()
    old = tmp_path / "old"
    mc.run_montecarlo(RUN, 2, 5, old, progress=False)
    before = _listing(old)
    with pytest.raises(mc.MonteCarloRunError):
        mc.run_montecarlo(_failing_run, 4, 11, old, executor="processes", workers=2,
                          progress=False)
    assert _listing(old) == before


def test_bad_workers_and_corrupt_resume_name_the_file(serial, tmp_path):
    with pytest.raises(ValueError, match="workers"):
        mc.run_montecarlo(RUN, 2, 11, tmp_path / "w", executor="processes", workers=-1,
                          progress=False)
    assert not (tmp_path / "w").exists()
    out = tmp_path / "c"
    mc.run_montecarlo(RUN, 2, 11, out, progress=False)
    (out / "runs" / "run_000001.parquet").write_bytes(b"PAR1 not parquet")
    with pytest.raises(InputError, match=r"run_000001\.parquet: corrupt run file; delete it "
                                         r"or run without --resume"):
        mc.run_montecarlo(RUN, 3, 11, out, resume=True, progress=False)
    assert not (out / "runs" / "run_000002.parquet").exists()
    (out / "montecarlo.json").write_text("{bad")
    with pytest.raises(InputError, match=r"montecarlo\.json: not a strapdown Monte Carlo"):
        mc.run_montecarlo(RUN, 3, 11, out, resume=True, progress=False)


def test_attitude_error_is_minus_phi():
    """trajectory_errors' attitude is -phi of the error model: a known phi applied as
    C_est = (I - [phi x]) C_true, i.e. q_est = q(-phi) ⊗ q_true."""
    from strapdown import rotation as rot
    from strapdown.analysis.metrics import ARCSEC, trajectory_errors
    phi = np.array([2e-4, -3e-4, 1e-3])
    q_t = rot.quat_from_rph(0.1, -0.2, 1.0)
    q_e = rot.quat_mult(rot.quat_from_rotvec(-phi), q_t)
    row = {"lat": 50.0, "lon": 30.0, "alt": 100.0, "VN": 0.0, "VE": 0.0, "VD": 0.0}
    est = pd.DataFrame([{**row, **dict(zip(("q_w", "q_x", "q_y", "q_z"), q_e))}], index=[0.0])
    tru = pd.DataFrame([{**row, **dict(zip(("q_w", "q_x", "q_y", "q_z"), q_t))}], index=[0.0])
    err = trajectory_errors(est, tru)
    c_e, c_t = rot.mat_from_quat(q_e), rot.mat_from_quat(q_t)
    skew = np.array([[0, -phi[2], phi[1]], [phi[2], 0, -phi[0]], [-phi[1], phi[0], 0]])
    np.testing.assert_allclose(c_e, (np.eye(3) - skew) @ c_t, atol=1e-6)
    np.testing.assert_allclose(err[["att_n", "att_e", "att_d"]].to_numpy()[0] * ARCSEC, -phi,
                               rtol=1e-9)


def test_nees_consistency_bounds_are_those_of_chi2():
    """The ensemble check against independent draws: the means of N runs of χ²(9) NEES
    values pass; the same values 2.5× too large (an overconfident filter) are reported
    with a warning naming the bounds."""
    import warnings as _w

    from strapdown.workflows.montecarlo import nees_consistency
    rng = np.random.default_rng(3)
    draws = rng.chisquare(9, size=(40, 300)).mean(axis=1)
    with _w.catch_warnings():
        _w.simplefilter("error")
        good = nees_consistency(draws)
    assert good["consistent"] and good["bounds"][0] < 9.0 < good["bounds"][1]
    # chi2(360) / 40 at 0.5 % and 99.5 %: 7.37 and 10.82 (the figures of the README)
    assert abs(good["bounds"][0] - 7.37) < 0.01 and abs(good["bounds"][1] - 10.82) < 0.01
    with pytest.warns(UserWarning, match="not consistent"):
        bad = nees_consistency(2.5 * draws)
    assert not bad["consistent"]
