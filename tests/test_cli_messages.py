"""One-line error messages that name the place and the cause (issue: bad-input corpus).

Each expected message is written out here from the input that was given (the file
name, the key, the option, the byte that cannot be decoded), never taken from the code.
"""
from __future__ import annotations

import errno
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app
from strapdown.config import ConfigError, Spec, load_config, validate
from strapdown.errors import InputError

runner = CliRunner()
PNG = b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"


def _one_error_line(res, code: int = 2) -> str:
    assert res.exit_code == code, res.output
    text = res.stderr.strip()
    assert "\n" not in text, text
    assert text.startswith("error: "), text
    assert "Usage:" not in res.output and "Try '" not in res.output
    return text


# --------------------------------------------------------------------- click usage errors
@pytest.mark.parametrize("args, expected", [
    (["navigate", "--imu", "a.csv", "--out", "o.csv", "--coning-samples", "two"],
     "error: option '--coning-samples': expected an integer, got 'two' "
     "(see 'strapdown navigate --help')"),
    (["navigate", "--out", "o.csv"],
     "error: option '--imu': required option missing (see 'strapdown navigate --help')"),
    (["navigate", "--imu"],
     "error: option '--imu': expected a value after it (see 'strapdown navigate --help')"),
    (["navigate", "--imu", "a.csv", "--out", "o.csv", "--attitude", "eulr"],
     "error: option '--attitude': expected one of 'euler', 'dcm', 'quaternion', 'rotvec', "
     "got 'eulr' (see 'strapdown navigate --help')"),
    (["simulate"],
     "error: argument 'SCENARIO': missing; expected a value (see 'strapdown simulate --help')"),
    (["navgate"],
     "error: unknown command 'navgate' of 'strapdown'; did you mean 'navigate'? "
     "(see 'strapdown --help')"),
    (["study", "integ"],
     "error: unknown command 'integ' of 'strapdown study'; did you mean 'integration'? "
     "(see 'strapdown study --help')"),
])
def test_usage_errors_are_one_line_naming_the_option(args, expected):
    assert _one_error_line(runner.invoke(app, args)) == expected


def test_unknown_option_is_named_with_a_suggestion_and_help_still_works():
    text = _one_error_line(runner.invoke(app, ["allan", "a.csv", "--json-out", "x"]))
    assert text.startswith("error: option '--json-out': no such option of 'strapdown allan'")
    assert "did you mean '--json'" in text and text.endswith("(see 'strapdown allan --help')")
    res = runner.invoke(app, ["navigate", "--help"])
    assert res.exit_code == 0 and res.stdout.startswith("Usage: ")
    res = runner.invoke(app, [])
    assert res.exit_code == 2 and "Usage: " in res.output


# --------------------------------------------------------------------- UTF-8 and files
def test_binary_toml_names_the_file_and_the_byte(tmp_path):
    path = tmp_path / "nav.toml"
    path.write_bytes(PNG)
    with pytest.raises(ConfigError) as info:
        load_config(path, {"a": Spec(type=int, default=1)})
    assert str(info.value) == (f"{path}: not a UTF-8 text file (byte 0x89 at offset 0); "
                               "expected a TOML file")


def test_latin1_toml_names_the_offset(tmp_path):
    path = tmp_path / "latin.toml"
    path.write_bytes("name = 'caf\u00e9'\n".encode("latin-1"))      # é = 0xe9 at offset 11
    with pytest.raises(ConfigError, match=r"\(byte 0xe9 at offset 11\); expected a TOML"):
        load_config(path, {"name": Spec(type=str)})


def test_binary_diagnose_config_and_block_and_segments(tmp_path):
    from strapdown.calibration.session_segments import read_segments
    from strapdown.diagnostics.block import load_block
    from strapdown.workflows.diagnose import load_diagnose_config
    path = tmp_path / "bad.toml"
    path.write_bytes(PNG)
    for load in (load_diagnose_config, load_block):
        with pytest.raises(InputError) as info:
            load(path)
        assert str(info.value).startswith(f"{path}: not a UTF-8 text file (byte 0x89")
    seg = tmp_path / "segments.json"
    seg.write_bytes(PNG)
    with pytest.raises(InputError) as info:
        read_segments(seg)
    assert str(info.value) == (f"{seg}: not a UTF-8 text file (byte 0x89 at offset 0); "
                               "expected a JSON segments file")


