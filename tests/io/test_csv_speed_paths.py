"""The fast paths of the CSV machinery give what the plain paths give.

* writing: the compiled ``%.17g`` renderer (:mod:`strapdown.io._csv_fast`) writes the
  bytes of the per-row Python formatting, for every kind of double (ties and
  too-close-to-call roundings included), integers and booleans; files read back bit
  for bit; the write stays atomic;
* reading: the one-pass parse of :class:`strapdown.io._csv_table.CsvTable` gives the values,
  line numbers and messages of the line-by-line reading, and hands over to it for
  every file that is not simple (comments or blank lines among the data, CRLF, BOM,
  quotes, short or long rows, bad cells);
* quantities: the pint-free conversions of :func:`strapdown.config.units._quick_quantity`
  are pint's own floats, and the usual configurations never import pint;
* the navigator's DataFrames are built without copies and equal the concatenated ones.
"""
import math
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.io import _csv_write
from strapdown.io._csv import read_csv_columns
from strapdown.io._csv_table import CsvTable
from strapdown.io._csv_write import write_columns_atomic
from strapdown.io._csv_fast import _python_digits, render_columns
from strapdown.io.gnss_csv import read_gnss, write_gnss
from strapdown.io.imu_csv import ImuData, read_imu, write_imu
from strapdown.io.trajectory_csv import TRAJECTORY_COLUMNS, read_trajectory, write_trajectory


def bits(a):
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def python_text(columns) -> bytes:
    """The reference: one printf template per row, as the plain writer does."""
    codes, values = [], []
    for c in columns:
        c = np.asarray(c)
        if c.dtype.kind == "f":
            codes.append("%.17g")
            values.append(c.astype(np.float64).tolist())
        elif c.dtype.kind in "iu":
            codes.append("%d")
            values.append(c.tolist())
        else:
            codes.append("%s")
            values.append(c.tolist())
    template = ",".join(codes) + "\n"
    return "".join(template % r for r in zip(*values)).encode()


def awkward_doubles(n, seed=0):
    rng = np.random.default_rng(seed)
    with np.errstate(over="ignore"):
        parts = [
            rng.normal(size=n),
            rng.normal(size=n) * 10.0 ** rng.integers(-320, 309, n),
            rng.integers(0, 2 ** 64, n, dtype=np.uint64).view(np.float64),   # any pattern
            np.ldexp(rng.integers(1, 2 ** 53, n).astype(float), rng.integers(-1126, 971, n)),
            rng.integers(-2 ** 53, 2 ** 53, n).astype(np.float64),
            np.round(rng.normal(size=n) * 1e6) / 1e3,
        ]
    special = [0.0, -0.0, np.nan, -np.nan, np.inf, -np.inf, 5e-324, -5e-324,
               2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
               1e16, 1e17, 1e16 - 2, 1e17 - 16, 9.999999999999999e16, 1e-4, 1e-5, 0.1,
               0.1 + 0.2, 1 / 3, 1e23, 1e22, 2.0 ** 60, 2.0 ** 57, 0.5, 1.0, 100.0, 4.35,
               123456789012345678.0, 1e15 + 0.25, 1e15 + 0.75, 1e300, 1e-300,
               np.nextafter(1.0, 2.0), np.nextafter(1.0, 0.0)]
    parts.append(np.resize(np.array(special), n))
    return parts


@pytest.mark.parametrize("seed", [0, 1])
def test_renderer_writes_the_python_bytes_for_any_double(seed):
    cols = awkward_doubles(20_000, seed)
    cols.append(np.random.default_rng(seed).uniform(size=20_000).astype(np.float32))
    fast = b"".join(bytes(m) for m in render_columns(cols, chunk_rows=4096))
    assert fast == python_text(cols)


def test_renderer_next_to_every_power_of_ten():
    # the doubles around 10^k: the 17-digit window and its carries (9.99..97e-305, 1e+23)
    vals = []
    for k in range(-323, 309):
        x = float(f"1e{k}")
        for _ in range(4):
            x = np.nextafter(x, 0.0)
        for _ in range(9):
            vals.append(x)
            x = np.nextafter(x, np.inf)
    x = np.array(vals)
    x = x[np.isfinite(x) & (x > 0)]
    assert b"".join(bytes(m) for m in render_columns([x, -x])) == python_text([x, -x])


