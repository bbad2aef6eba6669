"""The generated case tables: valid bases x corruptions x commands, by area.

Areas: ``imu`` (IMU readers), ``aid`` (GNSS/odometer/baro/truth readers), ``opt``
(``--init``, numeric and choice options, unknown options, options of the wrong mode),
``toml`` (configuration files), ``out`` (output paths). A case id is
``area/command/base/corruption``.
"""
from __future__ import annotations

import itertools
import json
import os
from pathlib import Path

from . import corrupt as C
from .harness import FOLDER, Case

INIT = "50.45,30.52,180,0,0,0,0,0,30"

# ------------------------------------------------------------------------------ IMU readers
#: columns of the two generic bases: (gyro column, accel column)
KIND_COLS = {"inc": ("dtheta_x", "dv_z"), "rates": ("gyro_x", "accel_z")}


def _imu_base(kind: str, static: bool):
    if kind == "inc":
        return (lambda b: b.static_inc) if static else (lambda b: b.imu_inc)
    return (lambda b: b.static_rates) if static else (lambda b: b.imu_rates)


def imu_corruptions(kind: str):
    """(name, text -> content, expected substrings beyond the file name)."""
    g, a = KIND_COLS[kind]
    inc_names = {"gyro_x": "dtheta_x", "gyro_y": "dtheta_y", "gyro_z": "dtheta_z",
                 "accel_x": "dv_x", "accel_y": "dv_y", "accel_z": "dv_z"}
    rate_names = {v: k for k, v in inc_names.items()}
    out = [
        ("non_number", lambda t: C.set_cell(t, 7, g, "abc"), ["line 7", f"'{g}'"]),
        ("nan", lambda t: C.set_cell(t, 7, g, "nan"), ["line 7", f"'{g}'"]),
        ("inf", lambda t: C.set_cell(t, 7, a, "inf"), ["line 7", f"'{a}'"]),
        ("minus_inf", lambda t: C.set_cell(t, 7, a, "-inf"), ["line 7", f"'{a}'"]),
        ("empty_cell", lambda t: C.set_cell(t, 7, g, ""), ["line 7", f"'{g}'"]),
        ("time_non_number", lambda t: C.set_cell(t, 7, "t", "x1"), ["line 7", "'t'"]),
        ("time_nan", lambda t: C.set_cell(t, 7, "t", "nan"), ["line 7", "'t'"]),
        ("short_row", lambda t: C.drop_field(t, 7), ["line 7"]),
        ("long_row", lambda t: C.add_field(t, 7), ["line 7"]),
        ("dup_time", lambda t: C.set_cell(t, 7, "t", C.get_cell(t, 6, "t")), ["line 7", "'t'"]),
        ("time_back", lambda t: C.set_cell(t, 7, "t", C.get_cell(t, 4, "t")), ["line 7", "'t'"]),
        ("gap", lambda t: C.delete_lines(t, 7, 40), ["line 7", "'t'"]),
        ("missing_gyro_col", lambda t: C.drop_column(t, g), [f"'{g}'"]),
        ("missing_accel_col", lambda t: C.drop_column(t, a), [f"'{a}'"]),
        ("missing_time_col", lambda t: C.drop_column(t, "t"), ["'t'"]),
        ("latin1_cell", lambda t: C.latin1_cell(t, 7, g), ["line 7"]),
        ("header_only", lambda t: C.keep_lines(t, 1), []),
        ("one_row", lambda t: C.keep_lines(t, 2), []),
        ("empty", lambda t: "", []),
        ("binary_junk", lambda t: C.junk(), []),
        ("unknown_header", lambda t: C.rename(t, {"t": "time", g: "wx", a: "az"}), []),
    ]
    if kind == "rates":
        out += [
            ("force_1000x", lambda t: C.scale_columns(t, ["accel_x", "accel_y", "accel_z"], 1e3),
             ["accel"]),
            ("rates_under_increment_headers", lambda t: C.rename(t, inc_names), ["dv"]),
        ]
    else:
        out += [
            ("increments_under_rate_headers", lambda t: C.rename(t, rate_names), ["accel"]),
        ]
    return out


CALIBRATE_SUBSET = {"non_number", "nan", "short_row", "dup_time", "time_back", "gap",
                    "missing_accel_col", "header_only", "binary_junk", "latin1_cell",
                    "force_1000x"}


def _imu_commands():
    """command -> (argv with the IMU at {d}/imu.csv, extra files, static base?)."""
    return {
        "navigate": (["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out",
                      "{d}/out.csv"], {}, False),
        "convert": (["convert", "{d}/imu.csv", "{d}/out.parquet", "--what", "imu"], {}, False),
        "allan": (["allan", "{d}/imu.csv", "--emit-config", "{d}/noise.toml"], {}, True),
        "align": (["align", "--imu", "{d}/imu.csv", "--lat", "50.45", "--plot",
                   "{d}/align.png"], {}, True),
        "calibrate-apply": (["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                             "{d}/cal.toml", "--out", "{d}/out.csv"],
                            {"cal.toml": lambda b: b.calibration_toml}, False),
        "calibrate-multi": (["calibrate", "multi-position", "--imu", "{d}/imu.csv", "--out",
                             "{d}/cal.toml"], {}, True),
        "calibrate-reference": (["calibrate", "reference", "--imu", "{d}/imu.csv",
                                 "--reference", "{d}/ref.csv", "--out", "{d}/cal.toml"],
                                {"ref.csv": lambda b: b.imu_rates}, False),
    }


def imu_cases() -> list[Case]:
    cases = []
    commands = _imu_commands()
    for (cmd, (argv, extra, static)), kind in itertools.product(commands.items(),
                                                               ("inc", "rates")):
        if cmd == "calibrate-apply" and kind == "inc":
            continue                     # apply reads rate files
        if cmd in ("calibrate-multi", "calibrate-reference") and kind == "inc":
            continue
        base = _imu_base(kind, static)
        for name, fn, expect in imu_corruptions(kind):
            if cmd.startswith("calibrate") and name not in CALIBRATE_SUBSET:
                continue                 # same reader as navigate: a subset keeps the suite fast
            files = {"imu.csv": (lambda b, fn=fn, base=base: fn(base(b))), **extra}
            cases.append(Case(f"imu/{cmd}/{kind}/{name}", argv, files, ["imu.csv", *expect]))
    # the session calibration reads its own (static poses) record
    for name, fn, expect in [c for c in imu_corruptions("rates") if c[0] in CALIBRATE_SUBSET]:
        files = {"imu.csv": (lambda b, fn=fn: fn(b.cal_imu)),
                 "seg.json": lambda b: b.cal_segments}
        cases.append(Case(f"imu/calibrate-session/rates/{name}",
                          ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                           "{d}/seg.json", "--out", "{d}/cal.toml"], files,
                          ["imu.csv", *expect]))
    # units and declarations of the file
    nav = commands["navigate"][0]
    units = [
        ("rate_gyro_unit_on_increments", "inc", ["--gyro-unit", "deg/s"], ["--gyro-unit"]),
        ("increment_accel_unit_on_rates", "rates", ["--accel-unit", "m/s"], ["--accel-unit"]),
        ("unknown_gyro_unit", "rates", ["--gyro-unit", "furlong/s"], ["--gyro-unit"]),
        ("length_as_accel_unit", "rates", ["--accel-unit", "m"], ["--accel-unit"]),
        ("unknown_time_unit", "rates", ["--time-unit", "fortnight"], ["--time-unit"]),
        ("time_unit_ks_gap", "rates", ["--time-unit", "ks"], ["--time-unit"]),
        ("bad_axes", "rates", ["--imu-axes", "FRX"], ["--imu-axes"]),
        ("left_handed_axes", "rates", ["--imu-axes", "FRU"], ["--imu-axes"]),
        ("mounting_two_fields", "rates", ["--mounting", "1,2"], ["--mounting"]),
        ("mounting_non_number", "rates", ["--mounting", "a,b,c"], ["--mounting"]),
        ("columns_unknown_name", "rates", ["--columns", "t=time,bogus=wx"], ["--columns"]),
        ("columns_missing_in_file", "rates", ["--columns", "gyro_x=wx"], ["wx"]),
        ("accel_unit_g_on_m_s2", "rates", ["--accel-unit", "g"], ["accel"]),
    ]
    for name, kind, opts, expect in units:
        cases.append(Case(f"imu/navigate/{kind}/{name}", nav + opts,
                          {"imu.csv": _imu_base(kind, False)}, expect))
    # other formats, through navigate and convert
    formats = [
        ("parquet_nan", "imu.parquet",
         lambda b: b.parquet_of(C.set_cell(b.imu_inc, 7, "dtheta_x", "nan")), ["imu.parquet",
                                                                               "'dtheta_x'"]),
        ("parquet_dup_time", "imu.parquet",
         lambda b: b.parquet_of(C.set_cell(b.imu_inc, 7, "t", C.get_cell(b.imu_inc, 6, "t"))),
         ["imu.parquet", "'t'"]),
        ("parquet_missing_col", "imu.parquet",
         lambda b: b.parquet_of(C.drop_column(b.imu_inc, "dv_z")), ["imu.parquet", "'dv_z'"]),
        ("parquet_truncated_15_bytes", "imu.parquet", lambda b: b.imu_parquet[:15],
         ["imu.parquet"]),
        ("parquet_junk", "imu.parquet", lambda b: b"PAR1" + C.junk(200) + b"PAR1",
         ["imu.parquet"]),
        ("kfgins_non_number", "imu.txt",
         lambda b: C.replace_line(b.imu_kfgins, 7, b.imu_kfgins.splitlines()[6]
                                  .replace(" ", " x", 1)), ["imu.txt", "line 7"]),
        ("kfgins_short_row", "imu.txt",
         lambda b: C.replace_line(b.imu_kfgins, 7, " ".join(b.imu_kfgins.splitlines()[6]
                                                            .split()[:5])), ["imu.txt",
                                                                             "line 7"]),
        ("kfgins_time_back", "imu.txt",
         lambda b: C.replace_line(b.imu_kfgins, 7, " ".join(
             [b.imu_kfgins.splitlines()[2].split()[0]] + b.imu_kfgins.splitlines()[6].split()[1:])),
         ["imu.txt", "line 7"]),
        ("kfgins_nan", "imu.txt",
         lambda b: C.replace_line(b.imu_kfgins, 7, " ".join(
             b.imu_kfgins.splitlines()[6].split()[:3] + ["nan"]
             + b.imu_kfgins.splitlines()[6].split()[4:])), ["imu.txt", "line 7"]),
        ("psins_non_number", "log.imu",
         lambda b: C.replace_line(b.imu_psins, 12, "1 2 x 4 5 6"), ["log.imu", "line 12"]),
        ("psins_short_row", "log.imu",
         lambda b: C.replace_line(b.imu_psins, 12, "1 2 3 4 5"), ["log.imu", "line 12"]),
        ("psins_bad_parameter_line", "log.imu",
         lambda b: C.replace_line(b.imu_psins, 6, "50.45 30.52 abc 0 20 9.8"),
         ["log.imu", "line 6"]),
        ("psins_truncated_header", "log.imu", lambda b: C.keep_lines(b.imu_psins, 5),
         ["log.imu"]),
        ("mat_wrong_variables", "imu.mat", lambda b: _mat({"foo": [[1.0, 2.0]]}), ["imu.mat"]),
        ("mat_wrong_shape", "imu.mat", lambda b: _mat({"imu": [[1.0, 2.0, 3.0]]}), ["imu.mat"]),
        ("mat_truncated", "imu.mat", lambda b: _mat({"imu": [[1.0] * 7] * 5})[:150],
         ["imu.mat"]),
        ("ubx_junk", "imu.ubx", lambda b: b"\xb5\x62\x10\x03\x40\x00" + C.junk(80), ["imu.ubx"]),
        ("ubx_no_imu_messages", "imu.ubx",
         lambda b: _ubx(0x01, 0x07, bytes(92)) * 3, ["imu.ubx"]),
        ("binary_junk_bin", "imu.bin", lambda b: C.junk(4000, seed=3), ["imu.bin"]),
        ("folder_instead_of_file", "imu.csv", lambda b: FOLDER, ["imu.csv"]),
    ]
    for (name, fname, fn, expect), (cmd, argv) in itertools.product(formats, [
            ("navigate", ["navigate", "--imu", "{d}/F", "--init", INIT, "--out", "{d}/out.csv"]),
            ("convert", ["convert", "{d}/F", "{d}/out.csv", "--what", "imu"])]):
        content = fn if name != "folder_instead_of_file" else FOLDER
        cases.append(Case(f"imu/{cmd}/format/{name}", [a.replace("F", fname) if a == "{d}/F"
                                                       else a for a in argv],
                          {fname: content}, expect))
    # a missing file, for every IMU command
    for cmd, (argv, extra, _) in commands.items():
        cases.append(Case(f"imu/{cmd}/missing_file", [a.replace("imu.csv", "nope.csv")
                                                      for a in argv], dict(extra),
                          ["nope.csv"]))
    # headerless with --columns
    hl = ["navigate", "--imu", "{d}/imu.txt", "--init", INIT, "--out", "{d}/out.csv",
          "--columns", "t,accel_x,accel_y,accel_z,gyro_x,gyro_y,gyro_z", "--time-unit", "s"]
    for name, fn, expect in [
            ("headerless_non_number", lambda b: C.replace_line(b.imu_headerless, 7,
                                                               "0.12,1,2,x,4,5,6"), ["line 7"]),
            ("headerless_short_row", lambda b: C.replace_line(b.imu_headerless, 7, "0.12,1,2,3,4,5"),
             ["line 7"]),
            ("headerless_too_few_names", lambda b: b.imu_headerless, ["missing column"]),
            ("headerless_unknown_name", lambda b: b.imu_headerless, ["'gyro_z'"])]:
        argv = list(hl)
        if name == "headerless_too_few_names":
            argv[argv.index("--columns") + 1] = "t,accel_x,accel_y,accel_z,gyro_x"
        if name == "headerless_unknown_name":
            argv[argv.index("--columns") + 1] = "t,accel_x,accel_y,accel_z,gyro_x,gyro_y,bogus"
        cases.append(Case(f"imu/navigate/headerless/{name}", argv, {"imu.txt": fn},
                          ["imu.txt", *expect]))
    return cases


