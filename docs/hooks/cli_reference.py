"""The command-line reference, rendered from the typer app of :mod:`strapdown.cli`.

``typer.main.get_command(strapdown.cli.app)`` gives the click command tree; every
command and group is walked, and each gets its usage line, its help text and a
table of its arguments and options (type, default, help). Called by the mkdocs hook
``generated.py``; ``tests/docs/test_cli_reference.py`` checks that every command and
option of the app is on the page.
"""
from __future__ import annotations

import html
import re
from collections.abc import Iterator
from typing import Any


def command_tree() -> Any:
    """The root command of the ``strapdown`` app (typer's click-style command tree)."""
    import typer

    from strapdown.cli import app

    return typer.main.get_command(app)


def is_group(cmd: Any) -> bool:
    """True for a command group (``study``, ``calibrate``, the root)."""
    return hasattr(cmd, "list_commands")


def subcommands(cmd: Any, ctx: Any) -> list[tuple[str, Any]]:
    """The visible subcommands of a group, in the order ``--help`` lists them."""
    out = []
    for name in cmd.list_commands(ctx):
        sub = cmd.get_command(ctx, name)
        if sub is not None and not getattr(sub, "hidden", False):
            out.append((name, sub))
    return out


def walk(cmd: Any, ctx: Any) -> Iterator[tuple[Any, Any]]:
    """``(command, context)`` of ``cmd`` and of every subcommand, depth first."""
    yield cmd, ctx
    if is_group(cmd):
        for name, sub in subcommands(cmd, ctx):
            yield from walk(sub, sub.context_class(sub, info_name=name, parent=ctx))


def is_argument(param: Any) -> bool:
    """True for a positional argument (no ``--option`` names)."""
    return not getattr(param, "opts", None) or not param.opts[0].startswith("-")


def param_names(param: Any) -> list[str]:
    """``["--out", "-o"]`` of an option, ``["SCENARIO"]`` of an argument."""
    if is_argument(param):
        return [param.name.upper()]
    return [*param.opts, *getattr(param, "secondary_opts", [])]


_DEFAULT = re.compile(r"\s*\[default: (.*)\]\s*$")
_REQUIRED = re.compile(r"\s*\[required\]\s*$")


def _help_parts(param: Any, ctx: Any) -> tuple[str, str, bool]:
    """``(help, default, required)`` as ``--help`` shows them."""
    record = param.get_help_record(ctx)
    text = record[1] if record else (getattr(param, "help", None) or "")
    required = bool(_REQUIRED.search(text)) or bool(getattr(param, "required", False))
    text = _REQUIRED.sub("", text)
    match = _DEFAULT.search(text)
    default = match.group(1) if match else ""
    return _DEFAULT.sub("", text), default, required


def _type_text(param: Any, ctx: Any) -> str:
    if getattr(param, "is_flag", False):
        return "flag"
    try:
        text = str(param.display_type(ctx)).strip("<>")
    except Exception:  # noqa: BLE001 - no displayable type
        text = ""
    text = text.replace("|", " \\| ")
    if getattr(param, "multiple", False):
        text += " (repeatable)"
    return f"`{text}`" if text else ""


def _cell(text: str | None) -> str:
    return html.escape(" ".join((text or "").split()), quote=False).replace("|", "\\|")


def render_command(cmd: Any, ctx: Any) -> list[str]:
    """The Markdown section of one command."""
    path = ctx.command_path
    depth = path.count(" ")
    anchor = "cli-" + "-".join(path.split()[1:]) if depth else "cli"
    lines = [f"{'#' * min(1 + max(depth, 1), 4)} `{path}` {{ #{anchor} }}", ""]
    usage = cmd.get_usage(ctx).replace("Usage: ", "", 1)
    lines += ["```text", usage, "```", ""]
    help_text = (cmd.help or "").replace("\b\n", "").replace("\b", "").strip()
    if help_text:
        lines += ["```text", help_text, "```", ""]
    if is_group(cmd):
        lines += ["Commands: " + ", ".join(f"`{path} {n}`" for n, _ in subcommands(cmd, ctx)),
                  ""]
    params = [p for p in cmd.get_params(ctx) if not getattr(p, "hidden", False)]
    if params:
        lines += ["| argument / option | type | default | help |", "|---|---|---|---|"]
        for p in params:
            text, default, required = _help_parts(p, ctx)
            names = ", ".join(f"`{n}`" for n in param_names(p))
            default = "**required**" if required else (f"`{_cell(default)}`" if default else "")
            lines.append(f"| {names} | {_type_text(p, ctx)} | {default} | {_cell(text)} |")
        lines.append("")
    return lines


def render_markdown() -> str:
    """The CLI reference page (Markdown)."""
    root = command_tree()
    ctx = root.context_class(root, info_name="strapdown")
    lines = ["# Command-line reference", "",
             ("Generated at build time from the typer app (`strapdown.cli.app`): every "
              "command, its usage, help and options with their types and defaults. The "
              "same text is printed by `strapdown COMMAND --help`. Every command writes "
              "one JSON object with `--json`; bad input exits with status 2 and one line "
              "`error: ...`."), ""]
    for cmd, sub_ctx in walk(root, ctx):
        lines += render_command(cmd, sub_ctx)
    return "\n".join(lines)
