"""Issue 18, the house: ``strapdown navigate`` in modules of one idea each, and the two
import circles broken with it (``io.imu_stream`` -> the workflow; the Monte Carlo runner
-> the workflow's default run function).

The imports are read from the source text (``ast``, every import statement, including
those inside functions and under ``if __name__ == "__main__"``), not from what a run
happens to import.
"""
from __future__ import annotations

import ast
import inspect
from pathlib import Path

import pytest

import strapdown

SRC = Path(strapdown.__file__).resolve().parent          # .../src/strapdown
NAVIGATE = sorted((SRC / "workflows").glob("navigate*.py"))


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path) -> set[str]:
    """Every ``strapdown...`` module named by an import statement of the file (relative
    imports resolved; ``from pkg import name`` gives ``pkg`` and ``pkg.name``)."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{a.name}" for a in node.names)
    return {m for m in found if m == "strapdown" or m.startswith("strapdown.")}


def test_io_imports_nothing_from_workflows():
    offenders = {_module_name(p): sorted(m for m in _imports(p)
                                         if m.startswith("strapdown.workflows"))
                 for p in sorted((SRC / "io").rglob("*.py"))}
    assert {k: v for k, v in offenders.items() if v} == {}


def test_montecarlo_runner_imports_no_workflow():
    used = _imports(SRC / "analysis" / "montecarlo.py")
    assert sorted(m for m in used if m.startswith("strapdown.workflows")) == []


def test_montecarlo_run_function_is_passed_in():
    """No default that reaches back into the workflows: the caller gives the run."""
    from strapdown.analysis import montecarlo as mc
    for fn in (mc.throughput, mc.benchmark):
        assert inspect.signature(fn).parameters["run_fn"].default is inspect.Parameter.empty
    with pytest.raises(TypeError, match="run_fn"):
        mc.throughput(1, 1, "serial")


def test_navigate_modules_form_no_circle_with_io():
    """The command's modules, the IMU readers and the truth metrics: no module reaches
    back to one that imports it (depth-first search for a back edge)."""
    files = NAVIGATE + [SRC / "workflows" / "truth_metrics.py",
                        SRC / "io" / "imu_stream.py", SRC / "io" / "imu_calibrated.py"]
    graph = {_module_name(p): _imports(p) for p in files if p.exists()}
    graph = {m: {d for d in deps if d in graph and d != m} for m, deps in graph.items()}
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> list[str] | None:
        state[m] = 1
        for d in sorted(graph[m]):
            if state.get(d) == 1:
                return path + [m, d]
            if d not in state and (cycle := visit(d, path + [m])):
                return cycle
        state[m] = 2
        return None

    cycles = [c for m in sorted(graph) if m not in state and (c := visit(m, []))]
    assert cycles == []


def test_navigate_modules_are_short():
    """No navigate module over 800 lines (issue 18), the CLI's three names still in
    ``strapdown.workflows.navigate``."""
    lines = {p.name: len(p.read_text(encoding="utf-8").splitlines()) for p in NAVIGATE}
    assert len(lines) > 1 and max(lines.values()) <= 800, lines
    from strapdown.workflows.navigate import (load_navigate_config, run_navigate,
                                              run_navigate_aided)
    assert callable(load_navigate_config) and callable(run_navigate)
    assert run_navigate_aided.__module__ == "strapdown.workflows.navigate"
