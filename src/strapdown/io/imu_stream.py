"""An IMU record read in chunks: peak memory independent of the record length.

:func:`open_imu_stream` returns an :class:`ImuStream`, which serves the samples of an
IMU file as :class:`ImuChunk` pieces (``t``, ``gyro``, ``accel``: rates or increments
as :attr:`ImuStream.kind` says, FRD body axes, SI units, the sensor calibration the
caller loaded and the ``--mounting`` applied) together with the header facts (kind, time
origin, GPS week).

Formats
-------
* **CSV** (rates or increments): read in blocks of about ``block_bytes`` bytes cut at
  line ends; every block is parsed by the strict reader of :mod:`strapdown.io._csv`
  (:class:`~strapdown.io._csv.CsvTable`), its messages naming the *absolute* line of
  the file. ``--columns`` renames, ``--gyro-unit``/``--accel-unit``/``--time-unit``
  and ``--imu-axes`` act per block exactly as :func:`strapdown.io.imu_csv.read_imu`
  does on the whole file.
* **Parquet**: ``pyarrow.parquet.ParquetFile.iter_batches``; each batch is rendered as
  the CSV text :class:`CsvTable` makes of a whole Parquet file (shortest round-trip
  numbers), so values, checks and messages are those of the in-memory reading ("line
  N" is data row N - 1, the header counting as line 1).
* **every other format** (PSINS, KF-GINS, RTKLIB log, UBX, ``.mat``, ROS bags, the
  imucal session CSV) is read whole by :func:`strapdown.io.load.load_imu` and then
  served in chunks: its memory grows with the record.

The checks of :func:`~strapdown.io.imu_csv.read_imu` and where they look
------------------------------------------------------------------------
The first ``prefix`` samples (:data:`PREFIX_SAMPLES`, 2^17 = 10.9 min at 200 Hz) are
read and checked as one piece, like a whole file: a record no longer than that gives
exactly the values and the messages of the in-memory reading. After it, each block is
checked on its own plus the sample before it: strictly increasing ``t`` (across the
block boundary), time gaps (an interval longer than
:data:`~strapdown.io.imu_csv.GAP_FACTOR` times the median interval *of the prefix*),
and the unit plausibility checks :func:`strapdown.io.imu_csv._check_units` (called as
they are: for increments with the previous sample prepended so that the first
increment of the block is checked over its interval; for rates the median ``|f|`` over
the block). A gap message counts the gaps "in the file" only when the first piece is
the whole record; otherwise it counts them up to the last line of the piece checked
(the pieces before had none, or the reading would have stopped there; the lines after
it are not read yet).
The calibration (:meth:`ImuCalibration.correct_increments` needs ``dt``, so the
previous sample is prepended) and the mounting are applied per piece: row-wise
operations, the same numbers as on the whole record.

Memory
------
What the reading holds at a time: one block of text (:data:`BLOCK_BYTES`, 1 MB) and
its parsed columns; the first piece as arrays filled in place (7 float64 columns and
the line numbers of ``prefix`` samples: 8 MB at 2^17, no block text or list of parts
kept); the pending part of a chunk. :meth:`ImuStream.chunks` lets go of the first
piece once it is served (a caller that keeps :meth:`ImuStream.prefix` keeps it). The
rest of a process's peak -- numpy, pandas (with pyarrow), numba and the compiled
kernels, about 265 MB for ``strapdown navigate`` -- does not depend on the record
(``benchmarks/navigate_memory.py``).
"""
from __future__ import annotations

import csv
import io
import itertools
import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from strapdown.errors import InputError, OptionError
from strapdown.io._csv import _check_min_rows, check_increasing
from strapdown.io._csv_header import _fmt, _listing, parse_header, suggest_name
from strapdown.io._csv_table import _BOM, CsvTable

__all__ = ["ImuChunk", "ImuStream", "open_imu_stream", "PREFIX_SAMPLES", "BLOCK_BYTES"]

#: Samples read and checked as one piece at the start of a record (module notes).
PREFIX_SAMPLES = 1 << 17
#: Bytes of CSV text parsed at a time (cut at a line end): about 6 500 lines of
#: increments at ``%.17g``; the parsed block and its text stay small beside the
#: imports (module notes, Memory).
BLOCK_BYTES = 1 << 20
_EXAMPLE = "t,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z"


