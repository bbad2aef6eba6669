"""Where the first run's CPU goes: numba compile time of a command, cold and warm.

Runs a ``strapdown`` command (default ``strapdown demo``) twice in a subprocess, first with a
fresh, empty ``NUMBA_CACHE_DIR`` (every kernel compiled) and then again with the same cache
(every kernel loaded from disk), and prints

- the CPU time (user + sys) and wall time of each run, and the machine load
  (:func:`os.getloadavg`) before and after;
- from the cold run, every dispatcher that numba really compiled (numba's
  ``"numba:compile"`` event, which fires on a compile and not on a cache load), sorted by
  compile CPU time (``time.thread_time``): the inclusive time (with the kernels it compiled
  for its callees), the exclusive time (without them), the number of signatures
  (specialisations) compiled and, with ``--callers``, the kernels it was compiled for;
- the number of compiles of the warm run, which must be 0 (anything else is a kernel whose
  cache is defeated).

The command runs in-process inside a small runner (``python -c RUNNER``) that installs a
:class:`numba.core.event.Listener`, calls the ``strapdown`` entry point with the given
arguments and writes the records as JSON. The command runs in a temporary working
directory, so outputs such as ``demo``'s ``out/`` do not land in the caller's directory.

Examples
--------
::

    python benchmarks/cold_start.py                       # strapdown demo
    python benchmarks/cold_start.py -- navigate --help    # any other command
    python benchmarks/cold_start.py --top 15 --json       # machine-readable
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Executed by ``python -c`` in the child: argv[1] is the JSON output path, the rest the
# strapdown arguments. The listener keeps a stack so that a kernel compiled while another is
# being compiled (a callee) is charged to itself, not twice.
RUNNER = r'''
import json, sys, time
from numba.core import event

OUT = sys.argv[1]
records = []
stack = []


class _Recorder(event.Listener):
    def on_start(self, ev):
        py = ev.data["dispatcher"].py_func
        stack.append([time.thread_time(), 0.0, f"{py.__module__}.{py.__qualname__}"])

    def on_end(self, ev):
        t0, child, name = stack.pop()
        dt = time.thread_time() - t0
        if stack:
            stack[-1][1] += dt
        records.append({
            "kernel": name,
            "args": str(ev.data["args"]),
            "caller": stack[-1][2] if stack else None,
            "inclusive_s": dt,
            "exclusive_s": dt - child,
        })


event.register("numba:compile", _Recorder())


def _signatures():
    """Signatures held by every numba dispatcher of the strapdown modules loaded."""
    from numba.core.registry import CPUDispatcher
    seen = {}
    for name, mod in list(sys.modules.items()):
        if not name.startswith("strapdown") or mod is None:
            continue
        for obj in list(vars(mod).values()):
            if isinstance(obj, CPUDispatcher) and obj.signatures:
                key = f"{obj.py_func.__module__}.{obj.py_func.__qualname__}"
                seen[key] = [str(s) for s in obj.signatures]
    return seen


def _dump():
    with open(OUT, "w") as fh:
        json.dump({"compiles": records, "signatures": _signatures()}, fh)


import atexit
atexit.register(_dump)
from importlib.metadata import entry_points
app = next(iter(entry_points(group="console_scripts", name="strapdown"))).load()
sys.argv = ["strapdown", *sys.argv[2:]]
try:
    app(prog_name="strapdown")
except SystemExit as exc:
    code = exc.code
else:
    code = 0
raise SystemExit(code)
'''


def _run(args: list[str], cache_dir: Path, workdir: Path, out_json: Path) -> dict:
    """Run the runner once; CPU (user, sys) of the child from the rusage of children."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", RUNNER, str(out_json), *args], cwd=workdir,
                          env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                          check=False)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    data = json.loads(out_json.read_text()) if out_json.exists() else {"compiles": [],
                                                                       "signatures": {}}
    return {
        "returncode": proc.returncode,
        "stderr_tail": proc.stderr.strip().splitlines()[-3:],
        "user_s": after.ru_utime - before.ru_utime,
        "sys_s": after.ru_stime - before.ru_stime,
        "wall_s": wall,
        **data,
    }