def test_renderer_quantized_sensor_values_tie_exactly():
    # word-length quantized outputs (multiples of 2^-20 ...) have exact decimal
    # expansions: many are exact ties at the 17th digit, rounded half to even in the
    # kernel (Python's rule), not handed to Python one by one
    rng = np.random.default_rng(9)
    q = np.concatenate([np.round(rng.normal(size=20000) * 2 ** 20) / 2 ** 20
                        * 10.0 ** rng.integers(-6, 3, 20000),
                        np.round(rng.normal(size=20000) * 2 ** 30) / 2 ** 24,
                        (np.arange(20000) + 0.5) * 0.5, 1e15 + np.arange(20000) * 0.125])
    assert "%.17g" % -4.88758087158203125e-05 == "-4.8875808715820312e-05"   # a tie
    assert b"".join(bytes(m) for m in render_columns([q, -q])) == python_text([q, -q])


def test_renderer_ties_and_python_digits():
    # x.25 and x.75 near 1e15 have 18 significant digits ending in 5: exact ties at the
    # 17th digit (round half to even)
    ties = 1e15 + np.arange(2000) * 0.25
    assert "%.17g" % (1e15 + 0.25) == "1000000000000000.2"
    assert "%.17g" % (1e15 + 0.75) == "1000000000000000.8"
    text = b"".join(bytes(m) for m in render_columns([ties, -ties], chunk_rows=1000))
    assert text == python_text([ties, -ties])
    assert _python_digits(1e15 + 0.25) == (10000000000000002, 15)


def test_renderer_integers_and_booleans():
    i64 = np.array([0, -1, 1, 9, 10, -10, np.iinfo(np.int64).min, np.iinfo(np.int64).max])
    cols = [i64, np.arange(8, dtype=np.uint16), np.arange(8, dtype=np.int32) - 4,
            np.array([True, False] * 4), np.linspace(-1, 1, 8)]
    assert b"".join(bytes(m) for m in render_columns(cols)) == python_text(cols)


def test_write_columns_fast_and_plain_files_are_identical(tmp_path):
    cols = awkward_doubles(3000, 2) + [np.arange(3000), np.arange(3000) % 3 == 0]
    names = [f"c{j}" for j in range(len(cols))]
    write_columns_atomic(names, cols, tmp_path / "fast.csv", comments=["a", "b\nc"],
                         fast=True)
    write_columns_atomic(names, cols, tmp_path / "plain.csv", comments=["a", "b\nc"],
                         fast=False)
    fast = (tmp_path / "fast.csv").read_bytes()
    assert fast == (tmp_path / "plain.csv").read_bytes()
    assert fast.startswith(b"# a\n# b\n# c\nc0,c1,")


def test_default_choice_of_renderer(tmp_path, monkeypatch):
    calls = []
    import strapdown.io._csv_fast as fast_module
    real = fast_module.render_columns

    def spy(columns, *a, **k):
        calls.append(len(columns[0]))
        return real(columns, *a, **k)

    monkeypatch.setattr(fast_module, "render_columns", spy)
    x = np.linspace(0, 1, _csv_write.FAST_MIN_ROWS)
    write_columns_atomic(["x"], [x], tmp_path / "big.csv")
    write_columns_atomic(["x"], [x[:10]], tmp_path / "small.csv")
    write_columns_atomic(["x"], [x], tmp_path / "g.csv", "%.6g")          # other format
    write_columns_atomic(["x", "s"], [x, np.array(["a"] * len(x), dtype=object)],
                         tmp_path / "text.csv")                         # a text column
    assert calls == [len(x)]


def test_trajectory_written_by_the_renderer_reads_back_bit_exact(tmp_path):
    n = 5000
    rng = np.random.default_rng(3)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    cols = {"lat": rng.uniform(-89, 89, n), "lon": rng.uniform(-180, 180, n),
            "alt": rng.normal(100, 1e3, n), "VN": rng.normal(size=n), "VE": rng.normal(size=n),
            "VD": rng.normal(size=n) * 1e-20, "roll": rng.uniform(-180, 180, n),
            "pitch": rng.uniform(-89, 89, n), "heading": rng.uniform(0, 360, n),
            "q_w": q[:, 0], "q_x": q[:, 1], "q_y": q[:, 2], "q_z": q[:, 3]}
    df = pd.DataFrame(cols, index=pd.Index(np.cumsum(rng.uniform(1e-3, 0.1, n)), name="t"))
    df.attrs["time_origin"] = "gps"
    path = tmp_path / "traj.csv"
    write_trajectory(df, path)
    assert path.read_text().startswith("# time_origin: gps\n" + ",".join(TRAJECTORY_COLUMNS))
    back = read_trajectory(path)
    assert back.attrs["time_origin"] == "gps"
    assert np.array_equal(bits(back.index), bits(df.index))
    for c in df.columns:
        assert np.array_equal(bits(back[c]), bits(df[c])), c


