"""Configuration files: reading TOML and text files, and finding the line of a key.

:func:`read_toml` and :func:`read_text` read a file (UTF-8, a byte-order mark
dropped) and :func:`load_config` validates it against a schema
(:func:`strapdown.config.validate`); :func:`key_lines` maps dotted keys to their lines
in a TOML text and :func:`locate` adds the line to a
:class:`~strapdown.config.errors.ConfigError` raised later. Every failure (not found,
a folder, unreadable, not UTF-8, TOML syntax with its line) is a ConfigError naming the
file. :func:`toml_value` and :func:`toml_key` write values and keys back as TOML.
"""
from __future__ import annotations

import math
import numbers
import os
import re
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from strapdown.config.errors import ConfigError
from strapdown.config.schema import _join, validate

__all__ = ["key_lines", "decode_text", "read_text", "read_toml", "locate", "load_config",
           "toml_value", "toml_key"]

_TOML_POS = re.compile(r"\s*\(at line (\d+), column (\d+)\)\s*$")
_KEY_PART = r'(?:[A-Za-z0-9_-]+|"(?:[^"\\]|\\.)*"|\'[^\']*\')'
_KEY_RE = re.compile(rf"^\s*({_KEY_PART}(?:\s*\.\s*{_KEY_PART})*)\s*=")
_TABLE_RE = re.compile(rf"^\s*(\[\[?)\s*({_KEY_PART}(?:\s*\.\s*{_KEY_PART})*)\s*\]\]?")


def _split_key(text: str) -> list[str]:
    parts = re.findall(_KEY_PART, text)
    return [p[1:-1] if p[:1] in "\"'" else p for p in parts]


def key_lines(text: str) -> dict[str, int]:
    """Best-effort map from dotted key path (``a.b[1].c``) to its first line in a TOML text."""
    lines: dict[str, int] = {}
    aot: dict[str, int] = {}
    table = ""

    def resolve(parts: list[str], new_aot: bool = False) -> str:
        path, plain = "", ""
        for i, part in enumerate(parts):
            path, plain = _join(path, part), _join(plain, part)
            last = i == len(parts) - 1
            if new_aot and last:
                aot[plain] = aot.get(plain, -1) + 1
            if plain in aot:
                path += f"[{aot[plain]}]"
        return path

    in_multi = False
    for no, raw in enumerate(text.splitlines(), start=1):
        quotes = raw.count('"""') + raw.count("'''")
        if in_multi:
            in_multi = quotes % 2 == 0
            continue
        if quotes % 2 == 1:
            in_multi = True
        m = _TABLE_RE.match(raw)
        if m:
            table = resolve(_split_key(m.group(2)), new_aot=m.group(1) == "[[")
            lines.setdefault(table, no)
            continue
        m = _KEY_RE.match(raw)
        if m:
            path = table
            for part in _split_key(m.group(1)):
                path = _join(path, part)
                lines.setdefault(path, no)
    return lines


def _line_of(key: str | None, lines: Mapping[str, int]) -> int | None:
    """Line of ``key`` or of its closest enclosing table/key found in ``lines``."""
    while key:
        if key in lines:
            return lines[key]
        if key.endswith("]"):
            key = re.sub(r"\[\d+\]$", "", key)
        elif "." in key:
            key = key.rsplit(".", 1)[0]
        else:
            key = ""
    return None


def decode_text(raw: bytes, name: str, expected: str = "a TOML file") -> str:
    """``raw`` decoded as UTF-8 (a leading byte-order mark dropped).

    Raises
    ------
    ConfigError
        ``FILE: not a UTF-8 text file (byte 0x89 at offset 0); expected a TOML
        file`` for a binary or Latin-1 file.
    """
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        byte = raw[exc.start] if exc.start < len(raw) else 0
        raise ConfigError(f"not a UTF-8 text file (byte 0x{byte:02x} at offset {exc.start}); "
                          f"expected {expected}", file=name) from None


