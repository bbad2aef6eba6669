"""A trajectory written chunk by chunk, in the format its file name asks for.

:class:`SolutionStream` takes trajectory frames (the columns of
:data:`strapdown.mechanization.navigator.TRAJECTORY_COLUMNS`, index ``t``) one after
the other and writes them to a temporary file in the target folder
(``.<name>.<pid>.<hex>.tmp``), renamed over ``path`` by :meth:`~SolutionStream.close`;
:meth:`~SolutionStream.abort` (or any exception inside a ``with`` block) removes it, so
no partial file is ever left under ``path``.

* ``.csv``, ``.txt``, no extension: the bytes :func:`strapdown.io.save.write_solution`
  writes for the whole frame (:func:`strapdown.io.trajectory_csv.write_trajectory`:
  the time-scale comment, the header, ``%.17g`` rows by the compiled renderer
  :func:`strapdown.io._csv_fast.render_columns`, which gives the same text as the
  Python formatting for any number of rows), whatever the chunks.
* ``.parquet``: pyarrow ``ParquetWriter``, the schema and the pandas metadata
  (``attrs`` included) of ``DataFrame.to_parquet``; the rows are regrouped into row
  groups of :data:`PARQUET_ROW_GROUP` rows, so the file does not depend on the chunks
  (and is byte-identical to :func:`~strapdown.io.save.write_parquet_atomic` for up to
  that many rows; a longer one has more, smaller row groups).
* KML, GPX, GeoJSON, RTKLIB ``.pos``, KF-GINS ``.nav``: the chunks are collected and the
  in-memory writer :func:`~strapdown.io.save.write_solution` runs at
  :meth:`~SolutionStream.close` (memory grows with the record for these).

:class:`TableStream` does the same for a table of numbers with at most one text
column (the per-epoch sidecars of ``strapdown navigate``): the bytes of
:func:`strapdown.io._csv_write.write_csv_atomic` (``%.17g``) of the whole frame, whatever
the pieces.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd

from strapdown.errors import OptionError
from strapdown.io._csv_write import _csv_quote, atomic_binary
from strapdown.io.save import SOLUTION_SUFFIXES

__all__ = ["SolutionStream", "TableStream", "PARQUET_ROW_GROUP"]

#: Rows per Parquet row group of a streamed file.
PARQUET_ROW_GROUP = 1 << 17
#: Rows of CSV text rendered at a time (about 1.3 MB of text for a trajectory row of
#: 14 ``%.17g`` numbers; the text does not depend on it).
RENDER_ROWS = 4096


class _Stream:
    """A file written in pieces: as a context manager, :meth:`close` (rename into place)
    on success and :meth:`abort` (remove the temporary file) on an exception."""

    def __enter__(self):
        return self

    def __exit__(self, typ, exc, tb) -> bool:
        if typ is None:
            self.close()
        else:
            self.abort()
        return False


class SolutionStream(_Stream):
    """Write a trajectory in chunks (module notes).

    Parameters
    ----------
    path
        Output file; its extension chooses the format (:data:`SOLUTION_SUFFIXES`).
    attrs
        ``time_origin``/``gps_week`` (the ``attrs`` of the in-memory frame).
    name, option
        As :func:`~strapdown.io.save.write_solution`.
    """

    def __init__(self, path: str | os.PathLike, attrs: dict | None = None, *,
                 name: str | None = None, option: str = "--out") -> None:
        self.path = Path(path)
        suffix = self.path.suffix.lower()
        if suffix not in SOLUTION_SUFFIXES:
            raise OptionError(f"unknown output format '{self.path.suffix}': expected one of "
                              f"{', '.join(s for s in SOLUTION_SUFFIXES if s)}", option)
        self.attrs = dict(attrs or {})
        self.name, self.option = name, option
        self.mode = ("csv" if suffix in (".csv", ".txt", "") else
                     "parquet" if suffix == ".parquet" else "memory")
        self.rows = 0
        self._cm = None
        self._fh = None
        self._parts: list[pd.DataFrame] = []
        self._pq = None
        self._pending: list[pd.DataFrame] = []
        self._n_pending = 0
        self._closed = False

    # ------------------------------------------------------------------ writing
    def _open(self, frame: pd.DataFrame) -> None:
        self._cm = atomic_binary(self.path)
        self._fh = self._cm.__enter__()
        if self.mode == "csv":
            from strapdown.io.timescale import time_scale_comment
            head = []
            for line in time_scale_comment(self.attrs):
                for part in str(line).splitlines() or [""]:
                    head.append(f"# {part}\n" if part else "#\n")
            names = ["t", *(str(c) for c in frame.columns)]
            head.append(",".join(_csv_quote(n) for n in names) + "\n")
            self._fh.write("".join(head).encode("utf-8"))

    def write(self, frame: pd.DataFrame) -> None:
        """Append the rows of ``frame`` (index ``t``, the trajectory columns)."""
        if self._closed:
            raise ValueError("SolutionStream is closed")
        if self.mode == "memory":
            self._parts.append(frame)
            self.rows += len(frame)
            return
        if self._fh is None:
            self._open(frame)
        if len(frame) == 0:
            return
        self.rows += len(frame)
        if self.mode == "csv":
            from strapdown.io._csv_fast import render_columns
            columns = [np.asarray(frame.index.to_numpy(), dtype=np.float64)]
            columns += [np.asarray(frame[c].to_numpy(), dtype=np.float64)
                        for c in frame.columns]
            for piece in render_columns(columns, chunk_rows=RENDER_ROWS):
                self._fh.write(piece)
            return
        self._pending.append(frame)
        self._n_pending += len(frame)
        while self._n_pending >= PARQUET_ROW_GROUP:
            self._flush_parquet(PARQUET_ROW_GROUP)

    def _flush_parquet(self, n: int) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq
        whole = pd.concat(self._pending) if len(self._pending) > 1 else self._pending[0]
        head, rest = whole.iloc[:n], whole.iloc[n:]
        self._pending = [rest] if len(rest) else []
        self._n_pending = len(rest)
        df = head.reset_index()
        df.attrs = dict(self.attrs)
        table = pa.Table.from_pandas(df, preserve_index=False)
        if self.attrs:
            meta = dict(table.schema.metadata or {})
            meta[b"PANDAS_ATTRS"] = json.dumps(self.attrs).encode()
            table = table.replace_schema_metadata(meta)
        if self._pq is None:
            self._pq = pq.ParquetWriter(self._fh, table.schema, compression="snappy")
        self._pq.write_table(table)

    # ------------------------------------------------------------------ end
    def close(self, sigma: pd.DataFrame | None = None) -> Path:
        """Finish the file and rename it over ``path``; returns ``path``. ``sigma``:
        the σ frame of the formats written in memory (:func:`write_solution`)."""
        if self._closed:
            return self.path
        try:
            if self.mode == "memory":
                from strapdown.io.save import write_solution
                traj = pd.concat(self._parts) if len(self._parts) > 1 else self._parts[0]
                traj.attrs.update(self.attrs)
                write_solution(traj, self.path, sigma=sigma,
                               name=self.name, option=self.option)
                self._closed = True
                return self.path
            if self._fh is None:
                raise ValueError("SolutionStream: no rows written")
            if self.mode == "parquet":
                if self._n_pending:
                    self._flush_parquet(self._n_pending)
                if self._pq is not None:
                    self._pq.close()
            cm, self._cm = self._cm, None
            self._closed = True
            cm.__exit__(None, None, None)
        except BaseException:
            self.abort()
            raise
        return self.path

    def abort(self) -> None:
        """Remove what was written (nothing is left under ``path``)."""
        self._closed = True
        self._parts = []
        self._pending = []
        if self._pq is not None:
            try:
                self._pq.close()
            except Exception:          # pragma: no cover - the file is removed anyway
                pass
            self._pq = None
        cm, self._cm = self._cm, None
        if cm is not None:
            try:
                cm.__exit__(RuntimeError, RuntimeError("aborted"), None)
            except RuntimeError:
                pass


class TableStream(_Stream):
    """A CSV table written in pieces: the bytes :func:`~strapdown.io._csv_write.write_csv_atomic`
    (``%.17g``, no index) writes for the concatenated frame.

    The header (``names``) is written when the stream opens, so a stream closed without
    rows holds the header alone (as the writer gives for an empty frame). Each piece is
    a frame with these columns: numbers (float, integer, bool) and at most one column of
    text, rendered by :func:`strapdown.io._csv_fast.render_columns` with the text
    replaced by an integer code, then each line's code by the quoted text (the numbers
    have no comma, so the field is found by position). The file is a temporary one
    beside ``path`` until :meth:`close`; :meth:`abort` (or an exception in a ``with``
    block) removes it.
    """

    def __init__(self, path: str | os.PathLike, names) -> None:
        self.path = Path(path)
        self.names = [str(n) for n in names]
        self.rows = 0
        self._codes: dict[str, int] = {}
        self._labels: list[bytes] = []
        self._cm = atomic_binary(self.path)
        self._fh = self._cm.__enter__()
        self._fh.write((",".join(_csv_quote(n) for n in self.names) + "\n").encode("utf-8"))

    def _code(self, values) -> np.ndarray:
        out = np.empty(len(values), dtype=np.int64)
        for i, v in enumerate(values):
            c = self._codes.get(v)
            if c is None:
                if not isinstance(v, str):
                    raise TypeError(f"TableStream: text column value {v!r} is not a str")
                c = self._codes[v] = len(self._labels)
                self._labels.append(_csv_quote(v).encode("utf-8"))
            out[i] = c
        return out

    def write(self, frame: pd.DataFrame) -> None:
        """Append the rows of ``frame`` (the columns :attr:`names`, in order)."""
        from strapdown.io._csv_fast import render_columns
        if self._fh is None:
            raise ValueError("TableStream is closed")
        if len(frame) == 0:
            return
        if [str(c) for c in frame.columns] != self.names:
            raise ValueError(f"TableStream: columns {list(frame.columns)} are not {self.names}")
        kinds = [frame.iloc[:, j].dtype.kind for j in range(frame.shape[1])]
        text = [j for j, k in enumerate(kinds) if k not in "fiub"]
        if len(text) > 1:
            raise ValueError("TableStream: more than one text column")
        columns = [np.asarray(frame.iloc[:, c].to_numpy()) for c in range(frame.shape[1])]
        if text:
            j = text[0]
            columns[j] = self._code(columns[j].tolist())
        for piece in render_columns(columns, chunk_rows=RENDER_ROWS):
            if not text:
                self._fh.write(piece)
                continue
            out = []
            for line in bytes(piece).split(b"\n")[:-1]:
                fields = line.split(b",", j + 1)
                fields[j] = self._labels[int(fields[j])]
                out.append(b",".join(fields))
            out.append(b"")
            self._fh.write(b"\n".join(out))
        self.rows += len(frame)

    def close(self) -> Path:
        """Rename the file over ``path``; returns ``path``."""
        cm, self._cm, self._fh = self._cm, None, None
        if cm is not None:
            cm.__exit__(None, None, None)
        return self.path

    def abort(self) -> None:
        """Remove what was written."""
        cm, self._cm, self._fh = self._cm, None, None
        if cm is not None:
            try:
                cm.__exit__(RuntimeError, RuntimeError("aborted"), None)
            except RuntimeError:
                pass