def test_imu_and_gnss_round_trip_through_the_fast_paths(tmp_path):
    n = 4000
    rng = np.random.default_rng(4)
    t = np.arange(n) * 0.01 + 1 / 3
    imu = ImuData(t=t, kind="increments", gyro=rng.normal(size=(n, 3)) * 1e-4,
                  accel=rng.normal(size=(n, 3)) * 1e-2 + [0, 0, -0.098])
    write_imu(imu, tmp_path / "imu.csv")
    back = read_imu(tmp_path / "imu.csv")
    for a, b in ((back.t, imu.t), (back.gyro, imu.gyro), (back.accel, imu.accel)):
        assert np.array_equal(bits(a), bits(b))
    g = pd.DataFrame({"lat": 45 + rng.normal(size=n) * 1e-5, "lon": 7 + rng.normal(size=n) * 1e-5,
                      "alt": rng.normal(size=n), "sigma_n": 1.5, "sigma_e": 1.5,
                      "sigma_d": 3.0, "mode": ["fix"] * n}, index=pd.Index(t, name="t"))
    write_gnss(g, tmp_path / "g.csv")
    gb = read_gnss(tmp_path / "g.csv")
    assert list(gb["mode"]) == ["fix"] * n
    for c in ("lat", "lon", "alt", "sigma_n"):
        assert np.array_equal(bits(gb[c]), bits(g[c]))


def test_fast_write_failure_leaves_no_file(tmp_path, monkeypatch):
    import strapdown.io._csv_fast as fast_module

    def broken(columns, *a, **k):
        yield memoryview(b"1,2\n")
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(fast_module, "render_columns", broken)
    path = tmp_path / "t.csv"
    path.write_text("old\n")
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_columns_atomic(["a"], [np.zeros(5000)], path)
    assert path.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["t.csv"]


def near_ties(count=40):
    """Doubles whose scaled value y = x 10^21 (17 digits at k = -5) has the fraction
    1/2 + 2^-47: within the kernel's error margin of a tie without being one.
    x = M 2^-68 with M 5^21 = 2^46 + 1 (mod 2^47)."""
    mod = 1 << 47
    r = ((1 << 46) + 1) * pow(5 ** 21, -1, mod) % mod
    ms = [r + j * mod for j in range(32, 64)][:count]
    return np.array([math.ldexp(float(m), -68) for m in ms])


def test_renderer_hands_too_close_calls_to_python(monkeypatch):
    import strapdown.io._csv_fast as fast_module
    x = near_ties()
    calls = []
    real = fast_module._python_digits

    def spy(v):
        calls.append(v)
        return real(v)

    monkeypatch.setattr(fast_module, "_python_digits", spy)
    cols = [x, np.linspace(0, 1, len(x)), -x]
    assert b"".join(bytes(m) for m in render_columns(cols)) == python_text(cols)
    assert len(calls) == 2 * len(x)           # every near tie, nothing else
    calls.clear()
    list(render_columns(awkward_doubles(1000, 6)))
    assert calls == []                         # random doubles: the kernel alone


def test_core_writes_and_reads_without_pyarrow(tmp_path):
    code = (
        "import sys; sys.modules['pyarrow'] = None\n"
        "import numpy as np, pandas as pd, hashlib\n"
        "from strapdown.io.imu_csv import ImuData, write_imu, read_imu\n"
        "n = 3000; t = np.arange(n) * 0.005; r = np.random.default_rng(1)\n"
        "imu = ImuData(t=t, kind='increments', gyro=r.normal(size=(n, 3)) * 1e-5,\n"
        "              accel=r.normal(size=(n, 3)) * 1e-3)\n"
        f"write_imu(imu, {str(tmp_path / 'a.csv')!r})\n"
        f"back = read_imu({str(tmp_path / 'a.csv')!r})\n"
        "assert np.array_equal(back.gyro, imu.gyro) and np.array_equal(back.t, imu.t)\n"
        "print('pyarrow' in sys.modules and sys.modules['pyarrow'] is not None)\n")
    assert run_python(code).strip() == "False"
    n = 3000
    t = np.arange(n) * 0.005
    r = np.random.default_rng(1)
    write_imu(ImuData(t=t, kind="increments", gyro=r.normal(size=(n, 3)) * 1e-5,
                      accel=r.normal(size=(n, 3)) * 1e-3), tmp_path / "b.csv")
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


