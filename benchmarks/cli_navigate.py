"""End-to-end cost of ``strapdown navigate`` on a 1 h, 200 Hz record (CSV in, CSV out).

The job of the issue report: a 1 h IMU record at 200 Hz (increments CSV, 720 000
rows), 1 Hz GNSS fixes with position, velocity and their σ (CSV), a TOML
configuration with 21 error states and the covariance propagated at every IMU
sample (``dt_cov = "5 ms"``), the trajectory written as CSV::

    strapdown navigate --imu imu.csv --gnss gnss.csv --init ... --config nav.toml \
        --out traj.csv

The inputs are generated into a temporary folder (a level vehicle at 45 deg N with a
slow manoeuvre; the fixes are the navigator's own solution, so nothing is gated), then
the command runs as a subprocess: one short run first (warms the numba cache, not
counted), then ``--repeats`` timed runs. Reported per case, median over the runs: CPU
user + sys of the child (``os.wait4``: the child's own rusage, also its peak RSS),
wall time and the machine load (``os.getloadavg``) before the runs.

Cases (``--what``, comma-separated):

``aided``
    the job above (INS/GNSS, 21 states, covariance every sample);
``inertial``
    the same IMU file without ``--gnss`` (pure-inertial ``navigate``);
``api``
    in process: the navigator on the same increments through the DataFrame API
    :func:`strapdown.mechanization.navigator.navigate` vs
    :meth:`Navigator.process_arrays` (M samples/s of process CPU time, medians);
``io``
    in process: reading the IMU and GNSS CSV files and writing the trajectory CSV
    (CPU seconds, medians);
``split`` / ``split-inertial``
    where the CPU time of the aided / inertial job goes, each repeat in a fresh child
    process: the imports, the first (short) run of the process (numba cache loading,
    the modules imported on first use, typer's parameter adapters), then the phases
    of the full run (reading the IMU and GNSS CSV files, the filter, writing the
    trajectory and the sidecars, the rest).

``--profile [aided|inertial]`` runs the job once in this process under :mod:`cProfile`
(after a short warm-up run) and prints the top entries by cumulative time.

Run: ``python benchmarks/cli_navigate.py [--duration 3600] [--repeats 3] [--what
aided,inertial,api,io,split,split-inertial] [--profile [aided|inertial]] [--keep DIR
[--reuse]] [--json]``. The machine is shared: compare figures taken at similar load.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

RATE = 200.0
PVA0 = dict(lat=45.0, lon=30.0, alt=100.0, VN=0.0, VE=0.0, VD=0.0, roll=0.0, pitch=0.0,
            heading=0.0)
INIT = ",".join(str(PVA0[k]) for k in ("lat", "lon", "alt", "VN", "VE", "VD", "roll",
                                        "pitch", "heading"))
CONFIG = """\
# INS/GNSS, 21 error states (biases + scale factors), covariance at every IMU sample
[integration]
states = 21
dt_cov = "5 ms"
lever_arm = ["0 m", "0 m", "0 m"]
"""
_CLI = "import sys; from strapdown.cli import app; sys.argv[0] = 'strapdown'; app()"


def increments(n: int, dt: float):
    """``n + 1`` rows of plausible increments of a level vehicle at 45 deg N
    (:func:`strapdown.motion.synthetic.generate_increments`)."""
    from strapdown.motion.synthetic import generate_increments
    return generate_increments(n, dt)


def generate(folder: Path, duration: float, rate: float = RATE) -> dict[str, Path]:
    """Write ``imu.csv``, ``gnss.csv`` and ``nav.toml`` (and the short warm-up
    ``imu_short.csv`` / ``gnss_short.csv``) into ``folder``."""
    import numpy as np
    import pandas as pd

    from strapdown.io import write_gnss, write_imu
    from strapdown.io.imu_csv import ImuData
    from strapdown.mechanization.navigator import Navigator, NavigatorConfig

    folder.mkdir(parents=True, exist_ok=True)
    dt = 1.0 / rate
    n = int(round(duration * rate))
    t, g, a = increments(n, dt)
    ref = Navigator(PVA0, NavigatorConfig(coning_samples=2)).process_arrays(t, g, a)
    tg = np.arange(1.0, t[-1], 1.0)
    k = np.minimum(np.searchsorted(ref[:, 0], tg - 1e-9), len(ref) - 1)
    gnss = pd.DataFrame({"lat": np.degrees(ref[k, 1]), "lon": np.degrees(ref[k, 2]),
                         "alt": ref[k, 3], "sigma_n": 1.5, "sigma_e": 1.5, "sigma_d": 3.0,
                         "VN": ref[k, 4], "VE": ref[k, 5], "VD": ref[k, 6], "sigma_vn": 0.05,
                         "sigma_ve": 0.05, "sigma_vd": 0.05}, index=pd.Index(tg, name="t"))
    paths = {"imu": folder / "imu.csv", "gnss": folder / "gnss.csv",
             "config": folder / "nav.toml", "imu_short": folder / "imu_short.csv",
             "gnss_short": folder / "gnss_short.csv"}
    write_imu(ImuData(t=t, kind="increments", gyro=g, accel=a), paths["imu"])
    write_gnss(gnss, paths["gnss"])
    m = int(20 * rate) + 1
    write_imu(ImuData(t=t[:m], kind="increments", gyro=g[:m], accel=a[:m]),
              paths["imu_short"])
    write_gnss(gnss[gnss.index <= t[m - 1]], paths["gnss_short"])
    paths["config"].write_text(CONFIG)
    return paths


def _existing(folder: Path) -> dict[str, Path] | None:
    names = ("imu", "gnss", "config", "imu_short", "gnss_short")
    paths = {k: folder / f"{k}.{'toml' if k == 'config' else 'csv'}" for k in names}
    paths["config"] = folder / "nav.toml"
    return paths if all(p.exists() for p in paths.values()) else None


def navigate_argv(paths: dict[str, Path], out: Path, aided: bool = True,
                  short: bool = False) -> list[str]:
    imu = paths["imu_short" if short else "imu"]
    argv = ["navigate", "--imu", str(imu), "--init", INIT, "--out", str(out)]
    if aided:
        argv += ["--gnss", str(paths["gnss_short" if short else "gnss"]),
                 "--config", str(paths["config"])]
    else:
        # an hour unaided may leave the envelope of real vehicles (exit 3): timed all the
        # same, the outputs are written either way
        argv += ["--allow-degraded"]
    return argv


def run_child(argv: list[str]) -> dict[str, float]:
    """Run ``strapdown ARGV`` in a fresh interpreter; its CPU, wall time and peak RSS."""
    tic = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", _CLI, *argv], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    _, status, ru = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - tic
    err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode != 0:
        raise RuntimeError(f"strapdown {' '.join(argv)} exited {proc.returncode}: {err}")
    return {"cpu_s": ru.ru_utime + ru.ru_stime, "user_s": ru.ru_utime, "sys_s": ru.ru_stime,
            "wall_s": wall, "peak_rss_mb": ru.ru_maxrss / 1024.0}


def machine_speed() -> float:
    """CPU seconds of a fixed pure-Python loop (about 0.1 s on an idle core): a shared
    machine's speed varies by tens of per cent; compare runs with similar figures."""
    tic = time.process_time()
    total = 0
    for i in range(3_000_000):
        total += i & 7
    return time.process_time() - tic