class ImuChunk(NamedTuple):
    """``start``: index in the record of the first sample; ``t`` (m,), ``gyro`` and
    ``accel`` (m, 3) contiguous float64 (FRD, SI, calibrated and mounted)."""

    start: int
    t: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray


# --------------------------------------------------------------------------- line maps
class _Rows:
    """The message side of a :class:`CsvTable` for rows given by their absolute line
    numbers (what :func:`check_increasing`, :func:`_check_units` and
    :func:`_check_min_rows` use: ``error``, ``line``, ``lines_span``, ``n_rows``)."""

    def __init__(self, path: str, lines: np.ndarray, header_line: int) -> None:
        self.path = path
        self.lines = np.asarray(lines, dtype=np.int64)
        self.header_line = header_line

    @property
    def n_rows(self) -> int:
        return int(self.lines.size)

    def line(self, row: int) -> int:
        return int(self.lines[row])

    def error(self, message: str, row: int | None = None, column: str | None = None,
              *, line: int | None = None) -> InputError:
        if row is not None:
            line = self.line(row)
        return InputError(message, file=self.path, row=line or None, column=column)

    def lines_span(self) -> str:
        if self.n_rows == 0:
            return f"no data after line {self.header_line}"
        return f"lines {self.line(0)}-{self.line(self.n_rows - 1)}"


class _BlockTable(CsvTable):
    """A :class:`CsvTable` over a block of whole data lines of a file: line numbers are
    those of the file (``line0`` lines before the block), the header named by its
    line."""

    def __init__(self, path: str, buf: bytes, names: list[str], line0: int,
                 header_line: int) -> None:
        super().__init__(path, buf, -1, names, b'"' in buf, 0, 0, [])
        self._line0 = line0
        self._true_header = header_line

    def line(self, row: int) -> int:
        return super().line(row) + self._line0

    @property
    def lines(self) -> np.ndarray:
        return self._data_index + 1 + self._line0

    @property
    def _header_where(self) -> str:
        return f"the header (line {self._true_header})"


# --------------------------------------------------------------------------- header
def _find_header(name: str, fh, rename: dict[str, str] | None
                 ) -> tuple[list[str], int, int, bytes]:
    """``(names, header_line, line index after the header, bytes after the header)`` of
    a CSV file open in binary mode: the rules of :meth:`CsvTable.open` (BOM, blank and
    ``#`` lines skipped, a numeric first line is a missing header, ``rename``)."""
    head = fh.read(1 << 16)
    pos = len(_BOM) if head.startswith(_BOM) else 0
    index = 0
    while True:
        end = head.find(b"\n", pos)
        while end < 0:
            more = fh.read(1 << 16)
            if not more:
                end = len(head)
                break
            head += more
            end = head.find(b"\n", pos)
        if pos >= len(head):
            raise InputError("empty file: no header row; expected a header row such "
                             f"as '{_EXAMPLE}' followed by data rows", file=name)
        text = head[pos:end].strip()
        if not text or text.startswith(b"#"):
            pos, index = end + 1, index + 1
            continue
        break
    header = head[pos:end].decode("utf-8", errors="replace").strip()
    names = parse_header(header, '"' in header, name, index + 1, rename,
                         f" such as '{_EXAMPLE}'")
    return names, index + 1, index + 1, head[min(end + 1, len(head)):]


