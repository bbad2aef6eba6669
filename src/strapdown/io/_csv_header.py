"""The header row of a generic CSV file, and the text helpers of every CSV message.

:func:`parse_header` splits a header line into column names (and applies the
``--columns our=file`` renames); :func:`suggest_name` finds the column a user probably
meant (case, aliases such as ``time`` for ``t``, close spellings) for messages such as
``missing column 't' ('time' found: did you mean 't'?)``; ``_fmt``, ``_shorten`` and
``_listing`` write numbers, cells and lists of columns into the messages. Used by the
strict reader (:class:`strapdown.io._csv_table.CsvTable`), the readers of the formats
and the streaming IMU reader (:mod:`strapdown.io.imu_stream`).
"""
from __future__ import annotations

import csv
import difflib
from collections.abc import Iterable, Mapping, Sequence

from strapdown.errors import InputError

__all__ = ["parse_header", "suggest_name"]

_ALIASES = {"t": ("time", "time_s", "times", "timestamp", "sec", "secs", "seconds", "t_s",
                  "imu_time", "gps_time")}


def _fmt(value: float) -> str:
    """Shortest text that reads back as the same float."""
    return repr(float(value))


def suggest_name(expected: str, found: Iterable[str]) -> str | None:
    """The found column name closest to ``expected`` (case, aliases, difflib), or None."""
    found = [f for f in found if f]
    low = {f.lower(): f for f in found}
    if expected.lower() in low:
        return low[expected.lower()]
    for alias in _ALIASES.get(expected, ()):
        if alias in low:
            return low[alias]
    close = difflib.get_close_matches(expected.lower(), list(low), n=1, cutoff=0.6)
    return low[close[0]] if close else None


def parse_header(header: str, quoted: bool, name: str, row: int,
                 rename: Mapping[str, str] | None = None, hint: str = "") -> list[str]:
    """Column names of the header line ``header`` (line ``row`` of file ``name``).

    Split on commas (by :mod:`csv` when the file has quotes), stripped of blanks and
    quotes, then renamed (``rename``: the ``--columns our=file`` pairs, each of which must
    name a column). A header whose every field is a number is a missing header (``hint``:
    an example of the expected names, e.g. ``" such as 't,gyro_x,...'"``).

    Raises
    ------
    InputError
        A missing header row, or a ``--columns`` name not in the header.
    """
    names = next(csv.reader([header])) if quoted else header.split(",")
    names = [n.strip().strip('"').strip() for n in names]
    if all(_is_number(n) for n in names if n):
        raise InputError(f"missing header row: the first non-comment line looks like data "
                         f"('{_shorten(header)}'); expected column names{hint} (or declare "
                         "the fields of a file without header with --columns a,b,c)",
                         file=name, row=row)
    if rename:
        for old in rename:
            if old not in names:
                guess = suggest_name(old, names)
                did = f" (did you mean '{guess}'?)" if guess else ""
                raise InputError(f"--columns names '{old}', which is not in the header{did}; "
                                 f"found columns: {_listing(names)}", file=name, row=row,
                                 column=old)
        names = [rename.get(n, n) for n in names]
    return names


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _shorten(text: str, n: int = 60) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


def _listing(names: Sequence[str], n: int = 30) -> str:
    shown = ", ".join(x if x else "''" for x in names[:n])
    return shown + (f", ... ({len(names)} in all)" if len(names) > n else "")