def _median(runs: list[dict[str, float]]) -> dict[str, float]:
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def bench_cli(paths: dict[str, Path], folder: Path, aided: bool, repeats: int
              ) -> dict[str, object]:
    out = folder / ("traj.csv" if aided else "traj_inertial.csv")
    run_child(navigate_argv(paths, folder / "warm.csv", aided, short=True))   # numba cache
    load = os.getloadavg()
    runs = [run_child(navigate_argv(paths, out, aided)) for _ in range(repeats)]
    return {"case": "aided (21 states, cov every sample)" if aided else "inertial",
            "command": "strapdown " + " ".join(navigate_argv(paths, out, aided)),
            "load_before": load, "load_after": os.getloadavg(), "runs": runs,
            **_median(runs)}


def bench_api(duration: float, repeats: int) -> dict[str, object]:
    """The navigator through :func:`navigate` (DataFrame in and out) vs
    :meth:`Navigator.process_arrays` (arrays), process CPU time."""
    import numpy as np
    import pandas as pd

    from strapdown.mechanization.navigator import Navigator, NavigatorConfig, navigate

    n = int(round(duration * RATE))
    t, g, a = increments(n, 1.0 / RATE)
    cfg = NavigatorConfig(coning_samples=2)
    imu = pd.DataFrame(np.hstack((g, a)), columns=["dtheta_x", "dtheta_y", "dtheta_z",
                                                   "dv_x", "dv_y", "dv_z"],
                       index=pd.Index(t, name="t"))
    Navigator(PVA0, cfg).process_arrays(t[:1000], g[:1000], a[:1000])   # compile
    navigate(imu.iloc[:1000], PVA0, cfg)
    load = os.getloadavg()
    res: dict[str, list[float]] = {"process_arrays": [], "navigate": []}
    for _ in range(repeats):
        tic = time.process_time()
        Navigator(PVA0, cfg).process_arrays(t, g, a)
        res["process_arrays"].append(time.process_time() - tic)
        tic = time.process_time()
        navigate(imu, PVA0, cfg)
        res["navigate"].append(time.process_time() - tic)
    med = {k: statistics.median(v) for k, v in res.items()}
    best = {k: min(v) for k, v in res.items()}
    return {"case": "navigator API", "samples": n + 1, "load_before": load,
            "process_arrays_msps": (n + 1) / med["process_arrays"] / 1e6,
            "navigate_msps": (n + 1) / med["navigate"] / 1e6,
            "process_arrays_best_msps": (n + 1) / best["process_arrays"] / 1e6,
            "navigate_best_msps": (n + 1) / best["navigate"] / 1e6,
            "process_arrays_s": med["process_arrays"], "navigate_s": med["navigate"],
            "ratio": med["navigate"] / med["process_arrays"]}