# --------------------------------------------------------------------- integer keys
@pytest.mark.parametrize("value, expected", [
    ('"two"', "expected an integer, got a string ('two')"),
    ("2.0", "expected an integer, got 2.0 (write it without '.0')"),
    ("2.5", "expected an integer, got a number (2.5)"),
    ("true", "expected an integer, got a boolean (true)"),
])
def test_navigator_integer_keys_name_file_line_and_key(tmp_path, value, expected):
    from strapdown.mechanization.navigator import NavigatorConfig
    from strapdown.workflows.navigate_config import load_navigate_config
    path = tmp_path / "nav.toml"
    path.write_text(f"# navigator options\n[navigator]\nconing_samples = {value}\n")
    table, _ = load_navigate_config(path, integration=False)
    with pytest.raises(ConfigError) as info:
        NavigatorConfig.from_mapping(table, source=str(path))
    assert str(info.value) == f"{path}, line 3, key 'navigator.coning_samples': {expected}"


def test_navigator_range_error_names_the_key(tmp_path):
    from strapdown.mechanization.navigator import NavigatorConfig
    with pytest.raises(ConfigError) as info:
        NavigatorConfig.from_mapping({"coning_samples": 9}, source="nav.toml")
    assert info.value.key == "navigator.coning_samples" and "1..6" in str(info.value)


# --------------------------------------------------------------------- positive quantities
def test_diagnose_sigma_zero_is_rejected_by_the_schema(tmp_path):
    from strapdown.workflows.diagnose import load_diagnose_config
    path = tmp_path / "diag.toml"
    path.write_text('[gyro_block]\npreset = "cone6"\nsigma = "0 rad"\n\n'
                    '[accel_block]\npreset = "cone6"\nsigma = "3.3e-5 m/s"\n')
    with pytest.raises(ConfigError) as info:
        load_diagnose_config(path)
    assert str(info.value).startswith(f"{path}, line 3, key 'gyro_block.sigma': value 0.0 rad "
                                      "is not above 0.0 rad")


def test_block_sigma_zero_is_rejected():
    from strapdown.diagnostics.block import RedundantBlock
    with pytest.raises(ConfigError, match="key 'block.sigma_gyro'"):
        RedundantBlock.from_table({"preset": "cone6", "sigma_gyro": "0 deg/s"}, "b.toml")


def test_exclusive_minimum():
    spec = {"s": Spec(unit="m", min=0.0, exclusive_min=True)}
    assert validate({"s": "1 mm"}, spec)["s"] == pytest.approx(1e-3)
    with pytest.raises(ConfigError, match="expected a value > 0.0 m"):
        validate({"s": "0 m"}, spec)


# --------------------------------------------------------------------- align window
def _static_csv(path: Path, seconds: float = 10.0, rate: float = 100.0) -> Path:
    n = int(seconds * rate) + 1
    t = np.arange(n) / rate
    pd.DataFrame({"t": t, "gyro_x": 1e-5, "gyro_y": 0.0, "gyro_z": 5e-5, "accel_x": 0.0,
                  "accel_y": 0.0, "accel_z": -9.80665}).to_csv(path, index=False)
    return path


def test_align_start_is_blamed_on_start(tmp_path):
    imu = _static_csv(tmp_path / "ten.csv")
    base = ["align", "--imu", str(imu), "--lat", "45"]
    text = _one_error_line(runner.invoke(app, base + ["--start", "100"]))
    assert text.startswith("error: option '--start': 100 s is outside the data [0, 10] s")
    # 9.995 s leaves the single sample at 10 s: the start is at fault, not --duration
    text = _one_error_line(runner.invoke(app, base + ["--start", "9.995"]))
    assert text.startswith("error: option '--start': the interval [9.995, 10] s holds 1 IMU "
                           "sample") and "--duration" not in text
    text = _one_error_line(runner.invoke(app, base + ["--start", "2", "--duration", "20"]))
    assert text.startswith("error: option '--duration': the interval [2, 22] s is outside")
    assert "at most 8 s" in text


