"""The command line as a package: ``--version``, ``--help`` without numerical imports, no
import of the CLI from below it, file sizes, and ``py.typed`` shipped with the package."""
from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from importlib import metadata, resources
from pathlib import Path

import pytest
from typer.testing import CliRunner

import strapdown
from strapdown.cli import app

PACKAGE = Path(strapdown.__file__).parent
SRC = PACKAGE.parent
NUMERICAL = ("numpy", "pandas", "scipy", "numba", "matplotlib")

runner = CliRunner()


def _child_env() -> dict[str, str]:
    """The environment of a child Python that imports this same strapdown."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(SRC), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("PYTHONWARNINGS", None)
    return env


def test_version_prints_the_installed_distribution_version():
    res = runner.invoke(app, ["--version"])
    assert res.exit_code == 0, res.output
    assert res.output == f"strapdown {metadata.version('strapdown')}\n"
    assert res.output.startswith("strapdown 0.")
    # the root help lists it
    assert "--version" in runner.invoke(app, ["--help"]).output


def _all_commands() -> list[list[str]]:
    """Every command path of the app, e.g. ['study', 'bandwidth'] (from click's tree)."""
    import typer

    paths: list[list[str]] = []

    def walk(cmd, path):
        paths.append(path)
        for name, sub in (getattr(cmd, "commands", None) or {}).items():
            walk(sub, path + [name])

    walk(typer.main.get_command(app), [])
    return paths


_HELP_DRIVER = r"""
import contextlib, io, json, sys
from strapdown.cli import app
heavy = set(json.loads(sys.argv[1]))
report = {}
for args in json.loads(sys.argv[2]):
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            app(args, prog_name="strapdown")
        except SystemExit as exc:
            code = exc.code
    loaded = sorted(m for m in heavy if m in sys.modules)
    report[" ".join(args)] = {"code": code, "numerical": loaded}
print(json.dumps(report))
"""


def test_help_of_every_command_imports_nothing_numerical():
    """``strapdown --version``, ``strapdown --help`` and ``strapdown CMD --help`` for every
    command and group load none of numpy, pandas, scipy, numba, matplotlib (one child
    process; the modules loaded accumulate, so the first command that loads one is named)."""
    commands = _all_commands()
    assert len(commands) >= 26 and ["study", "bandwidth"] in commands
    runs = [["--version"]] + [c + ["--help"] for c in commands]
    res = subprocess.run([sys.executable, "-c", _HELP_DRIVER, json.dumps(NUMERICAL),
                          json.dumps(runs)], env=_child_env(), capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    report = json.loads(res.stdout)
    assert len(report) == len(runs)
    for args, r in report.items():
        assert r["code"] in (0, None), (args, r)
        assert r["numerical"] == [], f"'strapdown {args}' imports {r['numerical']}"


def _imports_of(path: Path) -> list[str]:
    """Absolute module names imported by a source file (relative imports resolved)."""
    rel = path.relative_to(SRC).with_suffix("")
    package = list(rel.parts[:-1])      # the package of a module and of an __init__
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            names.append(mod)
            names += [f"{mod}.{a.name}" for a in node.names]
    return names


def test_nothing_below_the_command_line_imports_it():
    """The circle cli <-> workflows/study_* is broken: no module outside ``strapdown.cli``
    imports ``strapdown.cli`` (lazily inside a function either)."""
    offenders = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.parent == PACKAGE / "cli" or path == PACKAGE / "cli.py":
            continue
        for name in _imports_of(path):
            if name == "strapdown.cli" or name.startswith("strapdown.cli."):
                offenders.append(f"{path.relative_to(SRC)}: {name}")
    assert offenders == []


def test_command_line_sources_are_at_most_800_lines():
    import strapdown.cli as cli
    root = Path(cli.__file__)
    files = sorted(root.parent.glob("*.py")) if root.name == "__init__.py" else [root]
    sizes = {f.name: len(f.read_text(encoding="utf-8").splitlines()) for f in files}
    assert max(sizes.values()) <= 800, sizes


def test_py_typed_is_a_resource_of_the_package():
    assert (resources.files("strapdown") / "py.typed").is_file()


_BUILD_DRIVER = r"""
import sys, warnings
warnings.simplefilter("ignore")
from setuptools.dist import Distribution
dist = Distribution()
dist.script_name = "setup.py"
dist.parse_config_files()
cmd = dist.get_command_obj("build_py")
cmd.build_lib = sys.argv[1]
cmd.compile = 0
dist.run_command("build_py")
"""


def test_built_package_ships_py_typed(tmp_path):
    """setuptools' own build (``build_py``, what a wheel is made of) of a clean copy of the
    project puts ``py.typed`` beside ``strapdown/__init__.py`` (PEP 561)."""
    project = Path(__file__).resolve().parents[2]     # the checkout these tests belong to
    if not (project / "pyproject.toml").is_file():
        pytest.skip("not a source checkout")
    copy = tmp_path / "project"
    (copy / "src").mkdir(parents=True)
    for name in ("pyproject.toml", "README.md"):
        if (project / name).is_file():
            (copy / name).write_bytes((project / name).read_bytes())
    import shutil
    shutil.copytree(project / "src" / "strapdown", copy / "src" / "strapdown",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    res = subprocess.run([sys.executable, "-c", _BUILD_DRIVER, str(tmp_path / "lib")],
                         cwd=copy, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    assert (tmp_path / "lib" / "strapdown" / "__init__.py").is_file()
    assert (tmp_path / "lib" / "strapdown" / "py.typed").is_file()