def bench_io(paths: dict[str, Path], folder: Path, repeats: int) -> dict[str, object]:
    """Reading the IMU and GNSS CSV files, writing a trajectory CSV (process CPU)."""
    import warnings

    import numpy as np

    from strapdown.io import load_gnss, load_imu, write_trajectory
    from strapdown.mechanization.navigator import Navigator, trajectory_frame

    imu = load_imu(paths["imu"])
    out = Navigator(PVA0).process_arrays(imu.t, imu.gyro, imu.accel)
    traj = trajectory_frame(out)
    load = os.getloadavg()
    res: dict[str, list[float]] = {"read_imu": [], "read_gnss": [], "write_trajectory": []}
    for _ in range(repeats):
        tic = time.process_time()
        load_imu(paths["imu"])
        res["read_imu"].append(time.process_time() - tic)
        tic = time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            load_gnss(paths["gnss"])
        res["read_gnss"].append(time.process_time() - tic)
        tic = time.process_time()
        write_trajectory(traj, folder / "io_traj.csv")
        res["write_trajectory"].append(time.process_time() - tic)
    return {"case": "io", "imu_rows": len(imu.t), "trajectory_rows": len(traj),
            "imu_bytes": paths["imu"].stat().st_size,
            "trajectory_bytes": (folder / "io_traj.csv").stat().st_size, "load_before": load,
            **{k + "_s": statistics.median(v) for k, v in res.items()},
            "finite": bool(np.isfinite(out).all())}


