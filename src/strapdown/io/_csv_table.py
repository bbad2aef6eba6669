"""The strict numeric reader of generic CSV files: :class:`CsvTable`.

A header-row CSV with ``#`` comment lines anywhere, every cell validated: every
error about the file content is an :class:`~strapdown.errors.InputError` naming the
file, the 1-based line number *in the file* (header and comment lines counted) and
the column (the cell checks: ``_cell_problem``). Parquet files are read as the same
table (pyarrow); other binary files are refused with their format named.

Speed: a simple file (one row per line, numbers in the first column) is parsed in
one pass of the pandas C parser over the bytes after the header, without copying
them and without indexing the lines; any other file, and any file with a bad cell,
is indexed line by line, which gives the messages. The header itself is parsed by
:mod:`strapdown.io._csv_header`; the one-call readers built on the table are in
:mod:`strapdown.io._csv`.
"""
from __future__ import annotations

import csv
import io
import math
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from strapdown.errors import InputError
from strapdown.io._csv_header import _listing, _shorten, parse_header, suggest_name
from strapdown.io.files import read_bytes

__all__ = ["CsvTable"]

_BOM = b"\xef\xbb\xbf"
_SPECIAL_FIRST = np.array([ord("#"), ord(" "), ord("\t"), ord("\r"), ord("\n"), ord("\f"),
                           ord("\v")], dtype=np.uint8)
_SPECIAL_SET = frozenset(_SPECIAL_FIRST.tolist())
_NA_TOKENS = {"nan", "-nan", "+nan", "na", "n/a", "#n/a", "null", "none", "<na>", "-1.#ind",
              "1.#ind", "-1.#qnan", "1.#qnan", "#na", "-na", "n/a n/a", "#n/a n/a", "nat"}
_CHUNK_LINES = 262_144


