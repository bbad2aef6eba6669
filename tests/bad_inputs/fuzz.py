"""Seeded mutation fuzzer of the strapdown command line (in-process, CliRunner).

    cd tests && python -m bad_inputs.fuzz --seed S --cases N [--filter CMD] [--limit SEC]
        [--json FILE]

A tool for finding bad-input defects the tables of :mod:`bad_inputs.cases` miss (each defect
found becomes a case there, ``fuzz_found_cases``); not run by the test suite. Valid bases:
the bad-input suite's simulated bases plus truncated copies of the real files of
``../shared/data`` (copies in a temporary folder; the originals are only read). Each case: one command template, one of its input
files (or one option value) mutated at random; the run must either succeed (exit 0, stderr
empty, no warning, no NaN in a written CSV) or refuse (exit 2, one `error: ` line naming the
file/option, nothing written, inputs unchanged). Anything else is recorded by class.
"""
from __future__ import annotations

import argparse, collections, gzip, io, json, os, random, re, signal, shutil, tempfile, time, warnings
from pathlib import Path

from .bases import Bases
from .harness import _snapshot, invoke

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
INIT = "50.45,30.52,180,0,0,0,0,0,30"
BASEDIR = Path(tempfile.gettempdir()) / "strapdown_fuzz_bases"


def head_lines(path: Path, n: int) -> str:
    out = []
    with open(path, "r", errors="replace") as f:
        for k, line in enumerate(f):
            if k >= n:
                break
            out.append(line)
    return "".join(out)


def build_bases():
    b = Bases(BASEDIR)
    import pandas as pd
    tr = pd.read_csv(io.StringIO(b.truth))
    cols = list(tr.columns)
    altc = "alt" if "alt" in cols else [c for c in cols if "alt" in c][0]
    baro = pd.DataFrame({"t": tr["t"], "alt": tr[altc]}).iloc[::10].to_csv(index=False)
    vn = [c for c in cols if c in ("vn", "v_n", "VN")] or [c for c in cols if c.lower().startswith("v")][:1]
    ve = [c for c in cols if c in ("ve", "v_e", "VE")] or [c for c in cols if c.lower().startswith("v")][1:2]
    import numpy as np
    speed = np.hypot(tr[vn[0]], tr[ve[0]])
    odo = pd.DataFrame({"t": tr["t"], "speed": speed}).iloc[::5].to_csv(index=False)
    seg_real = (DATA / "imucal-session/example_ferraris_session_list.json").read_text()
    bases = {
        "imu_inc": b.imu_inc, "imu_rates": b.imu_rates, "static_inc": b.static_inc,
        "static_rates": b.static_rates, "gnss": b.gnss, "truth": b.truth, "gnss_pos": b.gnss_pos,
        "gnss_nmea": b.gnss_nmea, "scenario": b.scenario, "montecarlo": b.montecarlo,
        "nav_toml": b.nav_toml, "cal_imu": b.cal_imu, "cal_segments": b.cal_segments,
        "calibration_toml": b.calibration_toml, "block_imu": b.block_imu,
        "block_toml": b.block_toml, "baro": baro, "odometer": odo,
        # real data, truncated
        "psins": head_lines(DATA / "psins-lasergyro/lasergyro.imu", 3015),
        "real_pos": head_lines(DATA / "rtklib-walk/gnss_1730_sf.pos", 140),
        "ferraris": (DATA / "imucal-session/example_ferraris_session.csv").read_text(),
        "ferraris_seg": seg_real,
    }
    return bases, b.block[2]


