"""Every tutorial script in ``examples/`` runs (small sizes, ``--quick``) and passes its own
check; every script has its page in ``docs/tutorials/`` that includes it, and every page's
script exists.

The scripts run in a subprocess from an empty temporary folder, with the ``strapdown`` this
test process imports (its folder first on ``PYTHONPATH``). A script whose recorded data set
is absent prints ``skipped: ... not found`` and exits 0; the test then skips with that line
as the reason.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import strapdown

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
PAGES = ROOT / "docs" / "tutorials"
SCRIPTS = sorted(EXAMPLES.glob("tutorial_*.py"))
INCLUDE = re.compile(r'^--8<-- "(examples/tutorial_[a-z_]+\.py)"\s*$', re.M)

#: A line each script prints when it ran through (besides its ``check passed`` line).
KEY_LINES = {
    "tutorial_simulate_navigate.py": r"horizontal position error RMS [\d.]+ m",
    "tutorial_ublox_walk.py": r"against \d+ RTK-fixed epochs of the RTKLIB solution",
    "tutorial_alignment.py": r"fine +over \d+ s: roll error [-+]\d+ arcsec",
    "tutorial_calibration.py": r"at rest, \| \|f\| - g \| max: raw [\d.]+ m/s\^2",
    "tutorial_allan_noise.py": r"gyro x: white noise [\d.]+ deg/sqrt\(h\)",
    "tutorial_montecarlo_dask.py": r"mean NEES [\d.]+ for 9 states",
    "tutorial_design_studies.py": r"Fig\. 3\.5: rotvec +optimum",
}


def _run(script: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, MPLBACKEND="Agg")
    src = str(Path(strapdown.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([src] + [p for p in [env.get("PYTHONPATH")] if p])
    return subprocess.run([sys.executable, str(script), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=900)


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_tutorial_runs_and_passes_its_check(script, tmp_path):
    run = _run(script, "--quick", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    if "check passed" not in run.stdout:
        skipped = [ln for ln in run.stdout.splitlines() if ln.startswith("skipped:")]
        assert skipped, run.stdout + run.stderr
        pytest.skip(skipped[0])
    assert re.search(KEY_LINES[script.name], run.stdout), run.stdout
    assert "Traceback" not in run.stderr, run.stderr
    assert any((tmp_path / "out").iterdir())              # it wrote into --out
    assert [p.name for p in tmp_path.iterdir()] == ["out"]   # and nowhere else


@pytest.mark.parametrize("name", ["tutorial_ublox_walk.py", "tutorial_calibration.py"])
def test_real_data_tutorial_without_data_says_skipped(name, tmp_path):
    run = _run(EXAMPLES / name, "--quick", "--data", str(tmp_path / "none"),
               "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("skipped: ") and "not found" in run.stdout, run.stdout
    assert not (tmp_path / "out").exists()


def test_every_tutorial_has_a_page_and_every_page_a_script():
    assert len(SCRIPTS) >= 7
    included = {}
    for page in sorted(PAGES.glob("*.md")):
        for target in INCLUDE.findall(page.read_text(encoding="utf-8")):
            assert (ROOT / target).is_file(), f"{page.name} includes missing {target}"
            included[target] = page
    for script in SCRIPTS:
        assert f"examples/{script.name}" in included, f"{script.name} has no page"
        # the include sits in a python fence, so the page shows the script as code
        text = included[f"examples/{script.name}"].read_text(encoding="utf-8")
        assert f'```python\n--8<-- "examples/{script.name}"\n```' in text
    index = (PAGES / "index.md").read_text(encoding="utf-8")
    for page in set(included.values()):
        assert f"({page.name})" in index, f"index.md does not list {page.name}"
