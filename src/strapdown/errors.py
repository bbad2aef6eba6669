"""Errors raised on bad input.

Every error about user input names where the problem is (file, row, column or
configuration key) and what was expected, and prints as a single line so that
the command line can show it as is.
"""
from __future__ import annotations

import re

__all__ = ["InputError", "OptionError", "AlgorithmError", "plain_numbers"]

_NUMPY_SCALAR = re.compile(r"\bnp\.(?:float(?:16|32|64|128)?|longdouble|u?int(?:8|16|32|64)?|"
                           r"intp|uintp|complex(?:64|128|256)?|bool_?|str_)\(([^()]*)\)")
_NUMPY_BOOL = re.compile(r"\bnp\.(True|False)_\b")


def plain_numbers(text: str) -> str:
    """``text`` with numpy scalar reprs as plain values: ``np.float64(0.0)`` -> ``0.0``,
    ``np.int64(3)`` -> ``3``, ``np.True_`` -> ``True`` (numpy >= 2 shows its scalars so
    in an f-string's ``{x!r}`` or inside a list or tuple).

    Examples
    --------
    >>> plain_numbers("got (np.float64(0.0), np.int64(3)) and np.True_")
    'got (0.0, 3) and True'
    """
    return _NUMPY_BOOL.sub(r"\1", _NUMPY_SCALAR.sub(r"\1", text))


class InputError(ValueError):
    """Bad user input: a file, a row, a column or a configuration key.

    Parameters
    ----------
    message
        What is wrong and what was expected.
    file
        File name, if the input came from a file.
    row
        1-based line number in the file (header is line 1), if known.
    column
        Column name or configuration key, if known.
    """

    def __init__(self, message: str, file: str | None = None, row: int | None = None,
                 column: str | None = None) -> None:
        self.message = message
        self.file = None if file is None else str(file)
        self.row = row
        self.column = column
        super().__init__(str(self))

    #: How the ``column`` field is named in the message (``key`` for configuration files).
    _column_label = "column"

    def __str__(self) -> str:
        where = []
        if self.file is not None:
            where.append(self.file)
        if self.row is not None:
            where.append(f"line {self.row}")
        if self.column is not None:
            where.append(f"{self._column_label} '{self.column}'")
        text = plain_numbers(" ".join(str(self.message).splitlines()))
        return f"{', '.join(where)}: {text}" if where else text


class OptionError(InputError):
    """A bad command-line option value: ``option '--gyro-unit': message``."""

    def __init__(self, message: str, option: str) -> None:
        super().__init__(message, column=option)

    _column_label = "option"


class AlgorithmError(RuntimeError):
    """A navigation algorithm cannot continue (e.g. Euler angles at +-90 deg pitch)."""
