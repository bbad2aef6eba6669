"""mkdocs hook: the pages generated at build time (nothing generated is committed).

- ``reference/configuration.md`` from the schemas (:mod:`strapdown.config_reference`);
- ``reference/cli.md`` from the typer app (``cli_reference.py`` beside this file);
- ``reference/api/<module>.md``: one page per public module of ``src/strapdown``
  (no ``_``-prefixed part), found by walking the source tree, so that new modules
  appear without edits; each page is a mkdocstrings ``::: module`` directive, and the
  pages are put into the navigation under *Reference → API*.

The package is imported from ``src/`` of this checkout (not from an installed copy),
as mkdocstrings reads the docstrings from there.
"""
from __future__ import annotations

import sys
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
sys.path[:0] = [str(SRC), str(Path(__file__).resolve().parent)]

import cli_reference


def _use_checkout() -> None:
    """Import ``strapdown`` from ``src/`` of this checkout, even where an installed copy
    was imported first."""
    module = sys.modules.get("strapdown")
    if module is not None and SRC not in Path(module.__file__ or "").resolve().parents:
        for name in [n for n in sys.modules if n == "strapdown" or n.startswith("strapdown.")]:
            del sys.modules[name]
    if str(SRC) not in sys.path[:1]:
        sys.path.insert(0, str(SRC))


def public_modules(src: Path = SRC) -> list[str]:
    """Dotted names of the public modules and packages under ``src/strapdown``."""
    out = []
    for path in sorted((src / "strapdown").rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or "__pycache__" in path.parts:
            continue
        out.append(".".join(parts))
    return sorted(out)


def api_page(module: str) -> str:
    """The Markdown of a module's API page."""
    return f"::: {module}\n"


def _api_path(module: str) -> str:
    return f"reference/api/{module}.md"


def on_config(config):
    """Put the API pages into the navigation, under Reference."""
    modules = public_modules()
    groups: dict[str, list] = {}
    for module in modules:               # one section per subpackage, top-level modules first
        parts = module.split(".")
        is_package = (SRC / Path(*parts) / "__init__.py").is_file()
        group = "strapdown" if len(parts) == 1 or (len(parts) == 2 and not is_package) \
            else ".".join(parts[:2])
        groups.setdefault(group, []).append({module: _api_path(module)})
    api = [{group: pages} for group, pages in groups.items()]
    for entry in config["nav"] or []:
        if isinstance(entry, dict) and "Reference" in entry:
            entry["Reference"] = [e for e in entry["Reference"]
                                  if not (isinstance(e, dict) and "API" in e)]
            entry["Reference"].append({"API": ["reference/api/index.md", *api]})
    return config


def on_files(files: Files, config) -> Files:
    """Add the generated pages."""
    _use_checkout()
    from strapdown import config_reference

    modules = public_modules()
    pages = {
        "reference/configuration.md": config_reference.render_markdown(),
        "reference/cli.md": cli_reference.render_markdown(),
        "reference/api/index.md": _api_index(modules),
    }
    pages.update({_api_path(m): api_page(m) for m in modules})
    for path, text in pages.items():
        files.append(File.generated(config, path, content=text))
    return files


def _api_index(modules: list[str]) -> str:
    lines = ["# API reference", "",
             ("One page per public module, generated from the docstrings (numpydoc). "
              "Public data are pandas DataFrames with the column sets of the package "
              "docstring ([strapdown][]); the layers and what may import what are on the "
              "[architecture](../../architecture.md) page."), ""]
    lines += [f"- [`{m}`]({m}.md)" for m in modules]
    return "\n".join(lines) + "\n"