# --------------------------------------------------------------------- warnings
def _run_cli(code: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("PYTHONWARNINGS", None)
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, text=True,
                          capture_output=True, timeout=120)


def test_no_numpy_warning_before_an_error(tmp_path):
    """A command that hits a numpy RuntimeWarning and then fails on bad input prints only
    its error line (real console script path: no pytest warning capture in between)."""
    code = ("import sys, numpy as np\n"
            "import strapdown.workflows.convert as c\n"
            "from strapdown.errors import InputError\n"
            "def bad(*a, **k):\n"
            "    np.zeros(3) / np.zeros(3)\n"
            "    raise InputError('expected a number', file='in.csv', row=3, column='lat')\n"
            "c.run_convert = bad\n"
            "from strapdown.cli import app\n"
            "sys.argv = ['strapdown', 'convert', 'in.csv', 'out.csv']\n"
            "app()\n")
    res = _run_cli(code, tmp_path)
    assert res.returncode == 2, res.stderr
    assert res.stderr.strip() == "error: in.csv, line 3, column 'lat': expected a number"


def test_a_package_warning_is_one_warning_line(tmp_path):
    (tmp_path / "gnss.csv").write_text("t,lat,lon,alt\n0,45.0,7.0,100.0\n1,45.00001,7.0,100.0\n"
                                       "2,45.00001,7.0,100.0\n3,45.00003,7.0,100.0\n")
    code = ("import sys\nfrom strapdown.cli import app\n"
            "sys.argv = ['strapdown', 'convert', 'gnss.csv', 'out.csv']\napp()\n")
    res = _run_cli(code, tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stderr.strip() == ("warning: gnss.csv: 1 stale GNSS epoch (lat, lon, alt repeat "
                                  "the previous epoch exactly while t advances) at line 4; "
                                  "flagged in column 'stale', not dropped")


# --------------------------------------------------------------------- numbers and files
def test_numpy_scalars_print_as_plain_numbers():
    from strapdown.errors import plain_numbers
    x, n = np.float64(0.0), np.int64(3)
    assert str(InputError(f"got {x!r} and {(x, n)!r}", file="f.csv")) == \
        "f.csv: got 0.0 and (0.0, 3)"
    assert plain_numbers(repr([np.float32(1.5), np.True_])) == "[1.5, True]"


def test_read_only_target_is_named_not_its_temporary_file(tmp_path, monkeypatch):
    """The temporary file cannot be created (as in a read-only folder; simulated, since
    root may write anywhere): the error names the file asked for."""
    import builtins

    from strapdown.io import _csv_write
    real_open = builtins.open

    def deny(file, *args, **kwargs):
        if str(file).endswith(".tmp"):
            raise PermissionError(errno.EACCES, "Permission denied", str(file))
        return real_open(file, *args, **kwargs)

    monkeypatch.setattr(_csv_write, "open", deny, raising=False)
    target = tmp_path / "ro" / "traj.csv"
    target.parent.mkdir()
    with pytest.raises(InputError) as info:
        _csv_write.write_csv_atomic(pd.DataFrame({"t": [0.0, 1.0]}), target)
    assert str(info.value) == (f"{target}: cannot write the file: permission denied (is the "
                               f"folder '{target.parent}' writable?)")
    assert list(target.parent.iterdir()) == []


def test_atomic_path_renames_on_success_and_cleans_up_on_failure(tmp_path):
    from strapdown.io.atomic import atomic_path
    target = tmp_path / "out.json"
    with atomic_path(target) as tmp:
        tmp.write_text(json.dumps({"a": 1}))
    assert json.loads(target.read_text()) == {"a": 1}
    with pytest.raises(RuntimeError):
        with atomic_path(target) as tmp:
            tmp.write_text("partial")
            raise RuntimeError("boom")
    assert json.loads(target.read_text()) == {"a": 1}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
    with pytest.raises(InputError) as info:
        with atomic_path(tmp_path / "missing" / "x.csv"):
            pass
    assert str(info.value).startswith(f"{tmp_path / 'missing' / 'x.csv'}: cannot write")
