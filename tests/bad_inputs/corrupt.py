"""Text and byte corruptions of valid base files (pure functions ``text -> text``)."""
from __future__ import annotations

import numpy as np


def _lines(text: str) -> list[str]:
    return text.splitlines()


def _join(lines: list[str]) -> str:
    return "\n".join(lines) + "\n"


def header(text: str) -> list[str]:
    for line in _lines(text):
        if line and not line.startswith("#"):
            return line.split(",")
    return []


def _header_index(lines: list[str]) -> int:
    return next(i for i, line in enumerate(lines) if line and not line.startswith("#"))


def set_cell(text: str, line: int, column: str, value: str) -> str:
    """Replace the cell of ``column`` on 1-based ``line``."""
    lines = _lines(text)
    cols = lines[_header_index(lines)].split(",")
    fields = lines[line - 1].split(",")
    fields[cols.index(column)] = value
    lines[line - 1] = ",".join(fields)
    return _join(lines)


def get_cell(text: str, line: int, column: str) -> str:
    lines = _lines(text)
    cols = lines[_header_index(lines)].split(",")
    return lines[line - 1].split(",")[cols.index(column)]


def drop_field(text: str, line: int) -> str:
    lines = _lines(text)
    lines[line - 1] = ",".join(lines[line - 1].split(",")[:-1])
    return _join(lines)


def add_field(text: str, line: int, value: str = "1.5") -> str:
    lines = _lines(text)
    lines[line - 1] = lines[line - 1] + "," + value
    return _join(lines)


def drop_column(text: str, column: str) -> str:
    lines = _lines(text)
    h = _header_index(lines)
    j = lines[h].split(",").index(column)
    out = lines[:h]
    for line in lines[h:]:
        f = line.split(",")
        out.append(",".join(f[:j] + f[j + 1:]))
    return _join(out)


def rename(text: str, mapping: dict[str, str]) -> str:
    lines = _lines(text)
    h = _header_index(lines)
    lines[h] = ",".join(mapping.get(c, c) for c in lines[h].split(","))
    return _join(lines)


def scale_columns(text: str, columns, factor: float) -> str:
    lines = _lines(text)
    h = _header_index(lines)
    cols = lines[h].split(",")
    idx = [cols.index(c) for c in columns]
    for k in range(h + 1, len(lines)):
        f = lines[k].split(",")
        for j in idx:
            f[j] = repr(float(f[j]) * factor)
        lines[k] = ",".join(f)
    return _join(lines)


def map_column(text: str, column: str, fn) -> str:
    lines = _lines(text)
    h = _header_index(lines)
    j = lines[h].split(",").index(column)
    for k in range(h + 1, len(lines)):
        f = lines[k].split(",")
        f[j] = repr(fn(float(f[j])))
        lines[k] = ",".join(f)
    return _join(lines)


def delete_lines(text: str, first: int, last: int) -> str:
    lines = _lines(text)
    return _join(lines[:first - 1] + lines[last:])


def keep_lines(text: str, n: int) -> str:
    return _join(_lines(text)[:n])


def replace_line(text: str, line: int, new: str) -> str:
    lines = _lines(text)
    lines[line - 1] = new
    return _join(lines)


def latin1_cell(text: str, line: int, column: str) -> bytes:
    """The cell as ``<value>°`` encoded in Latin-1 (byte 0xB0: not UTF-8)."""
    t = set_cell(text, line, column, get_cell(text, line, column) + "\u00b0")
    return t.encode("latin-1")


def junk(n: int = 600, seed: int = 0) -> bytes:
    return np.random.default_rng(seed).integers(0, 256, n, dtype=np.uint8).tobytes()