def _mat(variables: dict) -> bytes:
    import io

    import numpy as np
    from scipy.io import savemat
    buf = io.BytesIO()
    savemat(buf, {k: np.asarray(v, dtype=float) for k, v in variables.items()})
    return buf.getvalue()


def _ubx(cls: int, mid: int, payload: bytes) -> bytes:
    body = bytes([cls, mid, len(payload) & 0xFF, len(payload) >> 8]) + payload
    a = b = 0
    for x in body:
        a = (a + x) & 0xFF
        b = (b + a) & 0xFF
    return b"\xb5\x62" + body + bytes([a, b])


# ------------------------------------------------------------------------------ aiding readers
def _far_lat(text: str) -> str:
    return C.map_column(text, "lat", lambda v: v + 10.0)     # ~1110 km north


def gnss_corruptions():
    return [
        ("non_number_lat", lambda t: C.set_cell(t, 4, "lat", "abc"), ["line 4", "'lat'"]),
        ("nan_lon", lambda t: C.set_cell(t, 4, "lon", "nan"), ["line 4", "'lon'"]),
        ("inf_alt", lambda t: C.set_cell(t, 4, "alt", "inf"), ["line 4", "'alt'"]),
        ("empty_lat", lambda t: C.set_cell(t, 4, "lat", ""), ["line 4", "'lat'"]),
        ("short_row", lambda t: C.drop_field(t, 4), ["line 4"]),
        ("long_row", lambda t: C.add_field(t, 4), ["line 4"]),
        ("dup_time", lambda t: C.set_cell(t, 4, "t", C.get_cell(t, 3, "t")), ["line 4", "'t'"]),
        ("time_back", lambda t: C.set_cell(t, 5, "t", C.get_cell(t, 3, "t")), ["line 5", "'t'"]),
        ("missing_lon_col", lambda t: C.drop_column(t, "lon"), ["'lon'"]),
        ("sigma_zero", lambda t: C.set_cell(t, 4, "sigma_n", "0"), ["line 4", "'sigma_n'"]),
        ("sigma_negative", lambda t: C.set_cell(t, 4, "sigma_e", "-2"), ["line 4", "'sigma_e'"]),
        ("sigma_velocity_zero", lambda t: C.set_cell(t, 4, "sigma_vn", "0"),
         ["line 4", "'sigma_vn'"]),
        ("lat_95", lambda t: C.set_cell(t, 4, "lat", "95"), ["line 4", "'lat'"]),
        ("lon_400", lambda t: C.set_cell(t, 4, "lon", "400"), ["line 4", "'lon'"]),
        ("lat_lon_radians", lambda t: C.map_column(C.map_column(t, "lat", _rad), "lon", _rad),
         ["lat"]),
        ("fix_1100_km_away", _far_lat, ["1"]),
        ("latin1_cell", lambda t: C.latin1_cell(t, 4, "alt"), ["line 4"]),
        ("header_only", lambda t: C.keep_lines(t, 1), []),
        ("empty", lambda t: "", []),
        ("binary_junk", lambda t: C.junk(seed=5), []),
    ]


def _rad(v: float) -> float:
    import math
    return math.radians(v)