_SPLIT_DRIVER = r"""
import json, sys, time
t0 = time.process_time()
import strapdown.cli, strapdown.workflows.navigate as wn
import strapdown.workflows.navigate_aided as wa, strapdown.workflows.navigate_memory as wm
import strapdown.workflows.navigate_stream as ws
if AIDED:
    import strapdown.estimation.integration as ei
t_import = time.process_time() - t0
from strapdown.cli import app
phases = {}
def timed(module, name, label):
    real = getattr(module, name)
    def wrapper(*a, **k):
        tic = time.process_time()
        try:
            return real(*a, **k)
        finally:
            phases[label] = phases.get(label, 0.0) + time.process_time() - tic
    setattr(module, name, wrapper)
def run(argv):
    try:
        app(argv, prog_name="strapdown", standalone_mode=False)
    except SystemExit:
        pass
tic = time.process_time()
run(SHORT)                                   # numba cache loading, first calls
t_first = time.process_time() - tic
timed(wm, "read_imu_calibrated", "read IMU CSV")
timed(wm, "write_solution", "write trajectory CSV")
timed(wm, "write_csv_atomic", "write sidecar CSVs")
if AIDED:
    timed(ws, "prepare_gnss", "read GNSS CSV")
    timed(wa, "data_integration_config", "sensor class / config")
    # bound in the workflow's namespace in older versions, imported at the call now
    timed(wn if hasattr(wn, "integrate") else ei, "integrate", "filter (integrate)")
else:
    import strapdown.mechanization.navigator as nv
    timed(nv.Navigator, "process_arrays", "navigator (process_arrays)")
    timed(wn, "trajectory_with_initial", "trajectory frame")
tic = time.process_time()
run(FULL)
t_full = time.process_time() - tic
phases["rest of the run"] = t_full - sum(phases.values())
print(json.dumps({"imports": t_import, "first short run (cache loads)": t_first,
                  "full run in process": t_full, "phases": phases}))
"""


def bench_split(paths: dict[str, Path], folder: Path, aided: bool, repeats: int
                ) -> dict[str, object]:
    """Where the CPU time of the job goes: imports, the first (short) run of a process
    (numba cache loading), then the phases of the full run (reading, filter, writing);
    each in a fresh child process, medians of ``repeats``."""
    code = (_SPLIT_DRIVER.replace("AIDED", repr(aided))
            .replace("SHORT", repr(navigate_argv(paths, folder / "split_warm.csv", aided, True)))
            .replace("FULL", repr(navigate_argv(paths, folder / "split.csv", aided))))
    load = os.getloadavg()
    runs = []
    for _ in range(repeats):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True).stdout
        runs.append(json.loads(out.strip().splitlines()[-1]))
    med = {k: statistics.median(r[k] for r in runs) for k in runs[0] if k != "phases"}
    med["phases"] = {k: statistics.median(r["phases"][k] for r in runs)
                     for k in runs[0]["phases"]}
    return {"case": f"split ({'aided' if aided else 'inertial'})", "load_before": load,
            "runs": runs, **med}


