"""Peak memory of a streamed ``strapdown navigate`` (pure inertial and GNSS-aided).

Writes a stationary IMU record (increments, FRD, heading 0, at 45 deg N; ``--hours`` x
``--rate`` samples, made in chunks so the generator stays small) and a 1 Hz GNSS file
(the true position plus white noise of 1 m horizontal and 2 m vertical: fixes that
repeat exactly are stale and dropped) into a folder, runs ``strapdown navigate`` on
them as subprocesses and prints each child's peak RSS
(``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss`` of a fresh ``python -c`` wrapper per
run), wall and CPU time, and the machine load. The same commands on a one-minute
record give the floor (the imports and the compiled kernels: what no chunk size can
remove). Then the output-equality check on a record of ``--check-minutes``: the
streamed CLI output against the in-memory result, byte for byte -- pure inertial:
:class:`Navigator` over the whole array and
:func:`~strapdown.io.save.write_solution`; aided: the in-memory workflow
:func:`strapdown.workflows.navigate_memory._run_navigate_aided_memory` (the whole record read
at once, :func:`integrate`, :func:`_merge_epochs`; the check record must fit in the
first piece, :data:`strapdown.io.imu_stream.PREFIX_SAMPLES` = 10.9 min at 200 Hz, from
which the streamed run takes its data-derived settings). Target: peak RSS <= 300 MB,
independent of ``--hours``.

    python benchmarks/navigate_memory.py --hours 24 [--keep DIR] [--modes inertial,aided]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

LAT, LON, ALT = 45.0, 7.0, 100.0
INIT = f"{LAT},{LON},{ALT},0,0,0,0,0,0"


def write_record(folder: Path, hours: float, rate: float, chunk: int = 200_000) -> Path:
    """``imu.csv`` and ``gnss.csv`` in ``folder`` (kept when both exist for the same
    length: a file ``record.json`` says which)."""
    from strapdown.io._csv_fast import render_columns
    n = int(round(hours * 3600 * rate)) + 1
    path, g = folder / "imu.csv", folder / "gnss.csv"
    stamp = folder / "record.json"
    key = {"samples": n, "rate": rate, "gnss": "noise-v2"}
    if path.exists() and g.exists() and stamp.exists() and \
            json.loads(stamp.read_text()) == key:
        return path
    lat = math.radians(LAT)
    w_b = 7.292115e-5 * np.array([math.cos(lat), 0.0, -math.sin(lat)])
    f_b = np.array([0.0, 0.0, -9.80619920])
    dt = 1.0 / rate
    rng = np.random.default_rng(1)
    with open(path, "wb") as fh:
        fh.write(b"t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n")
        for lo in range(0, n, chunk):
            m = min(chunk, n - lo)
            t = (lo + np.arange(m)) * dt
            cols = [t] + [np.full(m, w_b[i] * dt) + rng.normal(0, 1e-7, m) for i in range(3)]
            cols += [np.full(m, f_b[i] * dt) + rng.normal(0, 1e-5, m) for i in range(3)]
            for piece in render_columns(cols):
                fh.write(piece)
    tg = np.arange(0.5, n * dt - 1.0, 1.0)
    m_per_deg = 6_371_000.0 * math.pi / 180.0
    noise = rng.normal(0.0, 1.0, (tg.size, 3)) * [1.0, 1.0, 2.0]
    cols = [tg, LAT + noise[:, 0] / m_per_deg,
            LON + noise[:, 1] / (m_per_deg * math.cos(lat)), ALT + noise[:, 2],
            np.full(tg.size, 1.0), np.full(tg.size, 1.0), np.full(tg.size, 2.0)]
    with open(g, "wb") as fh:
        fh.write(b"t,lat,lon,alt,sigma_n,sigma_e,sigma_d\n")
        for piece in render_columns(cols):
            fh.write(piece)
    stamp.write_text(json.dumps(key))
    return path


def run_child(args: list[str]) -> dict:
    """Run ``args`` in a fresh wrapper; its child's peak RSS, CPU and wall time."""
    code = ("import resource, subprocess, sys, time; t = time.time(); "
            "r = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL); "
            "u = resource.getrusage(resource.RUSAGE_CHILDREN); "
            "print(r.returncode, u.ru_maxrss, u.ru_utime + u.ru_stime, time.time() - t)")
    load = os.getloadavg()
    out = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True)
    rc, rss, cpu, wall = out.stdout.split()[-4:]
    res = {"rc": int(rc), "peak_rss_mb": round(int(rss) / 1024, 1),
           "cpu_s": round(float(cpu), 1), "wall_s": round(float(wall), 1),
           "load_before": [round(x, 2) for x in load],
           "load_after": [round(x, 2) for x in os.getloadavg()]}
    if res["rc"]:
        res["stderr"] = out.stderr.strip()[-400:]
    return res