def aid_cases() -> list[Case]:
    cases = []
    nav = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out", "{d}/out.csv"]
    imu = {"imu.csv": lambda b: b.imu_inc}
    for name, fn, expect in gnss_corruptions():
        files = {**imu, "gnss.csv": (lambda b, fn=fn: fn(b.gnss))}
        if name == "fix_1100_km_away":
            expect = ["km"]
        cases.append(Case(f"aid/navigate/gnss/{name}", nav + ["--gnss", "{d}/gnss.csv"], files,
                          ["gnss.csv", *expect]))
        if name in ("fix_1100_km_away", "lat_lon_radians"):
            continue                     # convert has no --init to compare with
        cases.append(Case(f"aid/convert/gnss/{name}",
                          ["convert", "{d}/gnss.csv", "{d}/out.pos", "--what", "gnss"],
                          {"gnss.csv": (lambda b, fn=fn: fn(b.gnss))}, ["gnss.csv", *expect]))
    # the other GNSS formats
    pos = [("pos_non_number", lambda b: _pos_cell(b.gnss_pos, 2, "x"), ["line"]),
           ("pos_short_row", lambda b: _pos_short(b.gnss_pos), ["line"]),
           ("pos_time_back", lambda b: _pos_swap(b.gnss_pos), ["line"]),
           ("pos_header_only", lambda b: "\n".join(
               ln for ln in b.gnss_pos.splitlines() if ln.startswith("%")) + "\n", []),
           ("nmea_lat_junk", lambda b: _nmea_field(b.gnss_nmea), ["line 3"]),
           ("nmea_no_fix_sentences", lambda b: "$GPTXT,01,01,02,hello*00\r\n", []),
           ("ubx_junk", lambda b: b"\xb5\x62\x01\x07\x5c\x00" + C.junk(40), []),
           ("kfgins_short", lambda b: "100.0 50.45 30.52 180\n101.0 50.45 30.52 180\n", [])]
    names = {"pos": "gnss.pos", "nmea": "gnss.nmea", "ubx": "gnss.ubx", "kfgins": "gnss.txt"}
    for name, fn, expect in pos:
        fname = names[name.split("_")[0]]
        argv = nav + ["--gnss", f"{{d}}/{fname}"]
        if name.startswith("nmea"):
            argv += ["--gnss-date", "2024-03-01"]
        cases.append(Case(f"aid/navigate/gnss/{name}", argv, {**imu, fname: fn},
                          [fname, *expect]))
        cases.append(Case(f"aid/convert/gnss/{name}",
                          ["convert", f"{{d}}/{fname}", "{d}/out.csv", "--what", "gnss"],
                          {fname: fn}, [fname, *expect]))
    aided = nav + ["--gnss", "{d}/gnss.csv"]
    gfiles = {**imu, "gnss.csv": lambda b: b.gnss}
    odo = "t,speed,sigma_speed\n" + "".join(f"{k * 0.5},{0.0 if k < 8 else 0.5 * (k - 8)},0.1\n"
                                             for k in range(16))
    baro = "t,alt,sigma_alt\n" + "".join(f"{k * 0.5},180.0,1.0\n" for k in range(16))
    aux = [
        ("odometer", "--odometer", "odo.csv", odo, "speed", "sigma_speed"),
        ("baro", "--baro", "baro.csv", baro, "alt", "sigma_alt"),
    ]
    for what, opt, fname, text, col, sig in aux:
        for name, fn, expect in [
                ("non_number", lambda t, col=col: C.set_cell(t, 4, col, "abc"),
                 ["line 4", f"'{col}'"]),
                ("nan", lambda t, col=col: C.set_cell(t, 4, col, "nan"), ["line 4", f"'{col}'"]),
                ("short_row", lambda t: C.drop_field(t, 4), ["line 4"]),
                ("time_back", lambda t: C.set_cell(t, 5, "t", "0"), ["line 5", "'t'"]),
                ("dup_time", lambda t: C.set_cell(t, 5, "t", C.get_cell(t, 4, "t")),
                 ["line 5", "'t'"]),
                ("sigma_zero", lambda t, sig=sig: C.set_cell(t, 4, sig, "0"),
                 ["line 4", f"'{sig}'"]),
                ("sigma_negative", lambda t, sig=sig: C.set_cell(t, 4, sig, "-1"),
                 ["line 4", f"'{sig}'"]),
                ("missing_column", lambda t, col=col: C.drop_column(t, col), [f"'{col}'"]),
                ("header_only", lambda t: C.keep_lines(t, 1), []),
                ("binary_junk", lambda t: C.junk(seed=9), []),
                ("missing_file", None, [])]:
            files = dict(gfiles)
            target = fname
            if fn is None:
                target = "nope.csv"
            else:
                files[fname] = (lambda b, fn=fn, text=text: fn(text))
            cases.append(Case(f"aid/navigate/{what}/{name}", aided + [opt, f"{{d}}/{target}"],
                              files, [target, *expect]))
    # the reference trajectory (--truth)
    for name, fn, expect in [
            ("non_number", lambda t: C.set_cell(t, 7, "lat", "abc"), ["line 7", "'lat'"]),
            ("nan", lambda t: C.set_cell(t, 7, "heading", "nan"), ["line 7", "'heading'"]),
            ("short_row", lambda t: C.drop_field(t, 7), ["line 7"]),
            ("time_back", lambda t: C.set_cell(t, 7, "t", "0"), ["line 7", "'t'"]),
            ("missing_column", lambda t: C.drop_column(t, "VN"), ["'VN'"]),
            ("lat_95", lambda t: C.set_cell(t, 7, "lat", "95"), ["line 7", "'lat'"]),
            ("empty", lambda t: "", []),
            ("binary_junk", lambda t: C.junk(seed=11), []),
            ("no_overlap", lambda t: C.map_column(t, "t", lambda v: v + 1000.0), ["t"])]:
        files = {**imu, "truth.csv": (lambda b, fn=fn: fn(b.truth))}
        cases.append(Case(f"aid/navigate/truth/{name}", nav + ["--truth", "{d}/truth.csv"],
                          files, ["truth.csv", *expect]))
    # transfer alignment reference
    for name, fn, expect in [
            ("non_number", lambda t: C.set_cell(t, 7, "lat", "abc"), ["line 7", "'lat'"]),
            ("missing_column", lambda t: C.drop_column(t, "heading"), ["'heading'"]),
            ("time_back", lambda t: C.set_cell(t, 7, "t", "0"), ["line 7", "'t'"])]:
        files = {**imu, "ref.csv": (lambda b, fn=fn: fn(b.truth))}
        cases.append(Case(f"aid/align-transfer/reference/{name}",
                          ["align", "--imu", "{d}/imu.csv", "--method", "transfer",
                           "--reference", "{d}/ref.csv"], files, ["ref.csv", *expect]))
    return cases


def _pos_data_lines(text):
    lines = text.splitlines()
    return lines, [i for i, ln in enumerate(lines) if ln and not ln.startswith("%")]


def _pos_cell(text, k, value):
    lines, data = _pos_data_lines(text)
    f = lines[data[k]].split()
    f[2] = value
    lines[data[k]] = "  ".join(f)
    return "\n".join(lines) + "\n"


def _pos_short(text):
    lines, data = _pos_data_lines(text)
    lines[data[2]] = "  ".join(lines[data[2]].split()[:4])
    return "\n".join(lines) + "\n"


def _pos_swap(text):
    lines, data = _pos_data_lines(text)
    lines[data[2]], lines[data[4]] = lines[data[4]], lines[data[2]]
    return "\n".join(lines) + "\n"


def _nmea_badsum(text):
    lines = text.splitlines()
    body, cs = lines[0].rsplit("*", 1)
    lines[0] = body + "*" + ("00" if cs != "00" else "11")
    return "\r\n".join(lines) + "\r\n"


def _nmea_field(text):
    from .bases import nmea
    lines = text.splitlines()
    f = lines[2][1:].split("*")[0].split(",")
    f[2] = "50x7.00"
    lines[2] = nmea(",".join(f))
    return "\r\n".join(lines) + "\r\n"