def profile(paths: dict[str, Path], folder: Path, top: int = 40, aided: bool = True) -> None:
    """The job (aided or inertial) in this process under cProfile; the top entries by
    cumulative time on stderr."""
    import cProfile
    import pstats

    from strapdown.cli import app
    argv = navigate_argv(paths, folder / "warm.csv", aided, short=True)
    try:
        app(argv, prog_name="strapdown", standalone_mode=False)      # compile / cache
    except SystemExit:
        pass
    prof = cProfile.Profile()
    tic = time.process_time()
    prof.enable()
    try:
        app(navigate_argv(paths, folder / "traj_profile.csv", aided), prog_name="strapdown",
            standalone_mode=False)
    except SystemExit:
        pass
    prof.disable()
    print(f"in-process run: {time.process_time() - tic:.2f} s CPU (under cProfile), "
          f"load {os.getloadavg()}", file=sys.stderr)
    pstats.Stats(prof, stream=sys.stderr).sort_stats("cumulative").print_stats(top)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=3600.0, help="record length [s]")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--what", default="aided,inertial,api,io,split")
    ap.add_argument("--profile", nargs="?", const="aided", choices=("aided", "inertial"),
                    help="cProfile of an in-process run (default: the aided job)")
    ap.add_argument("--keep", type=Path, default=None, help="folder for the files (kept)")
    ap.add_argument("--reuse", action="store_true",
                    help="with --keep: use the files already there (same --duration)")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = ap.parse_args()
    what = [w.strip() for w in args.what.split(",") if w.strip()]
    folder = args.keep or Path(tempfile.mkdtemp(prefix="cli_navigate_"))
    try:
        tic = time.perf_counter()
        paths = (_existing(folder) if args.reuse and args.keep is not None else None) \
            or generate(folder, args.duration)
        result: dict[str, object] = {"duration_s": args.duration, "rate_hz": RATE,
                                     "generate_wall_s": time.perf_counter() - tic,
                                     "cpu_count": os.cpu_count(), "python": sys.version.split()[0],
                                     "machine_speed_s": machine_speed()}
        if not args.json:
            print(f"machine: {os.cpu_count()} cores, load {os.getloadavg()}, reference loop "
                  f"{result['machine_speed_s']:.3f} s CPU")
        for w in what:
            if w in ("aided", "inertial"):
                r = bench_cli(paths, folder, w == "aided", args.repeats)
            elif w == "api":
                r = bench_api(args.duration, args.repeats)
            elif w == "io":
                r = bench_io(paths, folder, args.repeats)
            elif w in ("split", "split-inertial"):
                r = bench_split(paths, folder, w == "split", args.repeats)
            else:
                raise SystemExit(f"unknown case {w!r}: aided, inertial, api, io, split, "
                                 "split-inertial")
            result[w] = r
            if not args.json:
                _print(w, r)
        if args.profile:
            profile(paths, folder, aided=args.profile == "aided")
        if args.json:
            print(json.dumps(result, default=str))
    finally:
        if args.keep is None:
            shutil.rmtree(folder, ignore_errors=True)


def _print(name: str, r: dict) -> None:
    load = ", ".join(f"{x:.2f}" for x in r["load_before"])
    if name in ("aided", "inertial"):
        print(f"{r['case']}: CPU {r['cpu_s']:.2f} s (user {r['user_s']:.2f} + sys "
              f"{r['sys_s']:.2f}), wall {r['wall_s']:.2f} s, peak RSS {r['peak_rss_mb']:.0f} MB "
              f"(median of {len(r['runs'])}; load {load})")
    elif name == "api":
        print(f"navigator: process_arrays {r['process_arrays_msps']:.2f} M samples/s "
              f"(best {r['process_arrays_best_msps']:.2f}), navigate() "
              f"{r['navigate_msps']:.2f} M samples/s (best {r['navigate_best_msps']:.2f}); "
              f"time ratio x{r['ratio']:.2f}; {r['samples']} samples, medians; load {load})")
    elif name.startswith("split"):
        parts = ", ".join(f"{k} {v:.2f}" for k, v in r["phases"].items())
        print(f"{r['case']} (CPU s, medians of {len(r['runs'])}; load {load}): imports "
              f"{r['imports']:.2f}, first short run (numba cache loading) "
              f"{r['first short run (cache loads)']:.2f}, full run {r['full run in process']:.2f}"
              f" = {parts}")
    else:
        print(f"io: read IMU {r['read_imu_s']:.2f} s ({r['imu_rows']} rows), read GNSS "
              f"{r['read_gnss_s']:.3f} s, write trajectory {r['write_trajectory_s']:.2f} s "
              f"({r['trajectory_rows']} rows, {r['trajectory_bytes'] / 1e6:.0f} MB) "
              f"(CPU; load {load})")


if __name__ == "__main__":
    main()
