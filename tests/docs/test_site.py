"""The documentation site builds with warnings as errors (``mkdocs build --strict``).

The build fails on a broken link or anchor, a page left out of the navigation, an
unresolved cross reference (``[name][strapdown.x.y]``), a missing snippet
(``--8<--``, ``check_paths``), a griffe warning about a docstring, or an error in the
generated references (``docs/hooks/generated.py``). It runs in a subprocess from the
repository root into a temporary folder, exactly as the README's command does.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytest.importorskip("mkdocs", reason="the docs extra is not installed: pip install '.[docs]'")
pytest.importorskip("mkdocstrings", reason="the docs extra is not installed")
pytest.importorskip("material", reason="the docs extra is not installed")


def test_site_builds_strict(tmp_path):
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
        check=False, cwd=ROOT, env=env, capture_output=True, text=True, timeout=900)
    warnings = [line for line in proc.stderr.splitlines()
                if line.startswith(("WARNING", "ERROR")) or "Traceback" in line]
    assert proc.returncode == 0, "mkdocs build --strict failed:\n" + "\n".join(
        warnings or proc.stderr.splitlines()[-30:])
    site = tmp_path / "site"
    for page in ("index.html", "getting-started/index.html", "formats/index.html",
                 "reference/configuration/index.html", "reference/cli/index.html",
                 "reference/api/index.html", "reference/api/strapdown.config_reference/index.html"):
        assert (site / page).is_file(), f"{page} not built"