def _command(folder: Path, mode: str, out: Path) -> list[str]:
    # unaided, the vertical channel of a stationary record diverges (time constant
    # sqrt(R / 2g) ~ 10 min) and leaves the envelope within hours: the height is held
    extra = (["--gnss", str(folder / "gnss.csv")] if mode == "aided"
             else ["--altitude", "fixed"])
    return ["strapdown", "navigate", "--imu", str(folder / "imu.csv"), "--init", INIT,
            *extra, "--out", str(out)]


def check_equal(folder: Path, minutes: float, rate: float) -> dict[str, bool]:
    """Streamed CLI output == in-memory result, byte for byte, per mode."""
    from strapdown.io.imu_csv import read_imu
    from strapdown.io.save import write_solution
    from strapdown.mechanization.navigator import (Navigator, NavigatorConfig,
                                                   trajectory_with_initial)
    from strapdown.io.trajectory_csv import parse_init
    from strapdown.workflows.navigate_config import load_navigate_config
    from strapdown.workflows.navigate_memory import _run_navigate_aided_memory
    folder.mkdir(parents=True, exist_ok=True)
    imu = write_record(folder, minutes / 60.0, rate)
    same = {}
    for mode in ("inertial", "aided"):
        got = folder / f"stream_{mode}.csv"
        subprocess.run(_command(folder, mode, got), check=True, capture_output=True)
        ref = folder / f"memory_{mode}.csv"
        if mode == "inertial":
            d = read_imu(imu)
            pva = parse_init(INIT)
            rows = Navigator(pva, NavigatorConfig(altitude="fixed"), d.kind).process_arrays(
                d.t, d.gyro, d.accel)
            write_solution(trajectory_with_initial(pva, d.t[0], rows), ref)
        else:
            table = load_navigate_config(None)[1]
            _run_navigate_aided_memory(imu, INIT, folder / "gnss.csv", ref, {}, table, {})
        same[mode] = got.read_bytes() == ref.read_bytes()
    return same


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=24.0)
    ap.add_argument("--rate", type=float, default=200.0)
    ap.add_argument("--check-minutes", type=float, default=10.0)
    ap.add_argument("--modes", default="inertial,aided")
    ap.add_argument("--keep", help="folder to use (kept; a record of the same length in "
                                   "it is reused)")
    ap.add_argument("--no-floor", action="store_true", help="skip the 1-minute runs")
    ap.add_argument("--no-check", action="store_true", help="skip the equality check")
    a = ap.parse_args()
    folder = Path(a.keep or tempfile.mkdtemp(prefix="navmem_"))
    folder.mkdir(parents=True, exist_ok=True)
    modes = [m for m in a.modes.split(",") if m]
    results = {}
    if not a.no_floor:
        floor = folder / "floor"
        floor.mkdir(exist_ok=True)
        write_record(floor, 1 / 60.0, a.rate)
        for mode in modes:
            results[f"floor_{mode}"] = run_child(_command(floor, mode, floor / "out.csv"))
            print(f"floor (1 min) {mode}", json.dumps(results[f"floor_{mode}"]), flush=True)
    tic = time.time()
    imu = write_record(folder, a.hours, a.rate)
    print(f"record: {a.hours} h at {a.rate} Hz, {imu.stat().st_size / 1e9:.2f} GB "
          f"({time.time() - tic:.0f} s to make); load {os.getloadavg()}", flush=True)
    for mode in modes:
        out = folder / f"{mode}.csv"
        res = run_child(_command(folder, mode, out))
        if out.exists():
            res["out_gb"] = round(out.stat().st_size / 1e9, 2)
            out.unlink()                       # GBs each: do not keep
        results[mode] = res
        print(f"{a.hours} h {mode}", json.dumps(res), flush=True)
    if not a.no_check:
        same = check_equal(folder / "check", a.check_minutes, a.rate)
        print(f"check ({a.check_minutes} min record): streamed == in-memory: "
              f"{json.dumps(same)}", flush=True)


if __name__ == "__main__":
    main()