# --------------------------------------------------------------------------- sources
class _CsvSource:
    """Blocks of a CSV file: ``(table, data)`` with the columns parsed and scaled."""

    def __init__(self, name: str, rename, block_bytes: int) -> None:
        self.name = name
        self.block_bytes = int(block_bytes)
        self._fh = _open(name)
        try:
            self.names, self.header_line, self._line0, self._rest = \
                _find_header(name, self._fh, rename)
        except BaseException:
            self._fh.close()
            raise
        self._eof = False

    def head_table(self) -> CsvTable:
        return CsvTable(self.name, b"", self.header_line - 1, self.names, False, 0,
                        self.header_line, [])

    def blocks(self) -> Iterator[_BlockTable]:
        try:
            while True:
                more = b"" if self._eof else self._fh.read(self.block_bytes)
                if not more:
                    self._eof = True
                buf = self._rest + more
                if self._eof:
                    block, self._rest = buf, b""
                else:
                    cut = buf.rfind(b"\n") + 1
                    if cut == 0:              # a line longer than the block: read on
                        self._rest = buf
                        continue
                    block, self._rest = buf[:cut], buf[cut:]
                if block:
                    table = _BlockTable(self.name, block, self.names, self._line0,
                                        self.header_line)
                    self._line0 += block.count(b"\n") + (0 if block.endswith(b"\n") else 1)
                    yield table
                if self._eof:
                    return
        finally:
            self._fh.close()

    def close(self) -> None:
        self._fh.close()

    def t_last(self, t_name: str) -> float | None:
        """``t`` of the last data line (None if it cannot be read from the tail)."""
        pos = self.names.index(t_name)
        with _open(self.name) as fh:
            fh.seek(0, os.SEEK_END)
            size = fh.tell()
            fh.seek(max(0, size - (1 << 16)))
            tail = fh.read()
        for raw in reversed(tail.splitlines()):
            text = raw.decode("utf-8", "replace").strip()
            if not text or text.startswith("#"):
                continue
            fields = next(csv.reader([text])) if '"' in text else text.split(",")
            try:
                return float(fields[pos])
            except (IndexError, ValueError):
                return None
        return None


class _ParquetSource:
    """Batches of a Parquet file rendered as the CSV text of
    :func:`strapdown.io._csv._parquet_as_csv` (line N = data row N - 1)."""

    def __init__(self, name: str, rename, block_rows: int) -> None:
        try:
            import pyarrow.parquet as pq
        except ImportError:
            raise InputError("reading Parquet needs pyarrow: pip install "
                             "'strapdown[parquet]'", file=name) from None
        try:
            self._pf = pq.ParquetFile(name)
        except Exception as exc:             # pyarrow raises its own error types
            raise InputError(f"unreadable Parquet file: {' '.join(str(exc).split())[:200]}",
                             file=name) from None
        self.name = name
        self.block_rows = max(1, int(block_rows))
        raw = [n for n in self._pf.schema_arrow.names if not n.startswith("__index_level_")]
        index = _pandas_index_names(self._pf)
        lead = [n for n in index if n in raw]
        self._file_names = lead + [n for n in raw if n not in lead]
        if rename:
            for old in rename:
                if old not in self._file_names:
                    guess = suggest_name(old, self._file_names)
                    hint = f" (did you mean '{guess}'?)" if guess else ""
                    raise InputError(f"--columns names '{old}', which is not in the header"
                                     f"{hint}; found columns: {_listing(self._file_names)}",
                                     file=name, row=1, column=old)
        self.names = [(rename or {}).get(n, n) for n in self._file_names]
        self.header_line = 1

    def head_table(self) -> CsvTable:
        return CsvTable(self.name, b"", 0, self.names, False, 0, 1, [])

    def blocks(self) -> Iterator[_BlockTable]:
        line0 = 1
        for batch in self._pf.iter_batches(batch_size=self.block_rows,
                                           columns=self._file_names):
            import pyarrow as pa
            df = pa.Table.from_batches([batch]).to_pandas(ignore_metadata=True)
            df = df[self._file_names]
            text = io.StringIO()
            df.to_csv(text, index=False, header=False, lineterminator="\n")
            buf = text.getvalue().encode("utf-8")
            yield _BlockTable(self.name, buf, self.names, line0, 1)
            line0 += len(df)

    def close(self) -> None:
        pass

    def t_last(self, t_name: str) -> float | None:
        pf = self._pf
        if pf.metadata.num_row_groups == 0:
            return None
        col = self._file_names[self.names.index(t_name)]
        values = pf.read_row_group(pf.metadata.num_row_groups - 1, columns=[col]).column(0)
        try:
            return float(values[len(values) - 1].as_py())
        except (TypeError, ValueError, IndexError):
            return None


def _pandas_index_names(pf) -> list[str]:
    import json
    meta = pf.schema_arrow.metadata or {}
    try:
        info = json.loads(meta[b"pandas"])
    except (KeyError, ValueError):
        return []
    return [n for n in info.get("index_columns", []) if isinstance(n, str)]