# ------------------------------------------------------------------------- reading
@pytest.fixture
def slow(monkeypatch):
    """Switch the one-pass parse off: the line-by-line reading only."""
    def use_slow():
        monkeypatch.setattr(CsvTable, "_try_fast", lambda self: False)
    return use_slow


IMU_HEAD = "t,dtheta_x,dtheta_y,dtheta_z,dv_x,dv_y,dv_z"


def imu_lines(n=50):
    rng = np.random.default_rng(5)
    rows = []
    for k in range(n):
        v = rng.normal(size=6) * [1e-4, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3] + [0, 0, 0, 0, 0, -0.098]
        rows.append(",".join(["%.17g" % (0.01 * k)] + ["%.17g" % x for x in v]))
    return [IMU_HEAD] + rows


def variants():
    base = imu_lines()
    yield "plain", "\n".join(base) + "\n"
    yield "no final newline", "\n".join(base)
    yield "leading comments", "# time_origin: gps\n#\n\n" + "\n".join(base) + "\n"
    yield "comment inside", "\n".join(base[:10] + ["# pause"] + base[10:]) + "\n"
    yield "blank inside", "\n".join(base[:10] + ["", "   "] + base[10:]) + "\n"
    yield "indented comment", "\n".join(base[:10] + ["  # x,1,2,3,4,5,6"] + base[10:]) + "\n"
    yield "crlf", "\r\n".join(base) + "\r\n"
    yield "bom", "\ufeff" + "\n".join(base) + "\n"
    yield "trailing comma", "\n".join(base[:5] + [base[5] + ","] + base[6:]) + "\n"
    yield "trailing blank lines", "\n".join(base) + "\n\n\n"
    yield "quoted header", '"t","dtheta_x",dtheta_y,dtheta_z,dv_x,dv_y,dv_z\n' + \
        "\n".join(base[1:]) + "\n"
    yield "extra text column", "\n".join([base[0] + ",note"] + [r + ",ok" for r in base[1:]])


@pytest.mark.parametrize("name,text", list(variants()), ids=[v[0] for v in variants()])
def test_one_pass_read_equals_line_by_line_read(tmp_path, slow, name, text):
    path = tmp_path / "imu.csv"
    path.write_bytes(text.encode())
    fast = read_imu(path)
    table = CsvTable.open(path)
    table.read(["t"])
    lines_fast = table.lines.copy()
    slow()
    ref = read_imu(path)
    ref_table = CsvTable.open(path)
    ref_table.read(["t"])
    assert np.array_equal(lines_fast, ref_table.lines)
    for a, b in ((fast.t, ref.t), (fast.gyro, ref.gyro), (fast.accel, ref.accel)):
        assert np.array_equal(bits(a), bits(b))


def bad_variants():
    base = imu_lines(30)
    fields = base[7].split(",")
    yield "text cell", base[:7] + [",".join(fields[:2] + ["abc"] + fields[3:])] + base[8:]
    yield "nan", base[:5] + [base[5].rsplit(",", 1)[0] + ",nan"] + base[6:]
    yield "inf", base[:5] + [base[5].rsplit(",", 1)[0] + ",inf"] + base[6:]
    yield "empty", base[:5] + [base[5].rsplit(",", 1)[0] + ","] + base[6:]
    yield "short row", base[:9] + [base[9].rsplit(",", 2)[0]] + base[10:]
    yield "long row", base[:9] + [base[9] + ",1,2"] + base[10:]
    yield "bool", base[:4] + [base[4].rsplit(",", 1)[0] + ",True"] + base[5:]
    yield "comment then bad", base[:3] + ["# c"] + base[3:12] + ["1e-3,x,1,1,1,1,1"] + base[12:]
    yield "decreasing t", base[:6] + [base[3]] + base[7:]
    yield "one row", base[:2]
    yield "header only", base[:1]


