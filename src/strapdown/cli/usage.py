"""One-line usage errors and quiet warnings for the command line (:class:`RootGroup`).

Click reports a bad option in a three-line block (``Usage: ...`` / ``Try ... --help`` /
blank / ``Error: ...``); here every usage error becomes one line
``error: option '--x': what was expected (see 'strapdown x --help')`` with exit status 2
(:func:`usage_error_line`). Python warnings raised while a command runs are recorded and
printed, once each, as ``warning: ...`` lines after the command -- none when it failed
on bad input, so that the ``error:`` line stands alone.
"""
from __future__ import annotations

import re
import sys
import warnings
from typing import Any

import typer
import typer.core

try:  # typer vendors click (typer._click) since 0.2x; its exceptions are the ones raised
    from typer._click import exceptions as _click_exc
except ImportError:  # pragma: no cover - typer built on the click package
    from click import exceptions as _click_exc
from rich.console import Console

from ..errors import plain_numbers

__all__ = ["RootGroup", "EXIT_BAD_INPUT", "usage_error_line", "err_console"]

#: The standard-error console of every ``error:`` and ``warning:`` line.
err_console = Console(stderr=True)


def _option_name(param: Any, fallback: str | None = None) -> str:
    """The long name of a click option (``--coning-samples``), else its first name."""
    opts = list(getattr(param, "opts", None) or []) if param is not None else []
    long_opts = [o for o in opts if o.startswith("--")]
    if long_opts:
        return long_opts[0]
    if opts:
        return opts[0]
    return fallback or "?"


_CLICK_VALUE = re.compile(r"^(?P<value>.+) is not a valid (?P<kind>integer|float|boolean)"
                          r"(?: range)?\.?$", re.DOTALL)
_CLICK_CHOICE = re.compile(r"^(?P<value>.+) is not (?:one of )?(?P<choices>'.*')\.?$", re.DOTALL)
_KIND_WORDS = {"integer": "an integer", "float": "a number", "boolean": "true or false"}


def _expected_text(message: str) -> str:
    """Click's ``'two' is not a valid integer.`` as ``expected an integer, got 'two'``."""
    text = " ".join(str(message).split()).rstrip(".")
    m = _CLICK_VALUE.match(text)
    if m:
        return f"expected {_KIND_WORDS[m.group('kind')]}, got {m.group('value')}"
    m = _CLICK_CHOICE.match(text)
    if m:
        return f"expected one of {m.group('choices')}, got {m.group('value')}"
    return text


_PYDANTIC_KINDS = {"int_parsing": "an integer", "int_from_float": "an integer",
                   "int_type": "an integer", "float_parsing": "a number",
                   "float_type": "a number", "bool_parsing": "true or false",
                   "bool_type": "true or false"}


def _bad_value_text(exc: _click_exc.BadParameter) -> str:
    """What was expected and what was given, from typer's pydantic coercion error (its
    ``__cause__``) or from click's message."""
    errors = getattr(exc.__cause__, "errors", None)
    if callable(errors):
        try:
            first = errors()[0]
        except (IndexError, TypeError, AttributeError):  # pragma: no cover - not pydantic
            first = None
        if first is not None and "input" in first:
            got = repr(first["input"]) if isinstance(first["input"], str) else first["input"]
            kind = _PYDANTIC_KINDS.get(first.get("type", ""))
            if kind is not None:
                return f"expected {kind}, got {got}"
            msg = re.sub(r"^Value error,\s*", "", str(first.get("msg", "")))
            return _expected_text(msg)
    return _expected_text(exc.message)


def _argument_name(param: Any) -> str:
    """``SCENARIO`` for a positional argument ``scenario``."""
    return str(getattr(param, "name", None) or "?").upper()


def _command_path(ctx: Any) -> str:
    """``strapdown navigate`` (whatever program name the test runner gave the root)."""
    if ctx is None:
        return "strapdown"
    parts = ctx.command_path.split(" ", 1)
    return "strapdown" + (f" {parts[1]}" if len(parts) > 1 else "")


