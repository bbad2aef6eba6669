"""The generated CLI reference lists every command and every option of the app.

The commands and options are collected here from the app itself (each command's
``--help`` records), independently of the renderer in ``docs/hooks/cli_reference.py``.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

HOOKS = Path(__file__).resolve().parents[2] / "docs" / "hooks"


@pytest.fixture(scope="module")
def page() -> str:
    sys.path.insert(0, str(HOOKS))
    try:
        import cli_reference
    finally:
        sys.path.remove(str(HOOKS))
    return cli_reference.render_markdown()


def _commands():
    """``(command path, [option names])`` of every command, from the app."""
    import typer

    from strapdown.cli import app

    root = typer.main.get_command(app)
    out = []

    def visit(cmd, ctx):
        names = []
        for p in cmd.get_params(ctx):
            record = p.get_help_record(ctx)
            if record is None:
                continue
            names += [w for w in re.split(r"[,\s/]+", record[0]) if w.startswith("-")]
        out.append((ctx.command_path, names))
        if hasattr(cmd, "list_commands"):
            for name in cmd.list_commands(ctx):
                sub = cmd.get_command(ctx, name)
                if sub is not None and not getattr(sub, "hidden", False):
                    visit(sub, sub.context_class(sub, info_name=name, parent=ctx))

    visit(root, root.context_class(root, info_name="strapdown"))
    return out


def _sections(page: str) -> dict[str, str]:
    parts = re.split(r"^#{2,4} `(strapdown[^`]*)`.*$", page, flags=re.MULTILINE)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def test_every_command_and_option_is_on_the_page(page):
    sections = _sections(page)
    commands = _commands()
    assert len(commands) >= 25
    missing = [path for path, _ in commands if path not in sections]
    assert not missing, f"commands missing from the CLI reference: {missing}"
    absent = [f"{path} {name}" for path, names in commands for name in names
              if f"`{name}`" not in sections[path]]
    assert not absent, f"options missing from the CLI reference: {absent}"
    nav = sections["strapdown navigate"]
    assert "--filter" in nav and "kf" in nav          # the choices and the effective default