def _per_kernel(compiles: list[dict], signatures: dict) -> list[dict]:
    """Compile records summed per kernel, largest exclusive time first."""
    table: dict[str, dict] = {}
    for rec in compiles:
        row = table.setdefault(rec["kernel"], {"kernel": rec["kernel"], "compiles": 0,
                                               "inclusive_s": 0.0, "exclusive_s": 0.0,
                                               "args": []})
        row["compiles"] += 1
        row["inclusive_s"] += rec["inclusive_s"]
        row["exclusive_s"] += rec["exclusive_s"]
        row["args"].append(rec["args"])
        row.setdefault("callers", [])
        if rec.get("caller") and rec["caller"] not in row["callers"]:
            row["callers"].append(rec["caller"])
    for row in table.values():
        row["signatures"] = len(signatures.get(row["kernel"], row["args"]))
    return sorted(table.values(), key=lambda r: r["exclusive_s"], reverse=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("command", nargs="*", default=["demo"],
                        help="strapdown arguments (default: demo); put them after --")
    parser.add_argument("--top", type=int, default=30, help="kernels listed (default 30)")
    parser.add_argument("--signatures", action="store_true",
                        help="print the argument types of every compiled signature")
    parser.add_argument("--callers", action="store_true",
                        help="print the kernels whose compile compiled each one")
    parser.add_argument("--no-warm", action="store_true", help="skip the warm run")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    opts = parser.parse_args(argv)
    args = opts.command or ["demo"]

    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="cold_start_") as tmp:
        tmp = Path(tmp)
        cache, work = tmp / "numba_cache", tmp / "work"
        work.mkdir()
        cold = _run(args, cache, work, tmp / "cold.json")
        warm = None if opts.no_warm else _run(args, cache, work, tmp / "warm.json")
    load_after = os.getloadavg()

    kernels = _per_kernel(cold["compiles"], cold["signatures"])
    result = {
        "command": ["strapdown", *args],
        "load_average_before": load_before,
        "load_average_after": load_after,
        "cold": {k: cold[k] for k in ("returncode", "user_s", "sys_s", "wall_s")},
        "cold_compiles": len(cold["compiles"]),
        "cold_compile_s": sum(r["exclusive_s"] for r in cold["compiles"]),
        "kernels": kernels,
    }
    if warm is not None:
        result["warm"] = {k: warm[k] for k in ("returncode", "user_s", "sys_s", "wall_s")}
        result["warm_compiles"] = len(warm["compiles"])
        result["warm_compiled_kernels"] = sorted({r["kernel"] for r in warm["compiles"]})
    if opts.json:
        print(json.dumps(result))
        return 0

    print(f"command: {' '.join(result['command'])}")
    print("load average before: {:.2f} {:.2f} {:.2f}".format(*load_before))
    for name, run in (("cold", cold), ("warm", warm)):
        if run is None:
            continue
        print(f"{name}: {run['user_s'] + run['sys_s']:.1f} s CPU ({run['user_s']:.1f} user + "
              f"{run['sys_s']:.1f} sys), {run['wall_s']:.1f} s wall, exit {run['returncode']}")
        if run["returncode"]:
            print("  " + "\n  ".join(run["stderr_tail"]))
    print(f"cold: {len(cold['compiles'])} compiles in {len(kernels)} kernels, "
          f"{result['cold_compile_s']:.1f} s compiling")
    print(f"{'exclusive s':>11} {'inclusive s':>11} {'sigs':>4}  kernel")
    for row in kernels[:opts.top]:
        print(f"{row['exclusive_s']:11.2f} {row['inclusive_s']:11.2f} {row['signatures']:4d}  "
              f"{row['kernel']}")
        if opts.signatures or row["compiles"] > 1:
            for sig in row["args"]:
                print(f"{'':29}{sig}")
        if opts.callers and row["callers"]:
            print(f"{'':29}compiled for: {', '.join(row['callers'])}")
    if len(kernels) > opts.top:
        rest = kernels[opts.top:]
        print(f"{sum(r['exclusive_s'] for r in rest):11.2f} {'':11} {'':4}  "
              f"({len(rest)} more kernels)")
    if warm is not None:
        print(f"warm: {len(warm['compiles'])} compiles"
              + (f" ({', '.join(result['warm_compiled_kernels'])})" if warm["compiles"] else ""))
    print("load average after: {:.2f} {:.2f} {:.2f}".format(*load_after))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