def _open(name: str):
    try:
        return open(name, "rb")
    except FileNotFoundError:
        raise InputError("CSV file not found", file=name) from None
    except IsADirectoryError:
        raise InputError("is a directory; expected a CSV file", file=name) from None
    except OSError as exc:
        raise InputError(f"cannot read file: {exc.strerror or exc}", file=name) from None


# --------------------------------------------------------------------------- the stream
@dataclass
class ImuStream:
    """The samples of an IMU record in chunks (module notes).

    Attributes
    ----------
    kind : {"rates", "increments"}
    time_origin, gps_week
        As :class:`~strapdown.io.imu_csv.ImuData`.
    source : str
        The file.
    streamed : bool
        True for CSV and Parquet (read in blocks); False for a format read whole.
    """

    kind: str
    time_origin: str | None
    gps_week: int | None
    source: str
    streamed: bool
    _pieces: Iterator | None = None
    _prefix: ImuChunk | None = None
    _t_last: float | None = None

    def prefix(self) -> ImuChunk:
        """The first :data:`PREFIX_SAMPLES` samples (the whole record when shorter),
        read and checked; :meth:`chunks` serves them first."""
        if self._prefix is None:
            self._prefix = next(self._pieces)
        return self._prefix

    def t_last(self) -> float:
        """Time of the last sample (from the tail of the file, units applied;
        ``inf`` when the last line is unreadable: the reading then stops there with
        the strict reader's message)."""
        return math.inf if self._t_last is None else float(self._t_last)

    def chunks(self, size: int) -> Iterator[ImuChunk]:
        """The record in chunks of ``size`` samples (the last one shorter)."""
        size = max(1, int(size))
        self.prefix()
        start = self._prefix.start
        pieces = itertools.chain((self._prefix,), self._pieces)
        self._prefix = None              # served once: not kept for the whole run
        pend_t, pend_g, pend_a = [], [], []
        have = 0
        for piece in pieces:
            pend_t.append(piece.t)
            pend_g.append(piece.gyro)
            pend_a.append(piece.accel)
            have += len(piece.t)
            if have < size:
                continue
            t, g, a = (np.concatenate(x) if len(x) > 1 else x[0]
                       for x in (pend_t, pend_g, pend_a))
            lo = 0
            while have - lo >= size:
                yield ImuChunk(start, t[lo:lo + size], g[lo:lo + size], a[lo:lo + size])
                start += size
                lo += size
            pend_t, pend_g, pend_a = [t[lo:]], [g[lo:]], [a[lo:]]
            have -= lo
        if have:
            yield ImuChunk(start, *(np.concatenate(x) if len(x) > 1 else x[0]
                                    for x in (pend_t, pend_g, pend_a)))

    def read_all(self) -> ImuChunk:
        """The whole record in one chunk (memory grows with the record)."""
        parts = list(self.chunks(1 << 62))
        return parts[0]