def read_text(path: str | os.PathLike, expected: str = "a TOML file") -> str:
    """The UTF-8 text of a file; missing, unreadable or non-UTF-8 files are a
    :class:`ConfigError` naming the file and what was expected (e.g. ``"a JSON
    file"``)."""
    name = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"file not found; expected {expected}", file=name) from None
    except IsADirectoryError:
        raise ConfigError(f"is a folder; expected {expected}", file=name) from None
    except OSError as exc:
        raise ConfigError(f"cannot read the file ({exc.strerror or exc}); expected {expected}",
                          file=name) from None
    return decode_text(raw, name, expected)


def _parse_toml(text: str, name: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _TOML_POS.search(msg)
        row = None
        if m:
            row = int(m.group(1))
            msg = f"{msg[: m.start()]} (at character {m.group(2)})"
        raise ConfigError(f"invalid TOML: {msg}", file=name, row=row) from None
    except RecursionError:
        raise ConfigError("invalid TOML: arrays or inline tables nested too deeply",
                          file=name) from None


def read_toml(path: str | os.PathLike) -> tuple[dict[str, Any], str]:
    """``(document, text)`` of a TOML file, without a schema.

    Every failure is a :class:`ConfigError` naming the file: not found, not
    readable, not UTF-8 (``not a UTF-8 text file (byte 0x89 at offset 0);
    expected a TOML file``), TOML syntax (with its line). The text serves
    :func:`locate` to find the line of a key rejected later.
    """
    text = read_text(path, "a TOML file")
    return _parse_toml(text, os.fspath(path)), text


def locate(exc: ConfigError, text: str | None = None) -> ConfigError:
    """``exc`` with the line of its key in the TOML ``text`` (read from ``exc.file`` when
    not given; best effort) -- ``exc`` itself when the line is known or cannot be found."""
    if exc.row is not None or not exc.key:
        return exc
    if text is None:
        try:
            text = Path(exc.file).read_bytes().decode("utf-8-sig") if exc.file else None
        except (OSError, UnicodeDecodeError, ValueError):
            text = None
    row = _line_of(exc.key, key_lines(text)) if text else None
    if row is None:
        return exc
    return ConfigError(exc.message, file=exc.file, row=row, key=exc.key)


def load_config(path: str | os.PathLike, schema: Mapping[str, Any]) -> dict[str, Any]:
    """Load a TOML file and validate it against ``schema``.

    Parameters
    ----------
    path
        TOML file.
    schema
        See :func:`validate`.

    Returns
    -------
    dict
        The validated configuration (defaults filled, quantities in SI).

    Raises
    ------
    ConfigError
        File missing or unreadable, TOML syntax error (with its line), or any
        validation error; messages name the file, the line of the key where
        it can be found, and the dotted key.
    """
    name = os.fspath(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise ConfigError("configuration file not found", file=name) from None
    except IsADirectoryError:
        raise ConfigError("is a folder; expected a TOML configuration file",
                          file=name) from None
    except OSError as exc:
        raise ConfigError(f"cannot read configuration file: {exc.strerror or exc}",
                          file=name) from None
    text = decode_text(raw, name, "a TOML file")
    data = _parse_toml(text, name)
    try:
        return validate(data, schema, name)
    except ConfigError as exc:
        located = locate(exc, text)
        if located is exc:
            raise
        raise located from None


def toml_value(value: Any, *, finite: bool = False) -> str:
    """``value`` written as a TOML value: strings quoted, booleans, numbers (numpy scalars
    too; ``repr`` of a float, so it reads back exactly), lists as arrays, mappings as
    inline tables; anything else as its string. ``finite``: a NaN or an infinity is a
    ``ValueError`` instead of the TOML ``nan``/``inf``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, numbers.Integral):
        return repr(int(value))
    if isinstance(value, numbers.Real):
        x = float(value)
        if math.isfinite(x):
            return repr(x)
        if finite:
            raise ValueError(f"values must be finite, got {x!r}")
        return "nan" if x != x else ("inf" if x > 0 else "-inf")
    if isinstance(value, Mapping):
        return "{" + ", ".join(f"{toml_key(k)} = {toml_value(v, finite=finite)}"
                               for k, v in value.items()) + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v, finite=finite) for v in value) + "]"
    return toml_value(str(value))


def toml_key(key: str) -> str:
    """``key`` as a TOML key: bare when it can be, quoted otherwise."""
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else toml_value(key)