def usage_error_line(exc: _click_exc.UsageError, command_path: str | None = None) -> str:
    """One line for a click usage error: what is wrong, where, and where to look.

    ``option '--coning-samples': expected an integer, got 'two' (see 'strapdown navigate
    --help')``; ``argument 'CONFIG': missing``; ``unknown command 'navgate'; did you mean
    'navigate'?``; ``unexpected extra argument 'x'``. The help hint names the command
    whose options were being parsed.
    """
    path = _command_path(exc.ctx) if exc.ctx is not None or command_path is None \
        else command_path
    hint = f" (see '{path} --help')"
    param = getattr(exc, "param", None)
    kind = getattr(param, "param_type_name", None)
    if isinstance(exc, _click_exc.NoSuchOption):
        did = ""
        if exc.possibilities:
            did = "; did you mean " + ", ".join(f"'{p}'" for p in exc.possibilities) + "?"
        return f"option '{exc.option_name}': no such option of '{path}'{did}{hint}"
    if isinstance(exc, _click_exc.BadOptionUsage):
        text = " ".join(exc.message.split()).rstrip(".")
        if text.endswith("requires an argument"):
            text = "expected a value after it"
        elif text.lower().startswith(("option ", "error: option ")):
            text = re.sub(r"^(?:error: )?option '[^']*'\s*", "", text, flags=re.IGNORECASE) or text
        return f"option '{exc.option_name}': {text}{hint}"
    if isinstance(exc, _click_exc.MissingParameter):
        if kind == "argument":
            return f"argument '{_argument_name(param)}': missing; expected a value{hint}"
        detail = f"; {_expected_text(exc.message)}" if exc.message else ""
        return f"option '{_option_name(param)}': required option missing{detail}{hint}"
    if isinstance(exc, _click_exc.BadParameter):
        text = _bad_value_text(exc)
        if kind == "argument":
            return f"argument '{_argument_name(param)}': {text}{hint}"
        if kind == "option":
            return f"option '{_option_name(param)}': {text}{hint}"
        hint_name = exc.param_hint if isinstance(exc.param_hint, str) else None
        where = f"{hint_name}: " if hint_name else ""
        return f"{where}{text}{hint}"
    text = " ".join(str(exc.message).split()).rstrip(".")
    m = re.match(r"^No such command '(?P<name>[^']*)'\.?(?:\s*Did you mean (?P<did>.+?)\??)?$",
                 text)
    if m:
        did = f"; did you mean {m.group('did')}?" if m.group("did") else ""
        return f"unknown command '{m.group('name')}' of '{path}'{did}{hint}"
    m = re.match(r"^Got unexpected extra argument(?:s|\(s\))? \((?P<args>.*)\)$", text)
    if m:
        return f"unexpected extra argument(s) '{m.group('args')}' for '{path}'{hint}"
    return f"{text[:1].lower()}{text[1:]}{hint}"


#: Exit code of a command that failed on bad input (``_fail``, a usage error).
EXIT_BAD_INPUT = 2


def _is_package_warning(w: warnings.WarningMessage) -> bool:
    """A warning meant for the user: a ``UserWarning`` (or a category of this package)
    issued by strapdown itself -- not numpy's ``RuntimeWarning`` of a division by zero, nor a
    third-party ``DeprecationWarning``."""
    category = w.category
    if category.__module__.split(".")[0] == "strapdown":
        return True
    if not issubclass(category, UserWarning):
        return False
    filename = str(w.filename).replace("\\", "/")
    return "/strapdown/" in filename


def _print_warnings(caught: list[warnings.WarningMessage]) -> None:
    """Each distinct package warning once, as one ``warning: ...`` line on stderr."""
    seen: set[str] = set()
    for w in caught:
        if not _is_package_warning(w):
            continue
        text = plain_numbers(" ".join(str(w.message).split()))
        if text in seen:
            continue
        seen.add(text)
        err_console.print(f"warning: {text}", markup=False, highlight=False, soft_wrap=True)


class RootGroup(typer.core.TyperGroup):
    """The root command group: one-line usage errors and quiet warnings for every command.

    Click's three-line usage block (``Usage: ...`` / ``Try ... --help`` / blank /
    ``Error: ...``) becomes one line ``error: option '--x': what was expected (see
    'strapdown x --help')`` with exit code 2. Python warnings raised while a command runs
    are recorded: none is printed when the command fails on bad input (exit 2), so the
    ``error:`` line stands alone; otherwise each distinct warning of the package is printed
    once as a ``warning:`` line after the command (numpy ``RuntimeWarning`` and third-party
    warnings are dropped; ``python -W ...`` / ``PYTHONWARNINGS`` leave Python's own display
    on). Applies to the console script and to ``typer.testing.CliRunner`` alike (both run
    this ``main``).
    """

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        if sys.warnoptions:   # the user asked for Python's own warning display
            code, rv = self._run(args, prog_name, complete_var, standalone_mode, extra)
        else:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    code, rv = self._run(args, prog_name, complete_var, standalone_mode,
                                         extra)
                except BaseException:
                    _print_warnings(caught)
                    raise
            if code != EXIT_BAD_INPUT:
                _print_warnings(caught)
        if standalone_mode:
            sys.exit(code)
        return rv

    def _guess_path(self, args) -> str:
        """``strapdown calibrate gyro`` from the arguments (for errors raised without a
        context, e.g. an option given without its value)."""
        args = sys.argv[1:] if args is None else list(args)
        words, group = ["strapdown"], self
        for arg in args:
            commands = getattr(group, "commands", None)
            if arg.startswith("-") or not commands or arg not in commands:
                break
            words.append(arg)
            group = commands[arg]
        return " ".join(words)

    def _run(self, args, prog_name, complete_var, standalone_mode, extra):
        """``(exit code, return value)`` of the command; usage errors printed on one line."""
        try:
            rv = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except _click_exc.NoArgsIsHelpError as exc:
            exc.show()
            return exc.exit_code, None
        except _click_exc.UsageError as exc:
            if not standalone_mode:
                raise
            line = usage_error_line(exc, self._guess_path(args))
            err_console.print(f"error: {line}", markup=False,
                              highlight=False, soft_wrap=True)
            return EXIT_BAD_INPUT, None
        except _click_exc.ClickException as exc:
            if not standalone_mode:
                raise
            err_console.print(f"error: {' '.join(exc.format_message().split())}",
                              markup=False, highlight=False, soft_wrap=True)
            return exc.exit_code, None
        except typer.Abort:
            if not standalone_mode:
                raise
            err_console.print("error: aborted", markup=False, highlight=False)
            return 1, None
        # typer's main, not standalone, returns the code of a typer.Exit and the command's
        # value otherwise (None for every command here)
        code = rv if isinstance(rv, int) and not isinstance(rv, bool) else 0
        return code, rv