@pytest.mark.parametrize("name,lines", list(bad_variants()), ids=[v[0] for v in bad_variants()])
def test_messages_are_those_of_the_line_by_line_reading(tmp_path, slow, name, lines):
    path = tmp_path / "imu.csv"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as fast:
        read_imu(path)
    slow()
    with pytest.raises(InputError) as ref:
        read_imu(path)
    assert str(fast.value) == str(ref.value)
    assert "line" in str(fast.value) or "rows" in str(fast.value)


def test_bad_cell_message_names_line_and_column(tmp_path):
    lines = imu_lines(20)
    lines[12] = lines[12].rsplit(",", 1)[0] + ",oops"
    path = tmp_path / "imu.csv"
    path.write_text("# c\n" + "\n".join(lines) + "\n")
    with pytest.raises(InputError) as info:
        read_imu(path)
    assert str(info.value) == (f"{path}, line 14, column 'dv_z': not a number: 'oops'; "
                               "expected a number")


def test_read_csv_columns_line_numbers_without_full_scan(tmp_path):
    path = tmp_path / "x.csv"
    path.write_text("# a\n# b\nt,x\n" + "".join(f"{k},{k * 0.5}\n" for k in range(100)))
    data, table = read_csv_columns(path, ["t", "x"])
    assert table._scanned is None                  # the one-pass parse sufficed
    assert table.line(0) == 4 and table.line(99) == 103 and table.line(-1) == 103
    assert table.lines_span() == "lines 4-103"
    assert table.leading_comments() == ["# a", "# b"]
    assert np.array_equal(data["x"], np.arange(100) * 0.5)
    assert table.text(5) == "5,2.5"                # the line index on demand


# ------------------------------------------------------------------------- units
def test_quick_units_are_pints_floats():
    from strapdown.config import units as config
    rng = np.random.default_rng(6)
    values = np.r_[rng.normal(size=40) * 10.0 ** rng.integers(-8, 8, 40), 0.0, 1.0, 5, 50,
                   0.15, 1e-300]
    reg = config.get_ureg()
    for target, table in config._QUICK_UNITS.items():
        for unit, factor in table.items():
            q = reg.Quantity(1.0, reg.parse_units(config._prepare(unit, gravity=True)))
            assert q.to(config._target(target).units).magnitude == factor, (unit, target)
            for v in values:
                text = f"{float(v)!r} {unit}"
                quick = config._quick_quantity(text, target)
                saved = dict(config._QUICK_UNITS)
                config._QUICK_UNITS.clear()
                try:
                    ref = config.parse_quantity(text, target)        # through pint
                finally:
                    config._QUICK_UNITS.update(saved)
                assert quick is not None and bits([quick]) == bits([ref]), (text, target)


def test_quick_units_leave_the_rest_to_pint():
    from strapdown.config import ConfigError, parse_quantity
    from strapdown.config.units import _quick_quantity
    assert _quick_quantity("1/131 deg/s", "rad/s") is None
    assert _quick_quantity("5 m", "s") is None                   # wrong dimension
    assert _quick_quantity("nan s", "s") is None
    assert _quick_quantity("5", "", bare_unit="ppm") is None
    assert parse_quantity("5", "", bare_unit="ppm") == pytest.approx(5e-6)
    with pytest.raises(ConfigError, match="wrong dimension"):
        parse_quantity("5 m", "s")


def run_python(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, env=env).stdout


def test_common_configurations_need_no_pint_and_inertial_no_estimation(tmp_path):
    cfg = tmp_path / "nav.toml"
    cfg.write_text('[integration]\nstates = 21\ndt_cov = "5 ms"\n'
                   'lever_arm = ["0 m", "0 m", "0 m"]\n')
    out = run_python(
        "import sys\n"
        "from strapdown.workflows.navigate import load_navigate_config\n"
        "print('estimation' if 'strapdown.estimation' in sys.modules else 'no estimation')\n"
        "load_navigate_config(None, integration=False)\n"
        "print('estimation' if 'strapdown.estimation' in sys.modules else 'no estimation')\n"
        f"nav, integ = load_navigate_config({str(cfg)!r})\n"
        "print(integ['dt_cov'], integ['states'])\n"
        "print('pint' if 'pint' in sys.modules else 'no pint')\n")
    assert out.split("\n")[:4] == ["no estimation", "no estimation", "0.005 21", "no pint"]


