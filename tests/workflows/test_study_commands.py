"""``strapdown study ...``: option errors, missing output folders, atomic outputs."""
import pandas as pd
import pytest
from typer.testing import CliRunner

from strapdown.cli import app

runner = CliRunner()


def _one_line_error(res, option):
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in res.output, res.output
    assert lines[0].startswith("error: ") and f"option '{option}'" in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("args,option", [
    (["integration", "--steps", "abc"], "--steps"),
    (["integration", "--steps", "0.01,-1"], "--steps"),
    (["integration", "--duration", "0"], "--duration"),
    (["damping", "--duration", "0"], "--duration"),
    (["damping", "--zeta", "-0.5"], "--zeta"),
    (["damping", "--channel", "up"], "--channel"),
    (["bandwidth", "--freqs", "1,x"], "--freqs"),
    (["bandwidth", "--rate", "0"], "--rate"),
    (["quantization", "--carry", "maybe"], "--carry"),
    (["wordlength", "--bits", "16,x"], "--bits"),
    (["methods", "--steps", "0"], "--steps"),
    (["requirements", "--drift", "0"], "--drift"),
])
def test_bad_option_values(args, option):
    _one_line_error(runner.invoke(app, ["study", *args]), option)


def test_damping_duration_needs_two_samples():
    line = _one_line_error(runner.invoke(app, ["study", "damping", "--duration", "0.1",
                                               "--rate", "5"]), "--duration")
    assert ">= 0.4 s" in line and "np.float64" not in line


@pytest.mark.parametrize("cmd", [["integration", "--steps", "0.01", "--duration", "1"],
                                 ["damping"], ["bandwidth"], ["requirements", "--no-verify"]])
@pytest.mark.parametrize("opt", ["--out", "--plot"])
def test_missing_output_folder_is_one_line(tmp_path, cmd, opt):
    target = tmp_path / "missing" / ("x.png" if opt == "--plot" else "x.csv")
    line = _one_line_error(runner.invoke(app, ["study", *cmd, opt, str(target)]), opt)
    assert str(target.parent) in line
    assert not (tmp_path / "missing").exists()


def test_integration_outputs_atomic(tmp_path):
    out, png = tmp_path / "t.csv", tmp_path / "f.png"
    res = runner.invoke(app, ["study", "integration", "--steps", "0.01,0.02", "--duration",
                              "1", "--out", str(out), "--plot", str(png)])
    assert res.exit_code == 0, res.output
    table = pd.read_csv(out, dtype={"figure": str})
    assert set(table["figure"]) == {"2.10", "2.11"}
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "t.csv"]   # no temp files
    # a failure at the figure removes the table written just before it
    out2 = tmp_path / "t2.csv"
    res = runner.invoke(app, ["study", "integration", "--steps", "0.01", "--duration", "1",
                              "--out", str(out2), "--plot", str(tmp_path / "f.notaformat")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "t.csv"]