# ------------------------------------------------------------------------------ options
def option_cases() -> list[Case]:
    cases = []
    nav = ["navigate", "--imu", "{d}/imu.csv", "--out", "{d}/out.csv"]
    imu = {"imu.csv": lambda b: b.imu_inc}
    gnss = {**imu, "gnss.csv": lambda b: b.gnss}
    inits = [("eight_fields", "50.45,30.52,180,0,0,0,0,0"),
             ("ten_fields", INIT + ",1"),
             ("non_number", "50.45,abc,180,0,0,0,0,0,30"),
             ("nan_field", "50.45,30.52,nan,0,0,0,0,0,30"),
             ("lat_95", "95,30.52,180,0,0,0,0,0,30"),
             ("lon_1000", "50.45,1000,180,0,0,0,0,0,30"),
             ("vn_3e8", "50.45,30.52,180,3e8,0,0,0,0,30"),
             ("alt_minus_1e7", "50.45,30.52,-1e7,0,0,0,0,0,30"),
             ("pitch_120", "50.45,30.52,180,0,0,0,0,120,30"),
             ("empty_string", ""),
             ("empty_fields_without_gnss", "50.45,30.52,180,,,,,,")]
    for name, value in inits:
        cases.append(Case(f"opt/navigate/init/{name}", nav + ["--init", value], imu, ["--init"]))
    for name, value in inits[:9]:
        cases.append(Case(f"opt/navigate-aided/init/{name}",
                          nav + ["--gnss", "{d}/gnss.csv", "--init", value], gnss, ["--init"]))
    navi = nav + ["--init", INIT]
    numeric = [
        # (command id, argv, files, option, bad values)
        ("navigate", navi, imu, "--coning-samples", ["0", "9", "-1", "abc", "2.5"]),
        ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss, "--states",
         ["16", "0", "abc"]),
        ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss, "--time-offset",
         ["abc", "nan", "1e9"]),
        ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss, "--gnss-date",
         ["2024-13-40", "yesterday"]),
        ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss, "--gnss-format",
         ["bogus"]),
        ("navigate", navi, imu, "--integrator", ["bogus"]),
        ("navigate", navi, imu, "--attitude", ["bogus"]),
        ("navigate", navi, imu, "--nav-frame", ["ecef"]),
        ("navigate", navi, imu, "--altitude", ["bogus"]),
        ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss, "--filter", ["bogus"]),
        ("budget", ["budget", "{d}/sc.toml"], {"sc.toml": lambda b: b.scenario}, "--dt",
         ["0", "-1", "abc", "nan", "inf", "1e9"]),
        ("budget", ["budget", "{d}/sc.toml"], {"sc.toml": lambda b: b.scenario}, "--duration",
         ["0", "-5", "nan", "abc"]),
        ("budget", ["budget", "{d}/sc.toml"], {"sc.toml": lambda b: b.scenario},
         "--criterion-position", ["0", "-1", "nan", "abc"]),
        ("allan", ["allan", "{d}/imu.csv"], {"imu.csv": lambda b: b.static_inc}, "--rate",
         ["0", "-1", "nan", "abc"]),
        ("allan", ["allan", "{d}/imu.csv"], {"imu.csv": lambda b: b.static_inc}, "--imu-axes",
         ["XYZ"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--duration", ["0", "-1", "nan", "1e9"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--start", ["-5", "1e9", "nan"]),
        ("align-nolat", ["align", "--imu", "{d}/imu.csv"], {"imu.csv": lambda b: b.static_inc},
         "--lat", ["95", "-91", "nan"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--heading-accuracy", ["0", "-1"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--arw", ["abc", "-1", "3 m", "0.1 furlong"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--gyro-bias-sigma", ["-1", "2 m/s"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--imu-grade", ["bogus"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--method", ["bogus"]),
        ("align", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45"],
         {"imu.csv": lambda b: b.static_inc},
         "--max-rate-scatter", ["-1", "abc"]),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json"], {"imu.csv": lambda b: b.cal_imu,
                                                 "seg.json": lambda b: b.cal_segments},
         "--rate", ["0", "-1"]),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json"], {"imu.csv": lambda b: b.cal_imu,
                                                 "seg.json": lambda b: b.cal_segments},
         "--method", ["bogus"]),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json"], {"imu.csv": lambda b: b.cal_imu,
                                                 "seg.json": lambda b: b.cal_segments},
         "--lat", ["95"]),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json"], {"imu.csv": lambda b: b.cal_imu,
                                                 "seg.json": lambda b: b.cal_segments},
         "--accel-unit", ["furlong", "counts:abc/g"]),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json"], {"imu.csv": lambda b: b.cal_imu,
                                                 "seg.json": lambda b: b.cal_segments},
         "--static-gyro-limit", ["-1", "0"]),
        ("calibrate-multi", ["calibrate", "multi-position", "--imu", "{d}/imu.csv"],
         {"imu.csv": lambda b: b.static_rates}, "--model", ["bogus"]),
        ("calibrate-multi", ["calibrate", "multi-position", "--imu", "{d}/imu.csv"],
         {"imu.csv": lambda b: b.static_rates}, "--gravity", ["0", "-9.8"]),
        ("calibrate-multi", ["calibrate", "multi-position", "--imu", "{d}/imu.csv"],
         {"imu.csv": lambda b: b.static_rates}, "--init-static", ["0", "-1"]),
        ("calibrate-reference", ["calibrate", "reference", "--imu", "{d}/imu.csv",
                                 "--reference", "{d}/ref.csv"],
         {"imu.csv": lambda b: b.imu_rates, "ref.csv": lambda b: b.imu_rates}, "--window",
         ["0", "-1", "nan"]),
        ("calibrate-reference", ["calibrate", "reference", "--imu", "{d}/imu.csv",
                                 "--reference", "{d}/ref.csv", "--window", "0.3"],
         {"imu.csv": lambda b: b.imu_rates, "ref.csv": lambda b: b.imu_rates}, "--lever-arm",
         ["1,2", "a,b,c"]),
        ("calibrate-apply", ["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                             "{d}/cal.toml", "--out", "{d}/out.csv"],
         {"imu.csv": lambda b: b.imu_rates, "cal.toml": lambda b: b.calibration_toml},
         "--rate", ["0", "-1"]),
        ("calibrate-apply", ["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                             "{d}/cal.toml", "--out", "{d}/out.csv"],
         {"imu.csv": lambda b: b.imu_rates, "cal.toml": lambda b: b.calibration_toml},
         "--imu-axes", ["QQQ"]),
        ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
         "--inject", ["junk", "gyro:99:bias:1:1e-5", "gyro:1:bogus:1:1e-5", "gyro:1:bias:x:1",
                      "wheel:1:bias:1:1"]),
        ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
         "--detector", ["bogus"]),
        ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml",
                      "--out", "{d}/out.csv"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
         "--init", ["1,2,3", "95,7,300,0,0,0,0,0,30"]),
        ("montecarlo", ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc"],
         {"mc.toml": lambda b: b.montecarlo}, "-n", ["0", "-1", "abc"]),
        ("montecarlo", ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2"],
         {"mc.toml": lambda b: b.montecarlo}, "--workers", ["-1", "0"]),
        ("montecarlo", ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2"],
         {"mc.toml": lambda b: b.montecarlo}, "--executor", ["bogus"]),
        ("montecarlo", ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2"],
         {"mc.toml": lambda b: b.montecarlo}, "--seed", ["-1", "abc"]),
        ("study-integration", ["study", "integration"], {}, "--steps",
         ["abc", "0", "-0.01", "0.01,,x"]),
        ("study-integration", ["study", "integration"], {}, "--duration", ["0", "-1"]),
        ("study-integration", ["study", "integration"], {}, "--motion", ["bogus"]),
        ("study-integration", ["study", "integration"], {}, "--kind", ["bogus"]),
        ("study-integration", ["study", "integration"], {}, "--method", ["bogus"]),
        ("study-damping", ["study", "damping"], {}, "--zeta", ["-1", "nan"]),
        ("study-damping", ["study", "damping"], {}, "--duration", ["0", "-1"]),
        ("study-damping", ["study", "damping"], {}, "--rate", ["0", "-5"]),
        ("study-damping", ["study", "damping"], {}, "--channel", ["bogus"]),
        ("study-bandwidth", ["study", "bandwidth"], {}, "--rate", ["0", "-1"]),
        ("study-bandwidth", ["study", "bandwidth"], {}, "--gyro", ["bogus", "butter:abc"]),
        ("study-bandwidth", ["study", "bandwidth"], {}, "--samples", ["0", "-1"]),
        ("study-bandwidth", ["study", "bandwidth"], {}, "--workers", ["-1"]),
        ("study-wordlength", ["study", "wordlength"], {}, "--cycles", ["abc", "0", "-1e-3"]),
        ("study-wordlength", ["study", "wordlength"], {}, "--arithmetic", ["bogus"]),
        ("study-wordlength", ["study", "wordlength"], {}, "--bits", ["0", "abc"]),
        ("study-wordlength", ["study", "wordlength"], {}, "--duration", ["0"]),
        ("study-requirements", ["study", "requirements", "--no-verify"], {}, "--drift",
         ["0", "-1"]),
        ("study-requirements", ["study", "requirements", "--no-verify"], {}, "--allocation",
         ["bogus"]),
        ("study-requirements", ["study", "requirements", "--no-verify"], {}, "--rate-max",
         ["0", "-400"]),
        ("bench", ["bench", "--no-pyins"], {}, "--samples", ["0", "-1", "abc"]),
        ("bench", ["bench", "--no-pyins"], {}, "--coning-samples", ["0", "9"]),
        ("bench", ["bench", "--no-pyins"], {}, "--repeats", ["0"]),
        ("bench", ["bench", "--no-pyins"], {}, "--what", ["bogus"]),
        ("demo", ["demo"], {}, "--seed", ["-1", "abc"]),
    ]
    for cmd, argv, files, opt, values in numeric:
        for v in values:
            slug = v.replace(" ", "_").replace("/", "_").replace(":", "_").replace(",", "_")
            cases.append(Case(f"opt/{cmd.replace('-nolat', '')}/{opt.lstrip('-')}/{slug or 'empty'}",
                              list(argv) + [opt, v], files,
                              ["--runs" if opt == "-n" else opt]))
    # unknown options, one per command
    commands = {
        "navigate": (navi, imu), "simulate": (["simulate", "{d}/sc.toml", "--out", "{d}/o"],
                                              {"sc.toml": lambda b: b.scenario}),
        "convert": (["convert", "{d}/imu.csv", "{d}/out.csv"], imu),
        "budget": (["budget", "{d}/sc.toml"], {"sc.toml": lambda b: b.scenario}),
        "allan": (["allan", "{d}/imu.csv"], imu), "align": (["align", "--imu", "{d}/imu.csv"], imu),
        "diagnose": (["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/b.toml"], imu),
        "montecarlo": (["montecarlo", "demo", "--out", "{d}/mc"], {}),
        "calibrate-session": (["calibrate", "session", "--imu", "{d}/imu.csv"], imu),
        "calibrate-apply": (["calibrate", "apply", "--imu", "{d}/imu.csv"], imu),
        "study-integration": (["study", "integration"], {}), "bench": (["bench"], {}),
        "demo": (["demo"], {}),
    }
    for cmd, (argv, files) in commands.items():
        cases.append(Case(f"opt/{cmd}/unknown_option", list(argv) + ["--bogus-option", "1"],
                          files, ["--bogus-option"]))
    # missing required options / arguments
    for cmd, argv, opt in [("navigate", ["navigate", "--imu", "{d}/imu.csv", "--init", INIT],
                            "--out"),
                           ("navigate", ["navigate", "--out", "{d}/o.csv", "--init", INIT],
                            "--imu"),
                           ("diagnose", ["diagnose", "--imu", "{d}/imu.csv"], "--config"),
                           ("simulate", ["simulate", "--out", "{d}/o"], "SCENARIO"),
                           ("convert", ["convert", "{d}/imu.csv"], "OUT")]:
        cases.append(Case(f"opt/{cmd}/missing_{opt.strip('-').lower()}", argv, imu, [opt]))
    # options of the wrong mode
    wrong = [("navigate", navi, imu, ["--filter", "kf"], "--filter"),
             ("navigate", navi, imu, ["--states", "21"], "--states"),
             ("navigate", navi, imu, ["--smooth"], "--smooth"),
             ("navigate", navi, imu, ["--time-offset", "0.1"], "--time-offset"),
             ("navigate", navi, imu, ["--gnss-date", "2024-03-01"], "--gnss-date"),
             ("navigate", nav, imu, [], "--init"),
             ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss,
              ["--integrator", "rk4"], "--integrator"),
             ("navigate-aided", navi + ["--gnss", "{d}/gnss.csv"], gnss,
              ["--nav-frame", "eci"], "--nav-frame"),
             ("align", ["align", "--imu", "{d}/imu.csv"], imu, ["--reference", "{d}/imu.csv"],
              "--reference"),
             ("align", ["align", "--imu", "{d}/imu.csv"], imu, ["--lever-arm", "0,0,0"],
              "--lever-arm"),
             ("align", ["align", "--imu", "{d}/imu.csv", "--method", "fine"], imu,
              ["--level-only"], "--level-only"),
             ("align-transfer", ["align", "--imu", "{d}/imu.csv", "--method", "transfer",
                                 "--reference", "{d}/imu.csv"], imu, ["--lat", "50"], "--lat"),
             ("align-transfer", ["align", "--imu", "{d}/imu.csv", "--method", "transfer"], imu,
              [], "--reference"),
             ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml"],
              {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
              ["--init", INIT], "--out"),
             ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml"],
              {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
              ["--detector", "learned"], "--model"),
             ("montecarlo", ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2",
                             "--executor", "serial"], {"mc.toml": lambda b: b.montecarlo},
              ["--workers", "2"], "--workers"),
             ("calibrate-apply", ["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                                  "{d}/cal.toml", "--out", "{d}/out.csv"],
              {"imu.csv": lambda b: b.imu_rates, "cal.toml": lambda b: b.calibration_toml},
              ["--rate", "50"], "--rate")]
    for cmd, argv, files, opts, name in wrong:
        cases.append(Case(f"opt/{cmd}/wrong_mode_{name.strip('-')}", list(argv) + opts, files,
                          [name]))
    cases += _more_option_cases()
    return cases