def commands(block_init):
    """name -> (argv, {file: base})"""
    nav = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out", "{d}/out.csv"]
    g = ["--gnss", "{d}/gnss.csv"]
    return {
        "navigate-pure": (nav, {"imu.csv": "imu_inc"}),
        "navigate-rates": (nav, {"imu.csv": "imu_rates"}),
        "navigate-gnss-truth": (nav + g + ["--truth", "{d}/truth.csv"],
                                {"imu.csv": "imu_inc", "gnss.csv": "gnss", "truth.csv": "truth"}),
        "navigate-gnss-pos": (nav + ["--gnss", "{d}/gnss.pos"], {"imu.csv": "imu_inc", "gnss.pos": "gnss_pos"}),
        "navigate-gnss-nmea": (nav + ["--gnss", "{d}/gnss.nmea", "--gnss-date", "2024-03-01"],
                               {"imu.csv": "imu_inc", "gnss.nmea": "gnss_nmea"}),
        "navigate-baro-odo": (nav + g + ["--baro", "{d}/baro.csv", "--odometer", "{d}/odo.csv"],
                              {"imu.csv": "imu_inc", "gnss.csv": "gnss", "baro.csv": "baro",
                               "odo.csv": "odometer"}),
        "navigate-config": (nav + ["--config", "{d}/nav.toml"], {"imu.csv": "imu_inc", "nav.toml": "nav_toml"}),
        "navigate-report": (nav + g + ["--report", "{d}/rep"], {"imu.csv": "imu_inc", "gnss.csv": "gnss"}),
        "convert-imu": (["convert", "{d}/imu.csv", "{d}/out.parquet"], {"imu.csv": "imu_inc"}),
        "convert-gnss": (["convert", "{d}/gnss.csv", "{d}/out.parquet"], {"gnss.csv": "gnss"}),
        "convert-pos": (["convert", "{d}/gnss.pos", "{d}/out.csv"], {"gnss.pos": "real_pos"}),
        "convert-psins": (["convert", "{d}/log.imu", "{d}/out.csv"], {"log.imu": "psins"}),
        "convert-truth": (["convert", "{d}/truth.csv", "{d}/out.parquet", "--what", "trajectory"],
                          {"truth.csv": "truth"}),
        "allan": (["allan", "{d}/imu.csv", "--emit-config", "{d}/noise.toml"], {"imu.csv": "static_inc"}),
        "allan-psins": (["allan", "{d}/log.imu", "--json"], {"log.imu": "psins"}),
        "align": (["align", "--imu", "{d}/imu.csv", "--lat", "50.45", "--json"], {"imu.csv": "static_inc"}),
        "align-psins": (["align", "--imu", "{d}/log.imu", "--lat", "34.246", "--json"], {"log.imu": "psins"}),
        "calibrate-apply": (["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration", "{d}/cal.toml",
                             "--out", "{d}/out.csv"], {"imu.csv": "imu_rates", "cal.toml": "calibration_toml"}),
        "calibrate-multi": (["calibrate", "multi-position", "--imu", "{d}/imu.csv", "--out", "{d}/cal.toml"],
                            {"imu.csv": "cal_imu"}),
        "calibrate-reference": (["calibrate", "reference", "--imu", "{d}/imu.csv", "--reference",
                                 "{d}/ref.csv", "--out", "{d}/cal.toml"],
                                {"imu.csv": "imu_rates", "ref.csv": "imu_rates"}),
        "calibrate-session": (["calibrate", "session", "--imu", "{d}/imu.csv", "--segments", "{d}/seg.json",
                               "--out", "{d}/cal.toml"], {"imu.csv": "cal_imu", "seg.json": "cal_segments"}),
        "calibrate-session-real": (["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                                    "{d}/seg.json", "--out", "{d}/cal.toml"],
                                   {"imu.csv": "ferraris", "seg.json": "ferraris_seg"}),
        "diagnose": (["diagnose", "--imu", "{d}/block.csv", "--config", "{d}/block.toml", "--json"],
                     {"block.csv": "block_imu", "block.toml": "block_toml"}),
        "simulate": (["simulate", "{d}/sc.toml", "--out", "{d}/sim"], {"sc.toml": "scenario"}),
        "budget": (["budget", "{d}/sc.toml", "--json"], {"sc.toml": "scenario"}),
        "montecarlo": (["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2", "--executor", "serial",
                        "--json"], {"mc.toml": "montecarlo"}),
        "study-integration": (["study", "integration", "--steps", "0.1,0.05", "--duration", "2", "--json"], {}),
        "study-damping": (["study", "damping", "--duration", "600", "--json"], {}),
        "study-quantization": (["study", "quantization", "--lsbs", "1", "--cycles", "10", "--periods", "2",
                                "--runs", "1", "--workers", "1", "--json"], {}),
        "study-wordlength": (["study", "wordlength", "--cycles", "0.01", "--bits", "16", "--freqs", "2",
                              "--duration", "0.5", "--json"], {}),
        "study-methods": (["study", "methods", "--steps", "0.1", "--duration", "1", "--time-updates", "0",
                           "--json"], {}),
        "study-requirements": (["study", "requirements", "--no-verify", "--json"], {}),
        "study-bandwidth": (["study", "bandwidth", "--amplitudes", "1", "--freqs", "1", "--rate", "400",
                             "--periods", "1", "--min-duration", "0.5", "--workers", "1", "--json"], {}),
    }


# ------------------------------------------------------------------ mutations of text
ODD = ["nan", "NaN", "inf", "-inf", "1e308", "-1e308", "-0", "", "abc", "1" * 400, "1e-320",
       "0x10", "1,5", "  ", "∞", "1e400", "+-1", "None", "true"]


def lines_of(t):
    return t.splitlines(keepends=True)


def sep_of(t):
    head = t.splitlines()[0] if t.strip() else ""
    return "," if "," in head else None


def mut_text(rng: random.Random, t: str, name: str):
    """returns (mutation name, content bytes|str|special)"""
    L = lines_of(t)
    n = len(L)
    is_toml = name.endswith(".toml")
    is_json = name.endswith(".json")
    choices = ["flip", "insert", "delete", "truncate", "line_del", "line_dup", "line_swap", "cell",
               "crlf", "bom", "tabs", "utf16", "gzip", "empty", "dir", "symlink_loop", "header_only",
               "time_back", "time_dup", "time_jump", "scale", "col_drop", "col_rename", "col_dup",
               "long_line", "nul"]
    if is_toml:
        choices += ["toml_deep", "toml_huge_array", "toml_unicode_key", "toml_dup_key", "toml_dup_table",
                    "toml_value"] * 3
    if is_json:
        choices += ["json_value"] * 4 + ["json_deep"]
    m = rng.choice(choices)
    if n == 0:
        return "empty", ""
    k = rng.randrange(1, n) if n > 1 else 0
    if m == "flip":
        bs = bytearray(t.encode("utf-8", "surrogateescape"))
        for _ in range(rng.randint(1, 4)):
            i = rng.randrange(len(bs)); bs[i] ^= 1 << rng.randrange(8)
        return m, bytes(bs)
    if m == "insert":
        i = rng.randrange(len(t)); return m, t[:i] + rng.choice([",", "\n", "-", "e", "\"", "[", "=", "9"]) + t[i:]
    if m == "delete":
        i = rng.randrange(len(t)); j = i + rng.randint(1, 20); return m, t[:i] + t[j:]
    if m == "truncate":
        return m, t[:rng.randrange(len(t))]
    if m == "line_del":
        return m, "".join(L[:k] + L[k + 1:])
    if m == "line_dup":
        return m, "".join(L[:k + 1] + [L[k]] + L[k + 1:])
    if m == "line_swap":
        j = rng.randrange(1, n) if n > 1 else 0
        L2 = list(L); L2[k], L2[j] = L2[j], L2[k]; return m, "".join(L2)
    if m == "crlf":
        return m, t.replace("\n", "\r\n")
    if m == "bom":
        return m, "\ufeff" + t
    if m == "tabs":
        return m, t.replace(",", "\t")
    if m == "utf16":
        return m, t.encode("utf-16")
    if m == "gzip":
        return m, gzip.compress(t.encode())
    if m == "empty":
        return m, ""
    if m == "dir":
        return m, "DIR"
    if m == "symlink_loop":
        return m, "LOOP"
    if m == "header_only":
        return m, "".join(L[:1])
    if m == "long_line":
        return m, "".join(L[:k] + [L[k].rstrip("\n") + ",1" * 5000 + "\n"] + L[k + 1:])
    if m == "nul":
        return m, "".join(L[:k]) + "\x00" * 50 + "".join(L[k:])
    if m == "toml_deep":
        return m, t + "\nx = " + "[" * 3000 + "]" * 3000 + "\n"
    if m == "toml_huge_array":
        return m, t + "\nhuge = [" + ",".join(["1.0"] * 200000) + "]\n"
    if m == "toml_unicode_key":
        return m, t.replace("=", "\u00e9\u263a = 1\n" + "x=", 1) if "=" in t else t
    if m == "toml_dup_key":
        eq = [i for i, l in enumerate(L) if "=" in l]
        if eq:
            i = rng.choice(eq); return m, "".join(L[:i + 1] + [L[i]] + L[i + 1:])
        return m, t
    if m == "toml_dup_table":
        tb = [l for l in L if l.startswith("[") and not l.startswith("[[")]
        if tb:
            return m, t + "\n" + rng.choice(tb)
        return m, t
    if m == "toml_value":
        eq = [i for i, l in enumerate(L) if "=" in l and not l.lstrip().startswith("#")]
        if eq:
            i = rng.choice(eq); key = L[i].split("=")[0]
            v = rng.choice(['"nan"', "nan", "inf", "-inf", "1e308", "-1", "0", '""', '"abc"', "[]", "{}",
                            '"1e9 s"', '"-5 Hz"', '"0 Hz"', "true", '"1 furlong"', "-0.0", '"1e308 m"',
                            "99999999999999999999", '"10 deg"', "1e-300"])
            L2 = list(L); L2[i] = f"{key}= {v}\n"; return f"{m}={v}", "".join(L2)
        return m, t
    if m == "json_deep":
        return m, t.rstrip()[:-1] + ', "deep": ' + "[" * 5000 + "]" * 5000 + "}"
    if m == "json_value":
        v = rng.choice(['"x"', "-1", "1e12", "null", "[]", "0", "3.5", "{}", "99999999"])
        keys = list(re.finditer(r'"(start|end)":\s*-?\d+', t))
        if keys:
            mm = rng.choice(keys)
            return f"{m}={v}", t[:mm.start()] + f'"{mm.group(1)}": {v}' + t[mm.end():]
        return m, t
    # column-aware mutations for CSV-like
    sep = sep_of(t)
    if sep is None:
        # whitespace-separated (psins, pos): cell on a random data line
        toks = L[k].split()
        if toks:
            toks[rng.randrange(len(toks))] = rng.choice(ODD) or "x"
            return "ws_cell", "".join(L[:k] + [" ".join(toks) + "\n"] + L[k + 1:])
        return m, t
    header = L[0].rstrip("\r\n").split(sep)
    rows = [l.rstrip("\r\n").split(sep) for l in L[1:]]
    ncol = len(header)
    tcol = header.index("t") if "t" in header else 0

    def emit(h, rs):
        return sep.join(h) + "\n" + "".join(sep.join(r) + "\n" for r in rs)

    if not rows:
        return m, t
    r = rng.randrange(len(rows))
    if m == "cell":
        c = rng.randrange(ncol); v = rng.choice(ODD)
        rows[r] = list(rows[r])
        if c < len(rows[r]):
            rows[r][c] = v
        return f"cell[{header[c]}]={v[:10]}", emit(header, rows)
    if m in ("time_back", "time_dup", "time_jump"):
        try:
            tv = float(rows[r][tcol])
        except Exception:
            return m, t
        if m == "time_back":
            rows[r][tcol] = repr(tv - rng.choice([0.5, 5, 1e6]))
        elif m == "time_dup" and r > 0:
            rows[r][tcol] = rows[r - 1][tcol]
        else:
            for q in range(r, len(rows)):
                try:
                    rows[q][tcol] = repr(float(rows[q][tcol]) + rng.choice([1e4, 1e9, 3600.0]))
                except Exception:
                    pass
        return m, emit(header, rows)
    if m == "scale":
        c = rng.randrange(ncol); f = rng.choice([1e3, 1e-3, -1.0, 1e6])
        for q in range(len(rows)):
            try:
                rows[q][c] = repr(float(rows[q][c]) * f)
            except Exception:
                pass
        return f"scale[{header[c]}]x{f}", emit(header, rows)
    if m == "col_drop":
        c = rng.randrange(ncol)
        return f"col_drop[{header[c]}]", emit(header[:c] + header[c + 1:], [x[:c] + x[c + 1:] for x in rows])
    if m == "col_rename":
        c = rng.randrange(ncol); h = list(header); h[c] = rng.choice(["", "X", h[c].upper(), " " + h[c], h[c] + " "])
        return f"col_rename[{header[c]}]", emit(h, rows)
    if m == "col_dup":
        c = rng.randrange(ncol)
        return f"col_dup[{header[c]}]", emit(header + [header[c]], [x + [x[c]] if c < len(x) else x for x in rows])
    return m, t


OPT_ODD = ["nan", "inf", "-inf", "-1", "0", "1e308", "-0", "", "abc", "1e-300", "99999999999", "1,2", ",,", "0.0",
           "1e400", "1,nan", "0,0", "-5,1"]


EXTRA = {
    "navigate": ["--time-offset", "--coning-samples", "--states", "--imu-axes", "--mounting",
                 "--gyro-unit", "--accel-unit", "--time-unit", "--integrator", "--gnss-date"],
    "align": ["--duration", "--start", "--heading-accuracy", "--arw", "--vrw", "--gyro-bias-sigma",
              "--accel-bias-sigma", "--max-rate-scatter", "--max-force-scatter", "--lon", "--alt"],
    "allan": ["--rate"],
    "calibrate": ["--lat", "--alt", "--rate"],
    "budget": ["--duration", "--criterion-position", "--dt"],
    "montecarlo": ["--seed", "--workers"],
    "diagnose": ["--seed", "--inject", "--init"],
    "study": [],
}


def mut_option(rng, argv):
    """replace one option value (not a {d}/ path) by an odd value, or add an extra option"""
    fam = EXTRA.get(argv[0], [])
    if fam and rng.random() < 0.5:
        opt = rng.choice(fam)
        v = rng.choice(OPT_ODD + ["1e9", "-1e9", "1e-9", "2", "7", "99", "FRD", "bogus", "1,2,3",
                                  "1e308,0,0", "nan,0,0", "2024-02-30", "0.5"])
        if argv[:2] == ["calibrate", "apply"] and opt != "--rate":
            return None
        return f"extra[{opt}]={v[:20]}", list(argv) + [opt, v]
    idx = [i for i in range(1, len(argv)) if argv[i - 1].startswith("--") and not argv[i].startswith("--")
           and "{d}" not in argv[i] and argv[i - 1] not in ("--executor",)]
    if not idx:
        return None
    i = rng.choice(idx)
    a = list(argv)
    v = rng.choice(OPT_ODD)
    if argv[i - 1] == "--init" and rng.random() < 0.7:
        parts = a[i].split(","); parts[rng.randrange(len(parts))] = rng.choice(OPT_ODD[:12] + ["95", "-200", "1e7"])
        v = ",".join(parts)
    a[i] = v
    return f"opt[{argv[i - 1]}]={v[:20]}", a


# ------------------------------------------------------------------ running
class _Slow(Exception):
    pass


def _alarm(signum, frame):
    raise _Slow()


def nan_in_outputs(folder, added):
    bad = []
    for rel in added:
        p = folder / rel
        if p.name.endswith("_innovations.csv"):
            continue                 # unused components of scalar measurements are nan by design
        if p.is_file() and p.suffix == ".csv" and p.stat().st_size < 50_000_000:
            txt = p.read_text(errors="replace")
            if re.search(r"(^|,)\s*(nan|inf|-inf)\s*(,|$)", txt, re.I | re.M):
                bad.append(rel)
        if p.is_file() and p.suffix == ".json":
            if re.search(r"\bNaN\b|Infinity", p.read_text(errors="replace")):
                bad.append(rel)
    return bad


def run_one(argv, files, folder: Path, limit):
    folder.mkdir(parents=True)
    for name, content in files.items():
        p = folder / name
        if content == "DIR":
            p.mkdir(); continue
        if content == "LOOP":
            os.symlink(folder / (name + ".b"), p); os.symlink(p, folder / (name + ".b")); continue
        if isinstance(content, str):
            p.write_bytes(content.encode("utf-8", "surrogateescape"))
        else:
            p.write_bytes(content)
    before = _snapshot(folder)
    t0 = time.perf_counter()
    signal.alarm(limit)
    try:
        result, noisy = invoke(argv, folder)
    except _Slow:
        return [("hang", f"> {limit} s")], None, time.perf_counter() - t0
    finally:
        signal.alarm(0)
    dt = time.perf_counter() - t0
    after = _snapshot(folder)
    problems = []
    exc = result.exception
    err, out = result.stderr, result.stdout
    if exc is not None and not isinstance(exc, SystemExit):
        import traceback
        if isinstance(exc, _Slow):
            return [("hang", f"> {limit} s")], result, dt
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        problems.append(("traceback", f"{type(exc).__name__}: {str(exc)[:200]} @ {tb.strip().splitlines()[-3].strip()[:200]}"))
    elif "Traceback" in out + err:
        problems.append(("traceback", "traceback in output"))
    code = result.exit_code
    added = sorted(set(after) - set(before))
    changed = sorted(k for k in before if k in after and before[k] != after[k])
    removed = sorted(set(before) - set(after))
    if changed or removed:
        problems.append(("input", f"changed {changed} removed {removed}"))
    if noisy:
        problems.append(("warning", "; ".join(f"{w.category.__name__}: {str(w.message)[:120]} "
                                              f"({Path(w.filename).name}:{w.lineno})" for w in noisy[:2])))
    lines = err.splitlines()
    if code == 0:
        if [l for l in lines if not l.startswith("warning: run degraded")]:
            problems.append(("noise", f"stderr on success: {err[:200]!r}"))
        bad = nan_in_outputs(folder, added)
        if bad:
            problems.append(("nan_result", f"NaN/inf in {bad}"))
        if re.search(r"\bNaN\b|Infinity|\bnan\b", out):
            problems.append(("nan_result", f"NaN in stdout: {out[:200]!r}"))
    elif code == 2:
        if len(lines) != 1:
            problems.append(("lines", f"{len(lines)} stderr lines: {err[-300:]!r}"))
        elif not lines[0].startswith("error: "):
            problems.append(("prefix", lines[0][:200]))
        else:
            line = lines[0]
            names = [n for n in files] + ["option", "--", "key"]
            if not any(n in line for n in names):
                problems.append(("unnamed", line[:250]))
        if re.search(r"np\.(float|int)\d*\(", err):
            problems.append(("numpy", err[:200]))
        if added:
            problems.append(("partial", f"left behind {added}"))
    elif code == 3 and len(lines) == 1 and lines[0].startswith("warning: run failed"):
        pass                         # documented: a run judged failed (see --allow-degraded)
    elif code == 1 and not problems:
        # degraded run (documented) or other
        if not lines or not lines[-1].startswith(("error", "warning", "degraded")):
            problems.append(("exit", f"exit 1: {err[-200:]!r}"))
    elif not problems:
        problems.append(("exit", f"exit {code}: {err[-200:]!r}"))
    return problems, result, dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cases", type=int, default=1000)
    ap.add_argument("--filter", default="")
    ap.add_argument("--limit", type=int, default=20)
    ap.add_argument("--json", default=None, help="write the records to this JSON file")
    ap.add_argument("--opt-frac", type=float, default=0.2)
    args = ap.parse_args()
    signal.signal(signal.SIGALRM, _alarm)
    warnings.simplefilter("ignore")
    bases, block_init = build_bases()
    cmds = {k: v for k, v in commands(block_init).items() if args.filter in k}
    names = sorted(cmds)
    rng = random.Random(args.seed)
    root = Path(tempfile.mkdtemp(prefix="strapdown_fuzz_"))
    per_cmd = collections.Counter()
    records = []
    t_all = time.perf_counter()
    for k in range(args.cases):
        cname = names[k % len(names)] if k < len(names) else rng.choice(names)
        argv, fmap = cmds[cname]
        files = {f: bases[b] for f, b in fmap.items()}
        if not fmap or rng.random() < args.opt_frac:
            mo = mut_option(rng, argv)
            if mo is None:
                continue
            mname, argv = mo
            target = None
        else:
            target = rng.choice(sorted(fmap))
            mname, content = mut_text(rng, files[target], target)
            files = dict(files); files[target] = content
        per_cmd[cname] += 1
        folder = root / f"c{k}"
        problems, result, dt = run_one(argv, files, folder, args.limit)
        rec = {"k": k, "cmd": cname, "target": target, "mutation": mname, "problems": problems,
               "exit": None if result is None else result.exit_code,
               "stderr": "" if result is None else result.stderr[-400:], "seconds": round(dt, 2)}
        records.append(rec)
        if problems:
            print(f"[{k}] {cname} {target} {mname}: {problems[0][0]}: {problems[0][1][:300]}", flush=True)
            # keep the failing folder as reproduction, drop otherwise
            (folder / "ARGV.json").write_text(json.dumps(argv))
        else:
            shutil.rmtree(folder, ignore_errors=True)
    cats = collections.Counter(p[0] for r in records for p in r["problems"][:1])
    print(f"\ncases {len(records)} in {time.perf_counter() - t_all:.0f} s; per command: {dict(per_cmd)}")
    print("exit codes:", dict(collections.Counter(r["exit"] for r in records)))
    print("problems (first per case):", dict(cats))
    print(f"failing case folders (ARGV.json in each) under {root}")
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1))


if __name__ == "__main__":
    main()
