"""Run every case outside pytest and print the counts (and optionally a JSON record).

    python -m bad_inputs.survey [--json FILE] [--filter SUBSTRING]   (from tests/)

Each case gets at most ``--limit`` seconds (SIGALRM); a case that runs longer is counted
as ``slow`` (the command did not refuse its bad input quickly).
"""
from __future__ import annotations

import argparse
import collections
import json
import signal
import tempfile
import time
from pathlib import Path

from .bases import Bases
from .cases import all_cases
from .harness import check_case
from .known import KNOWN_FAILURES


class _Slow(Exception):
    pass


def _alarm(signum, frame):
    raise _Slow()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json")
    ap.add_argument("--filter", default="")
    ap.add_argument("--limit", type=int, default=20)
    args = ap.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    root = Path(tempfile.mkdtemp(prefix="bad_inputs_"))
    bases = Bases(root / "bases")
    records = []
    t_all = time.perf_counter()
    for k, case in enumerate(c for c in all_cases() if args.filter in c.id):
        tmp = root / f"c{k}"
        tmp.mkdir()
        t0 = time.perf_counter()
        signal.alarm(args.limit)
        try:
            problems, result = check_case(case, tmp, bases)
            err = result.stderr if result is not None else ""
        except _Slow:
            problems, err = [("slow", f"> {args.limit} s")], ""
        finally:
            signal.alarm(0)
        records.append({"id": case.id, "seconds": time.perf_counter() - t0,
                        "problems": problems, "stderr": err[-600:],
                        "known": case.id in KNOWN_FAILURES})
    total = time.perf_counter() - t_all
    fails = [r for r in records if r["problems"] and r["problems"][0][0] != "skip"]
    cats = collections.Counter(p[0] for r in fails for p in r["problems"])
    by_area = collections.Counter(r["id"].split("/")[0] for r in fails)
    print(f"cases {len(records)}, passing {len(records) - len(fails)}, failing {len(fails)} "
          f"({dict(by_area)}), {total:.1f} s")
    print("problems:", dict(cats))
    unknown = [r["id"] for r in fails if not r["known"]]
    fixed = [r["id"] for r in records if r["known"] and not r["problems"]]
    print(f"failing but not in KNOWN_FAILURES: {len(unknown)}; known but passing: {len(fixed)}")
    slow = sorted(records, key=lambda r: -r["seconds"])[:8]
    print("slowest:", ", ".join(f"{r['id']} {r['seconds']:.2f}s" for r in slow))
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))


if __name__ == "__main__":
    main()