def test_io_package_is_lazy():
    out = run_python("import sys, strapdown.io.imu_csv\n"
                     "print(sorted(m for m in ('strapdown.io.kingston', 'strapdown.io.rosbag', "
                     "'scipy.io') if m in sys.modules))\n"
                     "import strapdown.io as io\n"
                     "print(io.read_nmea.__module__, io.rtklib_pos.__name__)\n")
    assert out.split("\n")[:2] == ["[]", "strapdown.io.nmea strapdown.io.rtklib_pos"]


# ------------------------------------------------------------------------- navigator
def test_navigate_frame_is_the_concatenated_one_without_copies():
    from strapdown.mechanization.navigator import TRAJECTORY_COLUMNS as NAV_COLUMNS
    from strapdown.mechanization.navigator import (Navigator, NavigatorConfig, initial_row,
                                                   navigate, prepend_initial,
                                                   trajectory_frame)
    pva = dict(lat=45.0, lon=30.0, alt=100.0, VN=1.0, VE=0.0, VD=0.0, roll=0.5, pitch=-0.2,
               heading=359.9)
    rng = np.random.default_rng(7)
    n, dt = 3001, 0.005
    t = np.arange(n) * dt
    g = rng.normal(0, 1e-6, (n, 3)) + [5e-7, 0, -5e-7]
    a = rng.normal(0, 1e-4, (n, 3)) + [0, 0, -9.806 * dt]
    imu = pd.DataFrame(np.hstack((g, a)), columns=["dtheta_x", "dtheta_y", "dtheta_z",
                                                   "dv_x", "dv_y", "dv_z"],
                       index=pd.Index(t, name="t"))
    cfg = NavigatorConfig(coning_samples=2)
    got = navigate(imu, pva, cfg)
    rows = Navigator(pva, cfg).process_arrays(t, g, a)
    ref = pd.concat([initial_row(pva, t[0]), trajectory_frame(rows)])
    pd.testing.assert_frame_equal(got, ref, check_exact=True)
    assert list(got.columns) == NAV_COLUMNS and got.index.name == "t"
    assert all(got[c].to_numpy().flags.c_contiguous for c in got.columns)
    assert np.shares_memory(got.to_numpy(), got["q_z"].to_numpy())   # one block: a view
    pd.testing.assert_frame_equal(prepend_initial(pva, t[0], trajectory_frame(rows)), ref,
                                  check_exact=True)
    assert (got["heading"] < 360.0).all() and (got["heading"] >= 0.0).all()


def test_merge_epochs_is_concat_sort_and_last_duplicate():
    from strapdown.workflows.navigate_memory import _merge_epochs
    rng = np.random.default_rng(8)
    for _ in range(100):
        tr = np.unique(np.round(rng.uniform(0, 10, rng.integers(0, 30)), 2))
        te = np.unique(np.round(rng.uniform(0, 10, rng.integers(0, 8)), 2))
        if len(tr) and rng.random() < 0.5:
            te = np.unique(np.r_[te, tr[:2] + rng.choice([0.0, 1e-10, 5e-9])])
        traj = pd.DataFrame(rng.normal(size=(len(tr), 2)), columns=["a", "b"],
                            index=pd.Index(tr, name="t"))
        ep = pd.DataFrame(rng.normal(size=(len(te), 3)), columns=["a", "b", "c"],
                          index=pd.Index(te, name="t"))
        got = _merge_epochs(traj, ep)
        if ep.empty:
            ref = traj
        else:
            tt, rr = ep.index.to_numpy(), traj.index.to_numpy()
            j = np.clip(np.searchsorted(tt, rr), 1, len(tt)) if len(tt) > 1 else \
                np.zeros(len(rr), int)
            near = np.abs(rr - tt[np.clip(j, 0, len(tt) - 1)]) <= 1e-9
            if len(tt) > 1:
                near |= np.abs(rr - tt[j - 1]) <= 1e-9
            m = pd.concat([traj[~near], ep[["a", "b"]]]).sort_index(kind="stable")
            ref = m[~m.index.duplicated(keep="last")]
        pd.testing.assert_frame_equal(got, ref, check_exact=True)