def _more_option_cases() -> list[Case]:
    """Every remaining option of every command (except navigate) on a bad value, wrong
    mode or absurd value: each refused before any work, naming the option."""
    sc = {"sc.toml": lambda b: b.scenario}
    static = {"imu.csv": lambda b: b.static_inc}
    session = {"imu.csv": lambda b: b.cal_imu, "seg.json": lambda b: b.cal_segments}
    ses = ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments", "{d}/seg.json"]
    multi = ["calibrate", "multi-position", "--imu", "{d}/imu.csv"]
    multi_files = {"imu.csv": lambda b: b.static_rates}
    ref = ["calibrate", "reference", "--imu", "{d}/imu.csv", "--reference", "{d}/ref.csv"]
    ref_files = {"imu.csv": lambda b: b.imu_rates, "ref.csv": lambda b: b.imu_rates}
    mc = ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2"]
    mc_files = {"mc.toml": lambda b: b.montecarlo}
    table = [
        # (case id, argv, files, option named)
        ("budget/duration/1e9", ["budget", "{d}/sc.toml", "--free-inertial", "--duration",
                                 "1e9"], sc, "--duration"),
        ("align/lon/1000", ["align", "--imu", "{d}/imu.csv", "--lat", "50", "--lon", "1000"],
         static, "--lon"),
        ("align/alt/-1e7", ["align", "--imu", "{d}/imu.csv", "--lat", "50", "--alt", "-1e7"],
         static, "--alt"),
        ("align/imu-axes/XYZ", ["align", "--imu", "{d}/imu.csv", "--lat", "50", "--imu-axes",
                                "XYZ"], static, "--imu-axes"),
        ("calibrate-session/alt/1e9", ses + ["--alt", "1e9"], session, "--alt"),
        ("calibrate-session/lat/nan", ses + ["--lat", "nan"], session, "--lat"),
        ("calibrate-session/wrong_mode_rate", ses + ["--rate", "100"], session, "--rate"),
        ("calibrate-accel/rate/0", ["calibrate", "accel", "--imu", "{d}/imu.csv",
                                    "--segments", "{d}/seg.json", "--rate", "0"], session,
         "--rate"),
        ("calibrate-gyro/lat/-91", ["calibrate", "gyro", "--imu", "{d}/imu.csv",
                                    "--segments", "{d}/seg.json", "--lat", "-91"], session,
         "--lat"),
        ("calibrate-multi/init-static/0.5", multi + ["--init-static", "0.5"], multi_files,
         "--init-static"),
        ("calibrate-multi/init-static/1e9", multi + ["--init-static", "1e9"], multi_files,
         "--init-static"),
        ("calibrate-multi/min-duration/0", multi + ["--min-duration", "0"], multi_files,
         "--min-duration"),
        ("calibrate-multi/lat/95", multi + ["--lat", "95"], multi_files, "--lat"),
        ("calibrate-multi/rate/-1", multi + ["--rate", "-1"], multi_files, "--rate"),
        ("calibrate-multi/wrong_mode_rate", multi + ["--rate", "100"], multi_files, "--rate"),
        ("calibrate-reference/window/inf", ref + ["--window", "inf"], ref_files, "--window"),
        ("calibrate-reference/imu-axes/XYZ", ref + ["--imu-axes", "XYZ"], ref_files,
         "--imu-axes"),
        ("montecarlo/wrong_mode_scheduler", mc + ["--executor", "serial", "--scheduler",
                                                  "tcp://127.0.0.1:1"], mc_files,
         "--scheduler"),
        ("montecarlo/wrong_mode_workers_scheduler", mc + ["--executor", "dask", "--scheduler",
                                                          "tcp://127.0.0.1:1", "--workers",
                                                          "2"], mc_files, "--workers"),
        ("diagnose/seed/-1", ["diagnose", "--imu", "{d}/imu.csv", "--config",
                              "{d}/block.toml", "--seed", "-1"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml}, "--seed"),
        ("convert/imu-axes/XYZ", ["convert", "{d}/imu.csv", "{d}/out.csv", "--imu-axes",
                                  "XYZ"], static, "--imu-axes"),
        ("bench/what/empty", ["bench", "--no-pyins", "--what", ","], {}, "--what"),
        ("study-integration/steps/100", ["study", "integration", "--steps", "0.01,100"], {},
         "--steps"),
        ("study-methods/motion/bogus", ["study", "methods", "--motion", "bogus"], {},
         "--motion"),
        ("study-methods/kind/bogus", ["study", "methods", "--kind", "bogus"], {}, "--kind"),
        ("study-bandwidth/method/bogus", ["study", "bandwidth", "--method", "bogus"], {},
         "--method"),
        ("study-bandwidth/freqs/0", ["study", "bandwidth", "--freqs", "0,10"], {}, "--freqs"),
        ("study-bandwidth/amplitudes/-1", ["study", "bandwidth", "--amplitudes", "-1"], {},
         "--amplitudes"),
        ("study-quantization/method/bogus", ["study", "quantization", "--method", "bogus"], {},
         "--method"),
        ("study-quantization/seed/-1", ["study", "quantization", "--seed", "-1"], {},
         "--seed"),
        ("study-quantization/lsbs/-1", ["study", "quantization", "--lsbs", "0,-1"], {},
         "--lsbs"),
        ("study-quantization/cycles/0", ["study", "quantization", "--cycles", "0"], {},
         "--cycles"),
        ("study-wordlength/bits/99", ["study", "wordlength", "--bits", "16,99"], {}, "--bits"),
        ("study-wordlength/frac-bits/16", ["study", "wordlength", "--arithmetic", "fixed",
                                           "--bits", "16", "--frac-bits", "16"], {},
         "--frac-bits"),
        ("study-wordlength/wrong_mode_frac-bits", ["study", "wordlength", "--frac-bits", "8"],
         {}, "--frac-bits"),
        ("study-requirements/theta-max/1000", ["study", "requirements", "--no-verify",
                                               "--theta-max", "1000"], {}, "--theta-max"),
        ("study-requirements/min-cycle/1e9", ["study", "requirements", "--no-verify",
                                              "--min-cycle", "1e9"], {}, "--min-cycle"),
        ("convert/imu-tag/missing", ["convert", "{d}/imu.csv", "{d}/out.csv", "--imu-tag",
                                     "{d}/nope.tag"], static, "--imu-tag"),
        ("diagnose/wrong_mode_no-switchover", ["diagnose", "--imu", "{d}/imu.csv", "--config",
                                               "{d}/block.toml", "--no-switchover"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
         "--no-switchover"),
        ("calibrate-reference/mounting-used/1_2", ref + ["--mounting-used", "1,2"], ref_files,
         "--mounting-used"),
        ("calibrate-reference/window/1e9", ref + ["--window", "1e9"], ref_files, "--window"),
        ("montecarlo/scheduler/bogus", mc + ["--scheduler", "bogus"], mc_files, "--scheduler"),
        ("study-wordlength/half-angle/1000", ["study", "wordlength", "--half-angle", "1000"],
         {}, "--half-angle"),
        ("study-wordlength/cycles/1e9", ["study", "wordlength", "--cycles", "1e9"], {},
         "--cycles"),
        ("study-methods/steps/1e9", ["study", "methods", "--steps", "1e9"], {}, "--steps"),
        ("study-methods/ref-step/1e9", ["study", "methods", "--ref-step", "1e9"], {},
         "--ref-step"),
        ("study-bandwidth/amplitudes/1e9", ["study", "bandwidth", "--amplitudes", "1e9"], {},
         "--amplitudes"),
        ("study-bandwidth/freqs/1e9", ["study", "bandwidth", "--freqs", "1e9"], {}, "--freqs"),
        ("study-bandwidth/rate/1e12", ["study", "bandwidth", "--rate", "1e12"], {}, "--rate"),
        ("study-quantization/amplitude/1000", ["study", "quantization", "--amplitude", "1000"],
         {}, "--amplitude"),
        ("study-quantization/freq/1e9", ["study", "quantization", "--freq", "1e9"], {},
         "--freq"),
        ("study-damping/rate/1e9", ["study", "damping", "--rate", "1e9"], {}, "--rate"),
        ("study-damping/zeta/1e9", ["study", "damping", "--zeta", "1e9"], {}, "--zeta"),
    ]
    return [Case(f"opt/{cid}", argv, files, [option]) for cid, argv, files, option in table]


# ------------------------------------------------------------------------------ TOML configs
def toml_corruptions_generic():
    """(name, content, expected) that apply to every TOML file."""
    return [
        ("syntax_error", lambda t: t.rstrip("\n") + "\nbroken = = 2\n", ["line"]),
        ("unclosed_string", lambda t: t.rstrip("\n") + '\nname2 = "abc\n', ["line"]),
        ("binary_junk", lambda t: C.junk(300, seed=21), []),
        ("latin1_bytes", lambda t: (t.rstrip("\n") + '\n# caf\u00e9\n').encode("latin-1"), []),
        ("nul_bytes", lambda t: t.encode() + b"\x00\x00\x00", []),
        ("integer_table_key", lambda t: t.rstrip("\n") + "\n[1]\nx = 2\n", ["1"]),
    ]


def toml_cases() -> list[Case]:
    cases = []
    imu = {"imu.csv": lambda b: b.imu_inc}
    nav = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out", "{d}/out.csv",
           "--config", "{d}/nav.toml"]
    aided = nav + ["--gnss", "{d}/gnss.csv"]
    navcfg = [
        ("unknown_key", "[navigator]\nbogus = 1\n", ["navigator.bogus"]),
        ("unknown_table", "[navigatr]\nconing_samples = 2\n", ["navigatr"]),
        ("coning_samples_string", '[navigator]\nconing_samples = "two"\n',
         ["navigator.coning_samples"]),
        ("coning_samples_float", "[navigator]\nconing_samples = 2.5\n",
         ["navigator.coning_samples"]),
        ("coning_samples_9", "[navigator]\nconing_samples = 9\n", ["navigator.coning_samples"]),
        ("coning_samples_0", "[navigator]\nconing_samples = 0\n", ["navigator.coning_samples"]),
        ("attitude_bogus", '[navigator]\nattitude = "bogus"\n', ["navigator.attitude"]),
        ("navigator_not_a_table", "navigator = 3\n", ["navigator"]),
    ]
    for name, text, expect in navcfg:
        cases.append(Case(f"toml/navigate/navigator/{name}", nav, {**imu, "nav.toml": text},
                          ["nav.toml", *expect]))
    integ = [
        ("unknown_key", "[integration]\nbogus = 1\n", ["integration.bogus"]),
        ("states_16", "[integration]\nstates = 16\n", ["integration.states"]),
        ("states_string", '[integration]\nstates = "many"\n', ["integration.states"]),
        ("filter_bogus", '[integration]\nfilter = "bogus"\n', ["integration.filter"]),
        ("dt_cov_zero", '[integration]\ndt_cov = "0 s"\n', ["integration.dt_cov"]),
        ("dt_cov_wrong_dimension", '[integration]\ndt_cov = "3 m"\n', ["integration.dt_cov"]),
        ("dt_cov_unknown_unit", '[integration]\ndt_cov = "3 blinks"\n', ["integration.dt_cov"]),
        ("dt_cov_no_unit", '[integration]\ndt_cov = "abc"\n', ["integration.dt_cov"]),
        ("lever_arm_two", '[integration]\nlever_arm = ["1 m", "2 m"]\n',
         ["integration.lever_arm"]),
        ("gnss_sigma_zero", '[integration]\ngnss_sigma_horizontal = "0 m"\n',
         ["integration.gnss_sigma_horizontal"]),
        ("gnss_sigma_negative", '[integration]\ngnss_sigma_vertical = "-1 m"\n',
         ["integration.gnss_sigma_vertical"]),
        ("gate_probability_2", "[integration]\ngate_probability = 2.0\n",
         ["integration.gate_probability"]),
        ("imu_preset_bogus", '[integration]\nimu = "bogus"\n', ["integration.imu"]),
        ("imu_model_missing", '[integration]\nimu_model = "nope.toml"\n', ["nope.toml"]),
        ("output_every_0", "[integration]\noutput_every = 0\n", ["integration.output_every"]),
    ]
    gnss = {**imu, "gnss.csv": lambda b: b.gnss}
    for name, text, expect in integ:
        cases.append(Case(f"toml/navigate-aided/integration/{name}", aided,
                          {**gnss, "nav.toml": text},
                          expect if name == "imu_model_missing" else ["nav.toml", *expect]))
    for name, fn, expect in toml_corruptions_generic():
        cases.append(Case(f"toml/navigate/generic/{name}", nav,
                          {**imu, "nav.toml": (lambda b, fn=fn: fn(b.nav_toml))},
                          ["nav.toml", *expect]))
    # scenario TOMLs: simulate, budget, montecarlo
    sc = [
        ("unknown_top_key", lambda t: "bogus = 1\n" + t, ["bogus"]),
        ("unknown_imu_key", lambda t: t.replace('preset = "stim300"',
                                                'preset = "stim300"\nbogus = 2'), ["imu.bogus"]),
        ("unknown_segment_type", lambda t: t.replace('type = "hold"', 'type = "teleport"'),
         ["type"]),
        ("duration_wrong_dimension", lambda t: t.replace('duration = "4 s"', 'duration = "4 m"',
                                                         1), ["duration"]),
        ("duration_negative", lambda t: t.replace('duration = "4 s"', 'duration = "-4 s"', 1),
         ["duration"]),
        ("duration_number", lambda t: t.replace('duration = "4 s"', 'duration = "four"', 1),
         ["duration"]),
        ("rate_zero", lambda t: t.replace('rate = "50 Hz"', 'rate = "0 Hz"', 1), ["rate"]),
        ("rate_wrong_dimension", lambda t: t.replace('rate = "50 Hz"', 'rate = "50 m"', 1),
         ["rate"]),
        ("sigma_zero", lambda t: t.replace('sigma_horizontal = "2 m"',
                                           'sigma_horizontal = "0 m"'), ["sigma_horizontal"]),
        ("sigma_negative", lambda t: t.replace('sigma_vertical = "4 m"',
                                               'sigma_vertical = "-4 m"'), ["sigma_vertical"]),
        ("sigma_unknown_unit", lambda t: t.replace('sigma_vertical = "4 m"',
                                                   'sigma_vertical = "4 parsec2"'),
         ["sigma_vertical"]),
        ("lat_95", lambda t: t.replace('lat = "50.45 deg"', 'lat = "95 deg"'), ["lat"]),
        ("imu_preset_bogus", lambda t: t.replace('preset = "stim300"', 'preset = "bogus"'),
         ["preset"]),
        ("seed_string", lambda t: t.replace("seed = 1", 'seed = "one"'), ["seed"]),
        ("seed_negative", lambda t: t.replace("seed = 1", "seed = -1"), ["seed"]),
        ("no_trajectory", lambda t: t.split("[trajectory]")[0] + t.split("[imu]", 1)[1]
         .join(["[imu]", ""]) if False else t.replace("[trajectory]", "[trajectory_x]"),
         ["trajectory"]),
        ("segments_not_a_list", lambda t: t.split("[[trajectory.segments]]")[0]
         .replace("[trajectory.start]", "segments = 3\n[trajectory.start]")
         + "[imu]" + t.split("[imu]", 1)[1], ["segments"]),
        ("bandwidth_string", lambda t: t.replace("bandwidth = false", 'bandwidth = "yes"', 1),
         ["bandwidth"]),
        *toml_corruptions_generic(),
    ]
    runners = [
        ("simulate", ["simulate", "{d}/sc.toml", "--out", "{d}/sim"], lambda b: b.scenario),
        ("budget", ["budget", "{d}/sc.toml", "--plot", "{d}/b.png"], lambda b: b.scenario),
        ("montecarlo", ["montecarlo", "{d}/sc.toml", "--out", "{d}/mc", "-n", "2",
                        "--executor", "serial"], lambda b: b.montecarlo),
    ]
    for (cmd, argv, base), (name, fn, expect) in itertools.product(runners, sc):
        cases.append(Case(f"toml/{cmd}/scenario/{name}", argv,
                          {"sc.toml": (lambda b, fn=fn, base=base: fn(base(b)))},
                          ["sc.toml", *expect]))
    for name, fn, expect in [
            ("integration_unknown_key", lambda t: t + "bogus = 3\n", ["integration.bogus"]),
            ("integration_states_16", lambda t: t.replace("states = 15", "states = 16"),
             ["integration.states"]),
            ("integration_filter_bogus", lambda t: t.replace('filter = "kf"', 'filter = "x"'),
             ["integration.filter"])]:
        cases.append(Case(f"toml/montecarlo/scenario/{name}", runners[2][1],
                          {"sc.toml": (lambda b, fn=fn: fn(b.montecarlo))}, ["sc.toml", *expect]))
    # a sigma of zero where it is written (sigma columns) or filtered (round 2)
    sigma0 = [
        ("sigma_velocity_zero", lambda t: t.replace('sigma_vertical = "4 m"\n',
                                                    'sigma_vertical = "4 m"\n'
                                                    'sigma_velocity = "0 m/s"\n'),
         ["gnss.sigma_velocity"]),
        ("baro_sigma_zero", lambda t: t.rstrip("\n") + '\n[baro]\nrate = "10 Hz"\n'
                                                      'sigma = "0 m"\n', ["baro.sigma"]),
    ]
    for (cmd, argv, base), (name, fn, expect) in itertools.product(runners, sigma0):
        cases.append(Case(f"toml/{cmd}/scenario/{name}", argv,
                          {"sc.toml": (lambda b, fn=fn, base=base: fn(base(b)))},
                          ["sc.toml", *expect]))
    for name, fn, expect in [
            ("integration_states_string", lambda t: t.replace("states = 15", 'states = "many"'),
             ["integration.states"]),
            ("integration_states_float", lambda t: t.replace("states = 15", "states = 15.0"),
             ["integration.states"]),
            ("integration_not_a_table", lambda t: "integration = 3\n" + t.replace(
                '[integration]\nfilter = "kf"\nstates = 15\n', ""), ["integration"])]:
        cases.append(Case(f"toml/montecarlo/scenario/{name}", runners[2][1],
                          {"sc.toml": (lambda b, fn=fn: fn(b.montecarlo))}, ["sc.toml", *expect]))
    cases.append(Case("toml/simulate/scenario/missing_file",
                      ["simulate", "{d}/nope.toml", "--out", "{d}/sim"], {}, ["nope.toml"]))
    cases.append(Case("toml/simulate/scenario/folder", ["simulate", "{d}/sc.toml", "--out",
                                                        "{d}/sim"], {"sc.toml": FOLDER},
                      ["sc.toml"]))
    cases.append(Case("toml/simulate/scenario/empty", ["simulate", "{d}/sc.toml", "--out",
                                                       "{d}/sim"], {"sc.toml": ""}, ["sc.toml"]))
    # diagnose block configs
    diag = ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml"]
    for name, fn, expect in [
            ("unknown_key", lambda t: t + "bogus = 1\n", ["detector.bogus"]),
            ("unknown_table", lambda t: t + "[bogus]\nx = 1\n", ["bogus"]),
            ("sigma_zero_rad", lambda t: t.replace('sigma = "3.6e-6 rad"', 'sigma = "0 rad"'),
             ["gyro_block.sigma"]),
            ("sigma_negative", lambda t: t.replace("sigma = 3.3e-5", "sigma = -3.3e-5"),
             ["accel_block.sigma"]),
            ("sigma_wrong_dimension", lambda t: t.replace('sigma = "3.6e-6 rad"',
                                                          'sigma = "3.6e-6 m"'),
             ["gyro_block.sigma"]),
            ("preset_bogus", lambda t: t.replace('preset = "cone6"', 'preset = "cone99"'),
             ["gyro_block.preset"]),
            ("pfa_2", lambda t: t.replace("pfa = 1e-6", "pfa = 2.0"), ["detector.pfa"]),
            ("pfa_string", lambda t: t.replace("pfa = 1e-6", 'pfa = "small"'), ["detector.pfa"]),
            ("window_0", lambda t: t.replace("window = 10", "window = 0"), ["detector.window"]),
            ("window_float", lambda t: t.replace("window = 10", "window = 2.5"),
             ["detector.window"]),
            ("no_blocks", lambda t: "[detector]\npfa = 1e-6\n", ["block"]),
            ("empty", lambda t: "", []),
            *toml_corruptions_generic()]:
        cases.append(Case(f"toml/diagnose/block/{name}", diag,
                          {"imu.csv": lambda b: b.block_imu,
                           "block.toml": (lambda b, fn=fn: fn(b.block_toml))},
                          ["block.toml", *expect]))
    # calibration TOMLs (navigate --calibration, calibrate apply --calibration)
    calcmds = [
        ("navigate", ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out",
                      "{d}/out.csv", "--calibration", "{d}/cal.toml"], lambda b: b.imu_rates),
        ("calibrate-apply", ["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                             "{d}/cal.toml", "--out", "{d}/out.csv"], lambda b: b.imu_rates)]
    calbad = [
        ("unknown_key", lambda t: t.replace("[gyro]\n", "[gyro]\nbogus = 1\n"), ["gyro.bogus"]),
        ("matrix_2x2", lambda t: _replace_key(t, "gyro", "matrix", "[[1.0, 0.0], [0.0, 1.0]]"),
         ["gyro.matrix"]),
        ("matrix_strings", lambda t: _replace_key(t, "accel", "matrix",
                                                  '[["a","b","c"],["d","e","f"],["g","h","i"]]'),
         ["accel.matrix"]),
        ("matrix_singular", lambda t: _replace_key(t, "accel", "matrix",
                                                   "[[0.0,0,0],[0.0,0,0],[0.0,0,0]]"),
         ["'accel", "singular"]),
        ("bias_wrong_dimension", lambda t: _replace_key(t, "gyro", "bias",
                                                        '["1 m", "2 m", "3 m"]'), ["gyro.bias"]),
        ("bias_unknown_unit", lambda t: _replace_key(t, "accel", "bias",
                                                     '["1 zorg", "2 zorg", "3 zorg"]'),
         ["accel.bias"]),
        ("bias_two", lambda t: _replace_key(t, "accel", "bias", '["1 m/s^2", "2 m/s^2"]'),
         ["accel.bias"]),
        ("empty", lambda t: "", []),
        *toml_corruptions_generic()]
    for (cmd, argv, base), (name, fn, expect) in itertools.product(calcmds, calbad):
        cases.append(Case(f"toml/{cmd}/calibration/{name}", argv,
                          {"imu.csv": base, "cal.toml": (lambda b, fn=fn: fn(b.calibration_toml))},
                          ["cal.toml", *expect]))
    # segments files of calibrate session
    seg = ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments", "{d}/seg.json",
           "--out", "{d}/cal.toml"]
    for name, fn, expect in [
            ("json_syntax", lambda s: s[:-5], ["line 1"]),
            ("binary", lambda s: C.junk(200, seed=4), []),
            ("start_after_end", lambda s: _seg_edit(s, "x_p", start=900, end=100), ["x_p"]),
            ("beyond_file", lambda s: _seg_edit(s, "x_a", start=10 ** 7, end=10 ** 7 + 100),
             ["x_a"]),
            ("negative_start", lambda s: _seg_edit(s, "y_p", start=-10), ["y_p"]),
            ("start_string", lambda s: _seg_edit(s, "y_a", start="abc"), ["y_a"]),
            ("missing_end", lambda s: _seg_drop(s, "z_p", "end"), ["z_p"]),
            ("missing_pose", lambda s: _seg_del(s, "z_a"), ["6 static"]),
            ("unknown_pose", lambda s: _seg_add(s, "w_p"), ["w_p"]),
            ("not_an_object", lambda s: "3", []),
            ("empty", lambda s: "", [])]:
        cases.append(Case(f"toml/calibrate-session/segments/{name}", seg,
                          {"imu.csv": lambda b: b.cal_imu,
                           "seg.json": (lambda b, fn=fn: fn(b.cal_segments))},
                          ["seg.json", *expect]))
    return cases


def _replace_key(text: str, table: str, key: str, value: str) -> str:
    lines = text.splitlines()
    cur = None
    for i, ln in enumerate(lines):
        if ln.startswith("["):
            cur = ln.strip("[] ")
        elif cur == table and ln.split("=")[0].strip() == key:
            lines[i] = f"{key} = {value}"
    return "\n".join(lines) + "\n"


def _seg_edit(s, pose, **kw):
    doc = json.loads(s)
    doc[pose].update(kw)
    return json.dumps(doc)


def _seg_drop(s, pose, key):
    doc = json.loads(s)
    del doc[pose][key]
    return json.dumps(doc)


def _seg_del(s, pose):
    doc = json.loads(s)
    del doc[pose]
    return json.dumps(doc)


def _seg_add(s, pose):
    doc = json.loads(s)
    doc[pose] = {"start": 0, "end": 10}
    return json.dumps(doc)


# ------------------------------------------------------------------------------ output paths
def _readonly(folder: Path) -> str | None:
    ro = folder / "ro"
    ro.mkdir()
    os.chmod(ro, 0o555)
    if os.access(ro, os.W_OK):
        os.chmod(ro, 0o755)
        return "running as root: a read-only folder is writable"
    return None


def _mc_truncated_run(folder: Path) -> None:
    """A stored one-run ensemble of the case's own scenario whose run file is cut to 15 bytes."""
    from .harness import invoke
    res, _ = invoke(["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "1", "--executor",
                     "serial", "--json"], folder)
    assert res.exit_code == 0, res.output
    run = next((folder / "mc" / "runs").glob("*.parquet"))
    run.write_bytes(run.read_bytes()[:15])
    return None


def out_cases() -> list[Case]:
    cases = []
    imu = {"imu.csv": lambda b: b.imu_inc}
    gnss = {**imu, "gnss.csv": lambda b: b.gnss}
    nav = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT]
    targets = [
        ("navigate", nav + ["--out", "OUT"], imu, "OUT"),
        ("navigate-aided", nav + ["--gnss", "{d}/gnss.csv", "--out", "OUT"], gnss, "OUT"),
        ("convert", ["convert", "{d}/imu.csv", "OUT"], imu, "OUT"),
        ("calibrate-apply", ["calibrate", "apply", "--imu", "{d}/imu.csv", "--calibration",
                             "{d}/cal.toml", "--out", "OUT"],
         {"imu.csv": lambda b: b.imu_rates, "cal.toml": lambda b: b.calibration_toml}, "OUT"),
        ("calibrate-session", ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments",
                               "{d}/seg.json", "--out", "OUT"],
         {"imu.csv": lambda b: b.cal_imu, "seg.json": lambda b: b.cal_segments}, "OUT"),
        ("allan-emit-config", ["allan", "{d}/imu.csv", "--emit-config", "OUT"],
         {"imu.csv": lambda b: b.static_inc}, "OUT"),
        ("allan-plot", ["allan", "{d}/imu.csv", "--plot", "OUT"],
         {"imu.csv": lambda b: b.static_inc}, "OUT"),
        ("budget-plot", ["budget", "{d}/sc.toml", "--plot", "OUT"],
         {"sc.toml": lambda b: b.scenario}, "OUT"),
        ("align-plot", ["align", "--imu", "{d}/imu.csv", "--lat", "50.45", "--plot", "OUT"],
         {"imu.csv": lambda b: b.static_inc}, "OUT"),
        ("study-integration", ["study", "integration", "--steps", "0.01", "--duration", "1",
                               "--out", "OUT"], {}, "OUT"),
        ("study-damping-plot", ["study", "damping", "--duration", "600", "--plot", "OUT"], {},
         "OUT"),
        ("diagnose", ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml",
                      "--init", "INITB", "--out", "OUT"],
         {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml}, "OUT"),
    ]
    for cmd, argv, files, _ in targets:
        ext = {"allan-emit-config": ".toml", "allan-plot": ".png", "budget-plot": ".png",
               "align-plot": ".png", "study-damping-plot": ".png",
               "calibrate-session": ".toml"}.get(cmd, ".csv")
        for name, path, setup, expect in [
                ("missing_folder", f"{{d}}/no/such/dir/out{ext}", None, ["no/such/dir"]),
                ("read_only_folder", f"{{d}}/ro/out{ext}", _readonly, ["ro"]),
                ("existing_folder", "{d}/outdir", None, ["outdir"])]:
            fs = dict(files)
            if name == "existing_folder":
                fs["outdir"] = FOLDER
            a = [path if x == "OUT" else x for x in argv]
            cases.append(Case(f"out/{cmd}/{name}", a, fs, expect, setup=setup))
        if "{d}/imu.csv" in argv:
            a = ["{d}/imu.csv" if x == "OUT" else x for x in argv]
            opt = argv[argv.index("OUT") - 1]
            expect = {"convert": ["OUT"]}.get(cmd, [opt if opt.startswith("--") else "imu.csv"])
            cases.append(Case(f"out/{cmd}/out_equals_input", a, files, expect))
    # INITB: the block's own start
    cases = [Case(c.id, [x if x != "INITB" else "45.0,7.0,300.0,0,0,0,0,0,30" for x in c.argv],
                  c.files, c.expect, c.code, c.setup) for c in cases]
    # outputs after the main file has been written: the report/sidecars cannot be made
    cases += [
        Case("out/navigate/report_is_a_file", nav + ["--out", "{d}/out.csv", "--report",
                                                     "{d}/rep"], {**imu, "rep": "not a folder"},
             ["rep"]),
        Case("out/navigate-aided/report_is_a_file",
             nav + ["--gnss", "{d}/gnss.csv", "--out", "{d}/out.csv", "--report", "{d}/rep"],
             {**gnss, "rep": "not a folder"}, ["rep"]),
        Case("out/navigate-aided/sidecar_is_a_folder",
             nav + ["--gnss", "{d}/gnss.csv", "--out", "{d}/out.csv"],
             {**gnss, "out_sigma.csv": FOLDER}, ["out_sigma.csv"]),
        Case("out/navigate/out_equals_truth", nav + ["--out", "{d}/truth.csv", "--truth",
                                                     "{d}/truth.csv"],
             {**imu, "truth.csv": lambda b: b.truth}, ["truth.csv"]),
        Case("out/navigate-aided/out_equals_gnss", nav + ["--gnss", "{d}/gnss.csv", "--out",
                                                          "{d}/gnss.csv"], gnss, ["gnss.csv"]),
        Case("out/navigate/unknown_extension", nav + ["--out", "{d}/out.xyz"], imu, [".xyz", "--out"]),
        Case("out/convert/unknown_extension", ["convert", "{d}/imu.csv", "{d}/out.xyz"], imu,
             [".xyz"]),
        Case("out/convert/imu_to_kml", ["convert", "{d}/imu.csv", "{d}/out.kml"], imu,
             [".kml"]),
        Case("out/simulate/out_is_a_file", ["simulate", "{d}/sc.toml", "--out", "{d}/o.txt"],
             {"sc.toml": lambda b: b.scenario, "o.txt": "x"}, ["o.txt"]),
        Case("out/allan/report_is_a_file", ["allan", "{d}/imu.csv", "--report", "{d}/rep"],
             {"imu.csv": lambda b: b.static_inc, "rep": "x"}, ["rep"]),
        Case("out/montecarlo/out_is_a_file", ["montecarlo", "{d}/mc.toml", "--out", "{d}/o.txt",
                                              "-n", "2", "--executor", "serial"],
             {"mc.toml": lambda b: b.montecarlo, "o.txt": "x"}, ["o.txt"]),
    ]
    # extensions the writer does not produce, and a plot over the scenario (round 2)
    static = {"imu.csv": lambda b: b.static_inc}
    cases += [
        Case("out/allan-plot/unsupported_extension", ["allan", "{d}/imu.csv", "--plot",
                                                      "{d}/a.jpg"], static, ["--plot", ".jpg"]),
        Case("out/allan-emit-config/unsupported_extension",
             ["allan", "{d}/imu.csv", "--emit-config", "{d}/noise.json"], static,
             ["--emit-config", ".json"]),
        Case("out/budget-plot/no_extension", ["budget", "{d}/sc.toml", "--plot", "{d}/b"],
             {"sc.toml": lambda b: b.scenario}, ["--plot", "no extension"]),
        Case("out/budget-plot/out_equals_input", ["budget", "{d}/sc.toml", "--plot",
                                                  "{d}/sc.toml"],
             {"sc.toml": lambda b: b.scenario}, ["--plot"]),
        Case("out/align-plot/unsupported_extension",
             ["align", "--imu", "{d}/imu.csv", "--lat", "50.45", "--plot", "{d}/a.txt"], static,
             ["--plot", ".txt"]),
        Case("out/calibrate-session/unsupported_extension",
             ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments", "{d}/seg.json",
              "--out", "{d}/cal.csv"],
             {"imu.csv": lambda b: b.cal_imu, "seg.json": lambda b: b.cal_segments},
             ["--out", ".csv"]),
        Case("out/diagnose/unsupported_extension",
             ["diagnose", "--imu", "{d}/imu.csv", "--config", "{d}/block.toml", "--init",
              "45.0,7.0,300.0,0,0,0,0,0,30", "--out", "{d}/traj.txt"],
             {"imu.csv": lambda b: b.block_imu, "block.toml": lambda b: b.block_toml},
             ["--out", ".txt"]),
    ]
    mc = ["montecarlo", "{d}/mc.toml", "--out", "{d}/mc", "-n", "2", "--executor", "serial",
          "--resume"]
    for name, files, expect in [
            ("resume_foreign_folder", {"mc/notes.txt": "someone else's folder"}, ["mc"]),
            ("resume_foreign_subfolder", {"mc/data/x.csv": "t\n1\n"}, ["mc", "data"]),
            ("resume_junk_json", {"mc/montecarlo.json": "{junk"}, ["montecarlo.json"]),
            ("resume_binary_json", {"mc/montecarlo.json": C.junk(100, seed=8)},
             ["montecarlo.json"]),
            ("resume_json_array", {"mc/montecarlo.json": "[1, 2]"}, ["montecarlo.json"]),
            ("resume_15_byte_parquet", None, ["run_000000.parquet"]),
    ]:
        fs = {"mc.toml": lambda b: b.montecarlo}
        fs.update(files or {})
        cases.append(Case(f"out/montecarlo/{name}", mc, fs, expect,
                          setup=None if files else _mc_truncated_run))
    return cases