def open_imu_stream(path: str | os.PathLike, options=None, calibration=None, *,
                    prefix: int = PREFIX_SAMPLES, block_bytes: int = BLOCK_BYTES
                    ) -> ImuStream:
    """An :class:`ImuStream` over the IMU file ``path``.

    Parameters
    ----------
    path
        IMU file of any format :func:`strapdown.io.load.load_imu` reads.
    options
        :class:`strapdown.io.load.ImuOptions` (``--imu-*``, ``--columns``, units,
        mounting); None: none.
    calibration
        A loaded sensor calibration, applied after the axes conversion and before the
        mounting: a :class:`strapdown.calibration.model.ImuCalibration` (duck-typed:
        anything with ``correct_rates(gyro, accel)`` and ``correct_increments(t, gyro,
        accel)`` returning the corrected ``(gyro, accel)``), or None. The caller reads
        the TOML file (:func:`strapdown.calibration.model.load_calibration`).
    prefix
        Samples of the first piece, checked as one (module notes).
    block_bytes
        Bytes of CSV text (Parquet: about that many rows / 64) parsed at a time.

    Raises
    ------
    InputError
        As :func:`~strapdown.io.imu_csv.read_imu` (on the first piece here, on the
        later pieces while :meth:`ImuStream.chunks` runs), with the absolute line.
    """
    from strapdown.io.detect import sniff
    from strapdown.io.load import ImuOptions, parse_columns
    opts = options or ImuOptions()
    name = os.fspath(path)
    fmt = sniff(name)
    imucal = False
    if fmt == "csv" and opts.columns is None:
        from strapdown.io.imucal import is_imucal_file
        imucal = is_imucal_file(name)
    if fmt not in ("csv", "parquet") or imucal:
        return _whole(name, opts, calibration, prefix)
    names, rename = parse_columns(opts.columns) if opts.columns else (None, None)
    if names is not None:
        raise OptionError(f"{name} has a header row: rename its columns with our=file "
                          "pairs (t=time,gyro_x=wx,...)", "--columns")
    source = (_CsvSource(name, rename, block_bytes) if fmt == "csv"
              else _ParquetSource(name, rename, max(1, block_bytes // 64)))
    try:
        return _streamed(source, opts, calibration, prefix)
    except BaseException:
        source.close()
        raise


def _whole(name: str, opts, calibration, prefix: int) -> ImuStream:
    """A format read whole, served in pieces of ``prefix`` samples."""
    from strapdown.io.imu_calibrated import read_imu_calibrated
    imu = read_imu_calibrated(name, opts.axes or "FRD", calibration, opts)

    def pieces():
        for lo in range(0, len(imu.t), prefix):
            yield ImuChunk(lo, imu.t[lo:lo + prefix], imu.gyro[lo:lo + prefix],
                           imu.accel[lo:lo + prefix])

    return ImuStream(imu.kind, imu.time_origin, imu.gps_week, name, False, pieces(),
                     None, float(imu.t[-1]))


def _streamed(source, opts, calibration, prefix: int) -> ImuStream:
    from strapdown.io.axes import mat_from_axes, normalize_axes
    from strapdown.io.imu_csv import _COLUMNS, _check_units, _choose_kind
    from strapdown.io.load import _units
    from strapdown.io.units import parse_unit
    code = normalize_axes(opts.axes or "FRD")
    head = source.head_table()
    head.require(["t"], what="'t' [s] and rate or increment columns")
    kind = _choose_kind(head)
    cols = _COLUMNS[kind]
    what = ("rates t, " if kind == "rates" else "increments t, ") + ", ".join(cols)
    head.require(cols, what=what)
    units = _units(opts)
    factors = {}
    for quantity in ("time", "gyro", "accel"):
        if units.get(quantity):
            factors[quantity] = parse_unit(units[quantity], quantity,
                                           None if quantity == "time" else kind)
    scale = {"t": factors.get("time")}
    scale.update({c: factors.get("gyro") for c in cols[:3]})
    scale.update({c: factors.get("accel") for c in cols[3:]})
    mat_axes = None if code == "FRD" else mat_from_axes(code)
    cal = calibration
    mat_mount = None
    if opts.mounting is not None:
        from strapdown.io.mounting import mat_from_mounting, parse_mounting
        rpy = (parse_mounting(opts.mounting) if isinstance(opts.mounting, str)
               else tuple(opts.mounting))
        mat_mount = mat_from_mounting(*rpy)
    t_last = source.t_last("t")
    if t_last is not None and scale["t"] is not None:
        t_last = t_last * scale["t"]
    state = {"prev": None, "med": None, "start": 0}

    def parse(table: _BlockTable) -> tuple[dict, np.ndarray]:
        data = table.read(["t", *cols])
        for c, f in scale.items():
            if f is not None:
                data[c] = data[c] * f
        return data, table.lines

    def checked(data: dict, lines: np.ndarray, whole: bool = False) -> ImuChunk:
        prev = state["prev"]
        n_new = len(data["t"])
        if prev is not None:         # the sample before the piece, for the boundary
            data = {c: np.concatenate(([prev[0][c]], data[c])) for c in data}
            lines = np.concatenate(([prev[1]], lines))
        rows = _Rows(source.name, lines, source.header_line)
        t = data["t"]
        check_increasing(t, rows)
        dt = np.diff(t)
        if state["med"] is None:
            state["med"] = float(np.median(dt))
        med = state["med"]
        gaps = np.flatnonzero(dt > 1.5 * med)
        if gaps.size and not opts.allow_gaps:
            k = int(gaps[0])
            d = t[k + 1] - t[k]
            raise rows.error(
                f"time gap: t jumps from {_fmt(t[k])} (line {rows.line(k)}) to "
                f"{_fmt(t[k + 1])}, an interval of {d:.6g} s = {d / med:.3g} x the median "
                f"interval {med:.6g} s ({_gap_count(gaps.size, rows, whole)}); allow gaps "
                "with allow_gaps=True (--allow-gaps)", row=k + 1, column="t")
        if kind == "increments" or prev is None:
            _check_units(rows, kind, t, data, cols)
        else:
            own = {c: v[1:] for c, v in data.items()}
            _check_units(_Rows(source.name, lines[1:], source.header_line), kind,
                         own["t"], own, cols)
        gyro = np.column_stack([data[c] for c in cols[:3]])
        accel = np.column_stack([data[c] for c in cols[3:]])
        if mat_axes is not None:
            gyro, accel = _rotate(gyro, mat_axes), _rotate(accel, mat_axes)
        if cal is not None:
            if kind == "rates":
                gyro, accel = cal.correct_rates(gyro, accel)
            else:
                gyro, accel = cal.correct_increments(t, gyro, accel)
        if prev is not None:
            t, gyro, accel = t[1:], gyro[1:], accel[1:]
        if mat_mount is not None:
            gyro, accel = _rotate(gyro, mat_mount), _rotate(accel, mat_mount)
        last = {c: v[-1] for c, v in data.items()}
        state["prev"] = (last, int(lines[-1]))
        start = state["start"]
        state["start"] += n_new
        return ImuChunk(start, np.ascontiguousarray(t), np.ascontiguousarray(gyro, float),
                        np.ascontiguousarray(accel, float))

    def pieces():
        blocks = source.blocks()
        data, lines, rest = _read_prefix(blocks, parse, prefix, ["t", *cols])
        if rest is None and len(lines) < 2:
            more = next(blocks, None)    # a prefix of one sample: the record goes on?
            if more is not None:
                d2, l2 = parse(more)
                data = {c: np.concatenate((data[c], d2[c])) for c in data}
                lines = np.concatenate((lines, l2))
        rows = _Rows(source.name, lines, source.header_line)
        _check_min_rows(rows, 2, "an IMU file needs at least 2 samples")
        nxt = next(blocks, None) if rest is None else None
        whole = rest is None and nxt is None   # the prefix is the whole record
        piece = checked(data, lines, whole)
        del data, lines, rows
        yield piece
        del piece
        if rest is not None and len(rest[1]):
            yield checked(*rest)
        rest = None
        for table in itertools.chain(() if nxt is None else (nxt,), blocks):
            data, lines = parse(table)
            del table
            if len(lines):
                yield checked(data, lines)

    return ImuStream(kind, None, None, source.name, True, pieces(), None, t_last)


def _gap_count(n: int, rows: _Rows, whole: bool) -> str:
    """How many gaps a message counts, and where: in the file when the piece checked
    is the whole record; else up to the last line of the piece (the pieces before it
    had none, or the reading would have stopped there; the lines after it are not
    read yet)."""
    what = f"{n} gap{'s' if n > 1 else ''}"
    if whole:
        return f"{what} in the file"
    return (f"{what} up to line {rows.line(rows.n_rows - 1)}, where this block of the "
            "file ends; the lines after it are not read yet")


def _read_prefix(blocks, parse, prefix: int, names: list[str]):
    """The first ``prefix`` samples of ``blocks`` parsed into arrays allocated once
    (no block text and no list of parts kept), the line of each, and the rest of the
    last block read (``(data, lines)`` or None)."""
    cap = max(1, int(prefix))
    data = {c: np.empty(cap) for c in names}
    lines = np.empty(cap, dtype=np.int64)
    have, rest = 0, None
    for table in blocks:
        part, part_lines = parse(table)
        del table
        m = len(part_lines)
        take = min(m, cap - have)
        for c in names:
            data[c][have:have + take] = part[c][:take]
        lines[have:have + take] = part_lines[:take]
        have += take
        if take < m:
            rest = ({c: v[take:] for c, v in part.items()}, part_lines[take:])
        if have >= cap:
            break
    return {c: v[:have] for c, v in data.items()}, lines[:have], rest


def _rotate(x: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """``x @ mat.T`` row by row as on the whole record (a single row is multiplied as
    the first of two: numpy's matrix-vector path rounds differently)."""
    if len(x) == 1:
        return (np.vstack((x, x)) @ mat.T)[:1]
    return x @ mat.T