class CsvTable:
    """A scanned CSV file: header, positions of the data lines, column access.

    Created by :meth:`open`; reading is split in steps so that each caller can
    check the header before the data. Data rows are indexed ``0 .. n_rows-1``;
    :meth:`line` gives the 1-based line number in the file of a data row.

    :meth:`open` locates only the header. The data are first parsed in one pass of
    the pandas C parser over the bytes after the header (no copy); that parse is
    accepted when it proves the layout simple -- one row per line, the first column
    a number on every row (so no comment or blank line among the data), the last
    column present on every row and no row longer than the header (so every row has
    the header's number of fields). Any other file, and any file with a bad cell, is
    indexed line by line (the positions of every line, comment and blank lines
    skipped) and read again, which gives the messages naming the line and column.

    Attributes
    ----------
    path : str
        The file name as given (used in error messages).
    names : list of str
        Column names from the header, stripped of spaces and quotes.
    header_line : int
        1-based line number of the header.
    lines : numpy.ndarray of int64
        1-based line number of each data row.
    """

    def __init__(self, path: str, buf: bytes, header_index: int, names: list[str],
                 quoted: bool, data_start: int, first_data: int,
                 comments: list[str]) -> None:
        self.path = path
        self._buf = buf
        self.header_line = int(header_index) + 1
        self.names = names
        self._quoted = quoted
        self._data_start = data_start        # byte offset of the line after the header
        self._first_data = first_data        # its 0-based line index
        self._comments = comments            # '#' lines before the header (stripped)
        self._scanned: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._fast: bool | None = None       # the one-pass parse: not tried / ok / not
        self._frame: pd.DataFrame | None = None
        self._fast_rows = 0
        self._fields_checked = False

    # ------------------------------------------------------------------ scanning
    @classmethod
    def open(cls, path: str | os.PathLike, example_header: str = "", *,
             names: Sequence[str] | None = None,
             rename: dict[str, str] | None = None) -> CsvTable:
        """Read a file, locate its header and data lines.

        Comment lines (first non-blank character ``#``) and blank lines are
        skipped wherever they are; the first other line is the header.

        An Apache Parquet file is read too (pyarrow): its columns (and a named
        index) become the table, rendered as shortest-round-trip text, so every
        check and message is the one of a CSV file; "line N" is then data row
        N - 1 (the header counts as line 1). Any other binary file is refused
        with its format named (:mod:`strapdown.io.detect`), never printed.

        Parameters
        ----------
        path
            The file.
        example_header
            A header shown in the message when the header is missing.
        names
            Column names of a file *without* a header row: every non-comment
            line is data (``--columns a,b,c`` of the command line).
        rename
            ``{name in the file: our name}`` applied to the header
            (``--columns t=time,...``); a name not in the header is an error.

        Raises
        ------
        InputError
            File missing or unreadable; a binary file; no header (empty file,
            or the first line looks like numbers) unless ``names`` is given;
            duplicated or empty column names are allowed here and rejected
            only when a needed column is duplicated.
        """
        name = os.fspath(path)
        buf = read_bytes(path, "CSV file")
        from strapdown.io.detect import BINARY_FORMATS, describe_binary, sniff_bytes
        fmt = sniff_bytes(buf[:65536], Path(name).name)
        if fmt == "parquet":
            buf = _parquet_as_csv(name, buf)
        elif fmt in BINARY_FORMATS:
            raise InputError(f"{describe_binary(fmt)}, not CSV text; expected a CSV file "
                             "here", file=name)
        # the first line that is neither blank nor a comment (the rest waits: _scan)
        pos = len(_BOM) if buf.startswith(_BOM) else 0
        size = len(buf)
        index = 0
        comments: list[str] = []
        found = None
        while pos < size:
            end = buf.find(b"\n", pos)
            if end < 0:
                end = size
            if pos == end or buf[pos] in _SPECIAL_SET:
                text = buf[pos:end].strip()
                if not text or text.startswith(b"#"):
                    if text:
                        comments.append(buf[pos:end].decode("utf-8", "replace").strip())
                    pos, index = end + 1, index + 1
                    continue
            found = (pos, end)
            break
        hint = f" such as '{example_header}'" if example_header else ""
        if found is None:
            raise InputError(f"empty file: no header row; expected a header row{hint} "
                             "followed by data rows", file=name)
        quoted = b'"' in buf
        if names is not None:
            return cls(name, buf, -1, [str(n) for n in names], quoted, found[0], index,
                       comments)
        header_index = index
        header = buf[found[0]:found[1]].decode("utf-8", errors="replace").strip()
        header_names = parse_header(header, quoted, name, header_index + 1, rename, hint)
        return cls(name, buf, header_index, header_names, quoted, min(found[1] + 1, size),
                   header_index + 1, comments)

    def _scan(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(starts, ends, data_index)``: byte range of every line of the file and the
        line index of every data row (comment and blank lines skipped)."""
        if self._scanned is not None:
            return self._scanned
        buf = self._buf
        off0 = len(_BOM) if buf.startswith(_BOM) else 0
        arr = np.frombuffer(buf, dtype=np.uint8)
        nl = np.flatnonzero(arr == 10)
        starts = np.empty(nl.size + 1, dtype=np.int64)
        starts[0] = off0
        starts[1:] = nl + 1
        ends = np.empty_like(starts)
        ends[:-1] = nl
        ends[-1] = arr.size
        if starts[-1] >= arr.size:          # file ends with a newline (or is empty)
            starts, ends = starts[:-1], ends[:-1]
        nonempty = starts < ends
        first = np.full(starts.size, 10, dtype=np.uint8)
        first[nonempty] = arr[starts[nonempty]]
        keep = np.ones(starts.size, dtype=bool)
        for i in np.flatnonzero(np.isin(first, _SPECIAL_FIRST)):
            text = buf[starts[i]:ends[i]].strip()
            if not text or text.startswith(b"#"):
                keep[i] = False
        kept = np.flatnonzero(keep)
        data_index = kept if self.header_line == 0 else kept[1:]
        self._scanned = (starts, ends, data_index)
        return self._scanned

    @property
    def _starts(self) -> np.ndarray:
        return self._scan()[0]

    @property
    def _ends(self) -> np.ndarray:
        return self._scan()[1]

    @property
    def _data_index(self) -> np.ndarray:
        if self._fast_ok():
            return np.arange(self._first_data, self._first_data + self._fast_rows,
                             dtype=np.int64)
        return self._scan()[2]

    @property
    def lines(self) -> np.ndarray:
        """1-based line number in the file of each data row."""
        return self._data_index + 1

    def _fast_ok(self) -> bool:
        """Parse the data in one pass and check that the layout is simple (class
        notes); the result is kept for :meth:`read`."""
        if self._fast is None:
            self._fast = self._try_fast()
        return self._fast

    def _try_fast(self) -> bool:
        if self._quoted:
            return False
        buf, start = self._buf, self._data_start
        n_lines = _count_newlines(buf, start) + (1 if len(buf) > start and
                                                 not buf.endswith(b"\n") else 0)
        if n_lines == 0:
            self._fast_rows = 0
            return True
        fh = io.BytesIO(buf)                # shares the bytes: no copy
        fh.seek(start)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", pd.errors.DtypeWarning)
                # low_memory: tokenised in chunks (a fraction of the memory)
                frame = pd.read_csv(fh, header=None, names=list(range(len(self.names))),
                                    index_col=False, skip_blank_lines=False, engine="c",
                                    low_memory=True)
        except Exception:                   # anything odd: the line-by-line reading
            return False
        if any(issubclass(w.category, pd.errors.DtypeWarning) for w in caught):
            return False                    # types differ between chunks: read whole
        if len(frame) != n_lines or frame.shape[1] != len(self.names):
            return False
        first, last = frame.iloc[:, 0], frame.iloc[:, -1]
        if first.dtype.kind not in "fiu" or first.dtype.kind == "f" and \
                bool(np.isnan(first.to_numpy()).any()):
            return False                    # a comment or blank line, or a bad t
        if bool(last.isna().any()):
            return False                    # a short row (or an empty last cell)
        self._frame = frame
        self._fast_rows = len(frame)
        self._fields_checked = True         # n_lines rows of exactly len(names) fields
        return True

    # ------------------------------------------------------------------ access
    @property
    def n_rows(self) -> int:
        """Number of data rows."""
        if self._fast_ok():
            return self._fast_rows
        return int(self._scan()[2].size)

    def line(self, row: int) -> int:
        """1-based line number in the file of data row ``row``."""
        if self._fast_ok():
            if not -self._fast_rows <= row < self._fast_rows:
                raise IndexError(f"row {row} out of range")
            return self._first_data + (row % self._fast_rows) + 1
        return int(self._scan()[2][row]) + 1

    def text(self, row: int) -> str:
        """Raw text of data row ``row`` (without the line ending)."""
        i = self._data_index[row]
        return self._buf[self._starts[i]:self._ends[i]].decode("utf-8", errors="replace")\
            .rstrip("\r")

    def fields(self, row: int) -> list[str]:
        """The fields of data row ``row`` as text."""
        text = self.text(row)
        if self._quoted:
            return next(csv.reader([text]), [])
        return text.split(",")

    def cell(self, row: int, column: str) -> str:
        """Raw text of one cell (stripped), '' if the row is short."""
        fields = self.fields(row)
        pos = self.names.index(column)
        return fields[pos].strip() if pos < len(fields) else ""

    def error(self, message: str, row: int | None = None, column: str | None = None,
              *, line: int | None = None) -> InputError:
        """An :class:`InputError` for this file at data row ``row`` (or ``line``)."""
        if row is not None:
            line = self.line(row)
        return InputError(message, file=self.path, row=line or None, column=column)

    @property
    def _header_where(self) -> str:
        return (f"the header (line {self.header_line})" if self.header_line
                else "the fields declared by --columns")

    def leading_comments(self) -> list[str]:
        """The ``#`` comment lines before the header (or the first data line)."""
        return list(self._comments)

    def lines_span(self) -> str:
        """'lines a-b' covering the data rows, for whole-file messages."""
        if self.n_rows == 0:
            return f"no data after line {self.header_line}"
        return f"lines {self.line(0)}-{self.line(self.n_rows - 1)}"

    # ------------------------------------------------------------------ checks
    def require(self, columns: Sequence[str], what: str = "") -> None:
        """Raise unless every name in ``columns`` is in the header exactly once.

        The message names the first missing column, suggests the found column
        that was probably meant (difflib) and lists the columns found.
        """
        present = set(self.names)
        for col in columns:
            if col in present:
                count = self.names.count(col)
                if count > 1:
                    pos = [i + 1 for i, n in enumerate(self.names) if n == col]
                    raise self.error(f"column '{col}' appears {count} times in the header "
                                     f"(fields {', '.join(map(str, pos))}); it must appear once",
                                     line=self.header_line, column=col)
                continue
            unused = [n for n in self.names if n not in columns]
            guess = suggest_name(col, unused)
            hint = f" ('{guess}' found: did you mean '{col}'?)" if guess else ""
            need = f"; expected {what}" if what else ""
            raise self.error(f"missing column '{col}'{hint}{need}; found columns: "
                             f"{_listing(self.names)}", line=self.header_line, column=col)

    def check_fields(self) -> None:
        """Raise at the first data line whose number of fields differs from the header.

        One trailing empty field (a line ending in ``,``) is tolerated.
        """
        if self._fields_checked:
            return
        expected = len(self.names)
        counts = self._field_counts()
        bad = counts != expected
        if bad.any():
            # tolerate a single trailing comma
            cand = np.flatnonzero(counts == expected + 1)
            if cand.size:
                bad[cand[self._ends_with_comma(cand)]] = False
        if bad.any():
            r = int(np.flatnonzero(bad)[0])
            n = int(counts[r])
            if n < expected:
                col = self.names[n]
                raise self.error(
                    f"wrong number of fields: found {n}, expected {expected} as in "
                    f"{self._header_where}; the row ends before column '{col}'",
                    row=r, column=col)
            raise self.error(
                f"wrong number of fields: found {n}, expected {expected} as in "
                f"{self._header_where}; extra field {expected + 1} after the last column "
                f"'{self.names[-1]}'", row=r)
        self._fields_checked = True

    def _ends_with_comma(self, rows: np.ndarray) -> np.ndarray:
        arr = np.frombuffer(self._buf, dtype=np.uint8)
        idx = self._data_index[rows]
        out = np.zeros(rows.size, dtype=bool)
        end = self._ends[idx] - 1
        # skip a trailing '\r' and spaces
        for _ in range(4):
            back = (end >= self._starts[idx]) & np.isin(arr[np.maximum(end, 0)],
                                                        [13, 32, 9])
            end = np.where(back, end - 1, end)
        valid = end >= self._starts[idx]
        out[valid] = arr[end[valid]] == ord(",")
        return out

    def _field_counts(self) -> np.ndarray:
        """Number of fields of every data row (vectorized comma count, in chunks)."""
        n = self.n_rows
        counts = np.empty(n, dtype=np.int64)
        if self._quoted:
            for r in range(n):
                counts[r] = len(self.fields(r))
            return counts
        arr = np.frombuffer(self._buf, dtype=np.uint8)
        starts = self._starts[self._data_index]
        ends = self._ends[self._data_index]
        for lo in range(0, n, _CHUNK_LINES):
            hi = min(n, lo + _CHUNK_LINES)
            b0, b1 = int(starts[lo]), int(ends[hi - 1])
            commas = np.flatnonzero(arr[b0:b1] == ord(",")) + b0
            left = np.searchsorted(commas, starts[lo:hi], side="left")
            right = np.searchsorted(commas, ends[lo:hi], side="left")
            counts[lo:hi] = right - left + 1
        return counts

    def _data_bytes(self) -> bytes:
        """The data lines (no header, comments or blank lines) as one buffer."""
        idx = self._data_index
        if idx.size == 0:
            return b""
        breaks = np.flatnonzero(np.diff(idx) != 1)
        run_lo = np.concatenate(([0], breaks + 1))
        run_hi = np.concatenate((breaks, [idx.size - 1]))
        parts = []
        for lo, hi in zip(run_lo, run_hi):
            a = int(self._starts[idx[lo]])
            b = int(self._ends[idx[hi]])
            parts.append(self._buf[a:b] + b"\n" if b >= len(self._buf) else
                         self._buf[a:b + 1])
        return parts[0] if len(parts) == 1 else b"".join(parts)

    def read(self, numeric: Sequence[str], other: Sequence[str] = (), *,
             finite: bool = True) -> dict[str, np.ndarray]:
        """Parse columns with the pandas C parser and validate them.

        Parameters
        ----------
        numeric
            Columns that must hold numbers (and, if ``finite``, finite ones);
            returned as contiguous float64 arrays.
        other
            Columns returned as parsed by pandas without validation.
        finite
            Reject NaN and infinite values in ``numeric`` columns.

        Raises
        ------
        InputError
            At the first bad cell (earliest line, then leftmost column): a row
            with the wrong number of fields, an empty or non-numeric cell, NaN
            or infinity.
        """
        self.require(list(numeric) + list(other))
        cols = list(dict.fromkeys(list(numeric) + list(other)))
        pos = [self.names.index(c) for c in cols]
        if self._fast_ok():
            got = self._read_fast(cols, pos, numeric, finite)
            if got is not None:
                return got
            self._fast, self._frame = False, None    # a bad cell: find it line by line
        self.check_fields()
        if self.n_rows == 0:
            return {c: np.empty(0, dtype=np.float64) for c in cols}
        try:
            df = pd.read_csv(io.BytesIO(self._data_bytes()), header=None, usecols=pos,
                             index_col=False, low_memory=False, skip_blank_lines=False,
                             engine="c")
        except (ValueError, pd.errors.ParserError) as exc:   # pragma: no cover - guarded above
            if isinstance(exc, UnicodeDecodeError):
                raise self.decode_error() from None
            raise self.error(f"cannot parse CSV data: {' '.join(str(exc).split())}") from None
        if len(df) != self.n_rows:                             # pragma: no cover
            raise self.error(f"cannot parse CSV data: found {len(df)} rows for "
                             f"{self.n_rows} data lines (quoted line breaks?)")
        out: dict[str, np.ndarray] = {}
        worst: tuple[int, int, str] | None = None
        for c, p in zip(cols, pos):
            s = df[p]
            if c not in numeric:
                out[c] = s.to_numpy()
                continue
            if s.dtype.kind == "b":          # 'True'/'False' cells are not numbers
                values = np.full(len(s), np.nan)
                bad = np.ones(len(s), dtype=bool)
            elif s.dtype.kind in "fiu":
                values = np.ascontiguousarray(s.to_numpy(dtype=np.float64))
                bad = ~np.isfinite(values) if finite else None
            else:
                try:
                    values = np.ascontiguousarray(pd.to_numeric(s, errors="coerce").to_numpy(
                        dtype=np.float64, na_value=np.nan))
                except OverflowError:        # an integer of hundreds of digits: inf
                    values = np.array([_float_or_nan(x) for x in s.to_numpy()])
                bad = ~np.isfinite(values) if finite else np.isnan(values)
                if not finite:   # only the cells that failed to parse (not NA tokens)
                    bad &= np.array([not _is_na_text(x) for x in s.to_numpy()], dtype=bool)
            if bad is not None and bad.any():
                r = int(np.argmax(bad))
                if worst is None or (r, p) < worst[:2]:
                    worst = (r, p, c)
            out[c] = values
        if worst is not None:
            r, _, c = worst
            raise self.error(_cell_problem(self.cell(r, c)), row=r, column=c)
        return out


    def decode_error(self) -> InputError:
        """The error for a data line that is not UTF-8 text: its line, column and byte.

        Called on the error path only (the C parser failed to decode the data):
        the first byte sequence that is not UTF-8 in a data line (comment lines are
        decoded leniently) is located by :meth:`bytes.decode` from the start of the
        file, its byte offset is mapped to the line by a binary search over the line
        starts and to the column by counting the commas before it on its line.
        """
        buf = self._buf
        starts, ends, data_index = self._scan()
        is_data = np.zeros(starts.size, dtype=bool)
        is_data[data_index] = True
        pos = 0
        while pos < len(buf):
            try:
                buf[pos:].decode("utf-8")
                break
            except UnicodeDecodeError as exc:
                offset, stop = pos + exc.start, pos + exc.end
            i = int(np.searchsorted(starts, offset, side="right")) - 1
            if i < 0 or not is_data[i]:
                pos = stop                  # a comment or the header: read leniently
                continue
            head = buf[starts[i]:offset]
            field = (len(next(csv.reader([head.decode("utf-8", "replace")]), [""])) - 1
                     if self._quoted else head.count(b","))
            column = self.names[field] if field < len(self.names) else None
            shown = " ".join(f"0x{b:02X}" for b in buf[offset:stop])
            guess = buf[offset:stop].decode("latin-1")
            row = int(np.searchsorted(data_index, i))
            return self.error(f"the file is not UTF-8 text: byte {shown} "
                              f"(Latin-1 '{guess}'?); expected plain UTF-8 or ASCII text "
                              "(a number in each cell; save the file as UTF-8)",
                              row=row, column=column)
        return self.error("cannot parse CSV data: the file is not UTF-8 text; expected "
                          "plain UTF-8 or ASCII text")

    def _read_fast(self, cols: list[str], pos: list[int], numeric: Sequence[str],
                   finite: bool) -> dict[str, np.ndarray] | None:
        """The columns from the one-pass parse, or None if a numeric column holds
        anything but numbers (finite ones if ``finite``): then the caller reads again
        for the message."""
        if self._frame is None:                      # no data rows
            return {c: np.empty(0, dtype=np.float64) for c in cols}
        out: dict[str, np.ndarray] = {}
        for c, p in zip(cols, pos):
            s = self._frame.iloc[:, p]
            if c not in numeric:
                out[c] = s.to_numpy()
                continue
            if s.dtype.kind not in "fiu":
                return None
            values = np.ascontiguousarray(s.to_numpy(dtype=np.float64))
            if finite and not np.isfinite(values).all():
                return None
            out[c] = values
        return out


def _count_newlines(buf: bytes, start: int) -> int:
    """Number of ``\\n`` in ``buf[start:]`` (numpy, in blocks: no large temporary)."""
    arr = np.frombuffer(buf, dtype=np.uint8)
    step = 1 << 22
    return sum(int(np.count_nonzero(arr[i:i + step] == 10))
               for i in range(start, arr.size, step))


def _parquet_as_csv(name: str, buf: bytes) -> bytes:
    """A Parquet file as CSV text (header + shortest round-trip numbers)."""
    try:
        df = pd.read_parquet(io.BytesIO(buf))
    except ImportError:
        raise InputError("reading Parquet needs pyarrow: pip install 'strapdown[parquet]'",
                         file=name) from None
    except Exception as exc:                 # pyarrow raises its own error types
        raise InputError(f"unreadable Parquet file: {' '.join(str(exc).split())[:200]}",
                         file=name) from None
    if df.index.name is not None or not isinstance(df.index, pd.RangeIndex):
        if df.index.name is not None and df.index.name not in df.columns:
            df = df.reset_index()
    text = io.StringIO()
    df.to_csv(text, index=False, lineterminator="\n")
    return text.getvalue().encode("utf-8")


def _float_or_nan(x: object) -> float:
    """``float(x)`` (``inf`` for a decimal too large), ``nan`` where it is not a number."""
    try:
        return float(x)
    except OverflowError:                # a Python int of hundreds of digits
        return -math.inf if x < 0 else math.inf
    except (TypeError, ValueError):
        return math.nan


def _is_na_text(x: object) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x)) or \
        (isinstance(x, str) and x.strip().lower() in _NA_TOKENS | {""})


def _cell_problem(raw: str) -> str:
    """Describe why a cell is not a finite number."""
    if raw == "":
        return "empty cell; expected a number"
    if raw.lower() in _NA_TOKENS:
        return f"missing value '{raw}'; expected a finite number"
    try:
        value = float(raw)
    except ValueError:
        return f"not a number: '{_shorten(raw)}'; expected a number"
    if math.isnan(value):
        return f"missing value '{raw}'; expected a finite number"
    if math.isinf(value):
        return f"infinite value '{raw}'; expected a finite number"
    return f"cannot read '{raw}' as a number"           # pragma: no cover