def _symlink_loop(folder: Path) -> None:
    """``loop.csv`` -> ``loop2`` -> ``loop.csv``: a symbolic-link loop as the input."""
    os.symlink(folder / "loop2", folder / "loop.csv")
    os.symlink(folder / "loop.csv", folder / "loop2")
    return None


def _psins_count(text: str, line: int, field: int, value: str) -> str:
    """A PSINS log with field ``field`` of line ``line`` (1-based) set to ``value``."""
    lines = text.splitlines()
    parts = lines[line - 1].split()
    parts[field] = value
    lines[line - 1] = " ".join(parts)
    return "\n".join(lines) + "\n"


def _pos_field(text: str, k: int, field: int, value: str) -> str:
    """Field ``field`` (0-based, date first) of data line ``k`` of a .pos set to ``value``."""
    lines, data = _pos_data_lines(text)
    f = lines[data[k]].split()
    f[field] = value
    lines[data[k]] = "  ".join(f)
    return "\n".join(lines) + "\n"


#: a TOML value nested 3000 arrays deep (Python's tomllib recurses per level)
DEEP_TOML = "deep = " + "[" * 3000 + "]" * 3000 + "\n"


def fuzz_found_cases() -> list[Case]:
    """Defects found by the mutation fuzzer of the command line (seeded, ``/tmp/h12``)."""
    nav = ["navigate", "--imu", "{d}/imu.csv", "--init", INIT, "--out", "{d}/out.csv"]
    imu = {"imu.csv": lambda b: b.imu_inc}
    return [
        # a symbolic-link loop as an input: RuntimeError of Path.resolve escaped
        Case("fuzz/convert/symlink_loop", ["convert", "{d}/loop.csv", "{d}/out.parquet"], {},
             ["loop.csv"], setup=_symlink_loop),
        Case("fuzz/navigate/baro_symlink_loop",
             nav + ["--gnss", "{d}/gnss.csv", "--baro", "{d}/loop.csv"],
             {**imu, "gnss.csv": lambda b: b.gnss}, ["loop.csv"], setup=_symlink_loop),
        # the scenario a symbolic-link loop: the raw '[Errno 40] ...' instead of 'FILE: ...'
        Case("fuzz/budget/scenario_symlink_loop", ["budget", "{d}/loop.csv"], {},
             ["error: {d}/loop.csv: "], setup=_symlink_loop),
        # TOML nested too deeply: RecursionError of tomllib escaped
        Case("fuzz/navigate/config_deep_nesting", nav + ["--config", "{d}/nav.toml"],
             {**imu, "nav.toml": lambda b: b.nav_toml + DEEP_TOML}, ["nav.toml"]),
        Case("fuzz/simulate/scenario_deep_nesting", ["simulate", "{d}/sc.toml", "--out",
                                                     "{d}/sim"],
             {"sc.toml": lambda b: b.scenario + DEEP_TOML}, ["sc.toml"]),
        Case("fuzz/budget/scenario_deep_nesting", ["budget", "{d}/sc.toml"],
             {"sc.toml": lambda b: b.scenario + DEEP_TOML}, ["sc.toml"]),
        # a PSINS count of 1e308 (an integer): align skipped the plausibility check and
        # failed inside scipy's rotation ("Non-positive determinant"), no file named
        Case("fuzz/align/psins_count_1e308", ["align", "--imu", "{d}/log.imu", "--lat",
                                              "50.45"],
             {"log.imu": lambda b: _psins_count(b.imu_psins, 12, 4, "1e308")},
             ["log.imu", "'dv_"]),
        # update intervals so short that the arrays cannot be allocated
        Case("fuzz/study-integration/steps_1e-300", ["study", "integration", "--steps",
                                                     "1e-300", "--duration", "2"], {},
             ["--steps"]),
        Case("fuzz/study-methods/steps_1e-300", ["study", "methods", "--steps", "1e-300",
                                                 "--duration", "1", "--time-updates", "0"], {},
             ["--steps"]),
        Case("fuzz/study-methods/time_updates_huge", ["study", "methods", "--steps", "0.1",
                                                      "--duration", "1", "--time-updates",
                                                      "99999999999"], {}, ["--time-updates"]),
        # 1e11 Monte Carlo runs per point: ran (for ever) instead of refusing
        Case("fuzz/study-quantization/runs_huge", ["study", "quantization", "--lsbs", "1",
                                                   "--cycles", "10", "--periods", "2", "--runs",
                                                   "99999999999", "--workers", "1"], {},
             ["--runs"]),
        # one coning period per point: failed in the sweep, no option named
        Case("fuzz/study-bandwidth/one_period", ["study", "bandwidth", "--amplitudes", "1",
                                                 "--freqs", "1", "--rate", "400", "--periods",
                                                 "1", "--min-duration", "0.5", "--workers",
                                                 "1"], {}, ["--periods"]),
        # an integer of 400 digits in a CSV cell: OverflowError of pandas escaped
        Case("fuzz/navigate/gnss_400_digit_time", nav + ["--gnss", "{d}/gnss.csv"],
             {**imu, "gnss.csv": lambda b: C.set_cell(b.gnss, 4, "t", "1" * 400)},
             ["gnss.csv", "line 4", "'t'"]),
        # segments JSON nested too deeply: RecursionError of json escaped
        Case("fuzz/calibrate-session/segments_deep_nesting",
             ["calibrate", "session", "--imu", "{d}/imu.csv", "--segments", "{d}/seg.json",
              "--out", "{d}/cal.toml"],
             {"imu.csv": lambda b: b.cal_imu, "seg.json": "[" * 5000 + "]" * 5000},
             ["seg.json"]),
        # a start altitude of 1e308 m: failed in the IMU synthesis, no file or key named
        Case("fuzz/simulate/start_alt_1e308", ["simulate", "{d}/sc.toml", "--out", "{d}/sim"],
             {"sc.toml": lambda b: b.scenario.replace('alt = "180 m"', 'alt = "1e308 m"')},
             ["sc.toml", "trajectory.start.alt"]),
        # a sample rate of 1e308 Hz: taus of 1e-308 s overflowed in the fit, no option named
        Case("fuzz/allan/rate_1e308", ["allan", "{d}/imu.csv", "--rate", "1e308"],
             {"imu.csv": lambda b: b.static_inc}, ["--rate"]),
        Case("fuzz/allan/rate_1e-300", ["allan", "{d}/imu.csv", "--rate", "1e-300"],
             {"imu.csv": lambda b: b.static_inc}, ["--rate"]),
        # a TOML integer of 400 digits as a quantity: OverflowError of float() escaped
        Case("fuzz/budget/integer_400_digits", ["budget", "{d}/sc.toml"],
             {"sc.toml": lambda b: b.scenario.replace('sigma_horizontal = "2 m"',
                                                      "sigma_horizontal = " + "1" * 400)},
             ["sc.toml", "gnss.sigma_horizontal"]),
        # sdu = 0 in a .pos: refused later by the filter as file 'gnss', frame row 2
        Case("fuzz/navigate/pos_zero_sdu", nav + ["--gnss", "{d}/gnss.pos"],
             {**imu, "gnss.pos": lambda b: _pos_field(b.gnss_pos, 2, 9, "0.0000")},
             ["gnss.pos", "line 10", "'sigma_d'"]),
        # a record with one static pose: the message did not name the file
        Case("fuzz/calibrate-multi/one_pose", ["calibrate", "multi-position", "--imu",
                                               "{d}/imu.csv", "--out", "{d}/cal.toml"],
             {"imu.csv": lambda b: b.static_rates}, ["imu.csv", "poses"]),
    ]


def all_cases() -> list[Case]:
    cases = (imu_cases() + aid_cases() + option_cases() + toml_cases() + out_cases()
             + fuzz_found_cases())
    ids = [c.id for c in cases]
    dup = {i for i in ids if ids.count(i) > 1}
    assert not dup, f"duplicate case ids: {sorted(dup)[:5]}"
    return cases
