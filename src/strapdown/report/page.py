"""A self-contained interactive HTML page: summary tables, tables, plotly figures, text.

:class:`ReportPage` collects blocks in order and :meth:`ReportPage.write`
renders them into ``DIRECTORY/index.html``: one file, no external resource
at all (the style sheet is inline, plotly.js is embedded *once* in the page
head when the page has figures, no CDN, no web font, no map tiles), a mobile
viewport and tables that scroll horizontally inside their own container, so
the page is readable at phone width.

Example::

    page = ReportPage("strapdown navigate", subtitle="car drive")
    page.add_status("ok", [])
    page.add_summary({"filter": "kf", "final_sigma": {"pos_n": 0.46}})
    page.add_figure(fig, "Path")          # a plotly Figure
    page.write("report")                  # -> report/index.html

Numbers in tables are formatted by :func:`format_value` (six significant
digits, no 17-digit floats, NaN shown as an en dash).
"""
from __future__ import annotations

import html
import math
import numbers
import os
import re
import tempfile
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterable, Mapping

import numpy as np
import pandas as pd

from ..errors import InputError

__all__ = ["ReportPage", "format_value", "flatten_mapping", "require_plotly",
           "PLOTLY_MISSING"]

#: Message of the error raised when plotly is not installed.
PLOTLY_MISSING = "--report needs plotly: pip install 'strapdown[report]'"

_STATUS_COLOURS = {"ok": ("#e6f4ea", "#1e7b34"), "degraded": ("#fff4e0", "#a35c00"),
                   "failed": ("#fde8e8", "#b01c1c")}

_STYLE = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0 auto;
 max-width:1150px;padding:0 12px 2em 12px;color:#222;line-height:1.45;overflow-wrap:anywhere}
h1{font-size:1.6em;border-bottom:2px solid #446;padding-bottom:.2em;margin-bottom:.2em}
h2{font-size:1.25em;margin:1.6em 0 .4em 0;color:#334}
.subtitle,.meta{color:#666;font-size:.9em;margin:.2em 0}
nav.toc{font-size:.9em;margin:.8em 0}
nav.toc a{margin-right:.9em;color:#335;display:inline-block}
.table-wrap{overflow-x:auto;max-width:100%;margin:.4em 0 1em 0;-webkit-overflow-scrolling:touch}
table{border-collapse:collapse;font-size:.88em}
th,td{border:1px solid #ccc;padding:.25em .55em;text-align:left;vertical-align:top;
 overflow-wrap:normal}
td{min-width:3em;max-width:40em}
th{background:#eef0f8;white-space:nowrap}
td.num{text-align:right;white-space:nowrap;font-variant-numeric:tabular-nums}
.caption{font-size:.88em;color:#555;margin:.2em 0 .6em 0}
.figure{width:100%;margin:.4em 0 1em 0}
.figure .plot{width:100%}
.status{border-radius:6px;padding:.6em .9em;margin:1em 0;border-left:6px solid}
.status strong{text-transform:uppercase;letter-spacing:.04em}
.status ul{margin:.3em 0 0 1.1em;padding:0}
code{background:#f3f3f6;padding:0 .2em;border-radius:3px}
@media (max-width:600px){body{padding:0 6px 2em 6px}h1{font-size:1.3em}
 th,td{padding:.2em .35em}}
"""


def require_plotly():
    """Import and return :mod:`plotly.graph_objects`.

    Raises
    ------
    InputError
        When plotly is not installed (the ``strapdown[report]`` extra).
    """
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise InputError(PLOTLY_MISSING) from None
    return go


def format_value(value: Any) -> str:
    """A table cell as text: numbers with at most six significant digits.

    ``None`` and NaN give an en dash, booleans ``yes``/``no``, integers as they
    are, floats ``%.6g`` (so ``0.1 + 0.2`` shows ``0.3``), sequences of
    scalars comma-separated, anything else ``str``.
    """
    if value is None:
        return "–"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if math.isnan(v):
            return "–"
        if math.isinf(v):
            return "∞" if v > 0 else "−∞"
        return "0" if v == 0 else f"{v:.6g}"
    if isinstance(value, (pd.Timestamp, datetime)):
        return str(value)
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)) and all(
            v is None or isinstance(v, (numbers.Number, str, np.bool_)) for v in value):
        return ", ".join(format_value(v) for v in value)
    return str(value)


def _is_number(value: Any) -> bool:
    return (isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))) \
        or (isinstance(value, (list, tuple)) and bool(value)
            and all(isinstance(v, numbers.Real) for v in value))


def flatten_mapping(mapping: Mapping[str, Any], prefix: str = "", max_items: int = 12
                    ) -> list[tuple[str, Any]]:
    """Nested dicts as ``(dotted.key, value)`` rows, in order.

    A list of dicts becomes ``key[0].sub`` ... rows for its first ``max_items``
    entries and one ``key`` row saying how many were left out; a list of
    scalars stays one value (formatted comma-separated by :func:`format_value`).
    An empty dict or list is one row with an empty value.
    """
    rows: list[tuple[str, Any]] = []
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            rows += flatten_mapping(value, name + ".", max_items) if value else [(name, "")]
        elif isinstance(value, (list, tuple)) and value and all(
                isinstance(v, Mapping) for v in value):
            for i, item in enumerate(value[:max_items]):
                rows += flatten_mapping(item, f"{name}[{i}].", max_items)
            if len(value) > max_items:
                rows.append((name, f"… {len(value) - max_items} more"))
        elif isinstance(value, (list, tuple)) and not value:
            rows.append((name, ""))
        else:
            rows.append((name, value))
    return rows


def _inline(text: str) -> str:
    """Escaped text with ``**bold**`` and ```code``` spans."""
    out = html.escape(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<strong>\1</strong>", out)


def _markdownish(text: str) -> str:
    """Blank-line separated paragraphs; a paragraph of ``- `` lines is a bullet list."""
    parts = []
    for para in (p.strip() for p in re.split(r"\n\s*\n", text)):
        if not para:
            continue
        lines = [ln.strip() for ln in para.splitlines()]
        if all(ln.startswith(("- ", "* ")) for ln in lines):
            items = "".join(f"<li>{_inline(ln[2:])}</li>" for ln in lines)
            parts.append(f"<ul>{items}</ul>")
        else:
            parts.append(f"<p>{_inline(' '.join(lines))}</p>")
    return "\n".join(parts)


def _slug(title: str, used: set[str]) -> str:
    base = re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-") or "section"
    slug, k = base, 2
    while slug in used:
        slug, k = f"{base}-{k}", k + 1
    used.add(slug)
    return slug


def _table_html(df: pd.DataFrame, max_rows: int | None) -> str:
    """A DataFrame as an escaped HTML table (columns only; numbers via :func:`format_value`)."""
    shown = df if max_rows is None or len(df) <= max_rows else df.iloc[:max_rows]
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in shown.columns)
    body = []
    for row in shown.itertuples(index=False, name=None):   # table rows, not samples
        cells = "".join(
            f'<td class="num">{html.escape(format_value(v))}</td>' if _is_number(v)
            else f"<td>{html.escape(format_value(v))}</td>" for v in row)
        body.append(f"<tr>{cells}</tr>")
    more = ""
    if len(shown) < len(df):
        more = (f'<p class="caption">first {len(shown)} of {len(df)} rows shown</p>')
    return (f'<div class="table-wrap"><table><thead><tr>{head}</tr></thead>'
            f"<tbody>{''.join(body)}</tbody></table></div>{more}")


class ReportPage:
    """An HTML report page built block by block (see the module notes).

    Parameters
    ----------
    title
        Page title and top heading.
    subtitle
        Optional line under the title.
    """

    def __init__(self, title: str, subtitle: str | None = None) -> None:
        self.title = str(title)
        self.subtitle = subtitle
        self._blocks: list[tuple[str, str | None, str]] = []   # (id, toc title, html)
        self._ids: set[str] = set()
        self.figures: list[tuple[str, Any]] = []
        self.tables: list[tuple[str, pd.DataFrame]] = []

    # ------------------------------------------------------------------ blocks
    def _section(self, title: str | None, inner: str, caption: str | None = None,
                 toc: bool = True) -> None:
        sid = _slug(title or "text", self._ids)
        head = f"<h2>{html.escape(title)}</h2>" if title else ""
        cap = f'<p class="caption">{_inline(caption)}</p>' if caption else ""
        self._blocks.append((sid, title if (title and toc) else None,
                             f'<section id="{sid}">{head}{inner}{cap}</section>'))

    def add_summary(self, mapping: Mapping[str, Any], title: str = "Summary",
                    caption: str | None = None) -> None:
        """A two-column key/value table of ``mapping`` (nested dicts flattened:
        :func:`flatten_mapping`; numbers formatted: :func:`format_value`)."""
        rows = flatten_mapping(mapping)
        df = pd.DataFrame(rows, columns=["item", "value"]) if rows else \
            pd.DataFrame({"item": [], "value": []})
        self.tables.append((title, df))
        self._section(title, _table_html(df, None), caption)

    def add_table(self, df: pd.DataFrame, title: str, caption: str | None = None,
                  index: bool = False, max_rows: int | None = 500) -> None:
        """A DataFrame as a table.

        Parameters
        ----------
        df
            The data; its index is left out unless ``index`` (then it becomes the
            first column, named by the index name or ``row``).
        title, caption
            Heading and the note under the table.
        index
            Show the index as a column.
        max_rows
            Show at most this many rows (a note says how many there were).
        """
        df = pd.DataFrame(df)
        if index:
            name = df.index.name if df.index.name is not None else "row"
            df = df.rename_axis(name).reset_index()
        self.tables.append((title, df))
        self._section(title, _table_html(df, max_rows), caption)

    def add_figure(self, fig: Any, title: str, caption: str | None = None,
                   height: int | None = None) -> None:
        """A plotly figure, responsive (full width) and zoomable (drag, scroll, modebar).

        ``height`` [px] defaults to the figure's ``layout.height`` or 420.
        """
        require_plotly()
        h = height or fig.layout.height or 420
        fig.update_layout(autosize=True, width=None, height=h)
        div = fig.to_html(full_html=False, include_plotlyjs=False, default_width="100%",
                          default_height=f"{int(h)}px",
                          config={"responsive": True, "displaylogo": False,
                                  "scrollZoom": True,
                                  "modeBarButtonsToRemove": ["sendDataToCloud"]})
        self.figures.append((title, fig))
        self._section(title, f'<div class="figure"><div class="plot">{div}</div></div>', caption)

    def add_text(self, text: str, title: str | None = None) -> None:
        """Text: escaped; blank lines separate paragraphs, ``- `` lines make a list,
        ``**bold**`` and ```code``` spans."""
        self._section(title, _markdownish(text), toc=False)

    def add_html(self, fragment: str, title: str | None = None) -> None:
        """A trusted HTML fragment (no external resources!) as it is."""
        self._section(title, fragment)

    def add_status(self, status: str, reasons: Iterable[str] = (),
                   title: str | None = None) -> None:
        """A coloured banner: ``ok`` (green), ``degraded`` (amber), ``failed`` (red)."""
        status = str(status or "unknown").lower()
        bg, fg = _STATUS_COLOURS.get(status, ("#eeeeee", "#444444"))
        items = "".join(f"<li>{_inline(str(r))}</li>" for r in reasons)
        label = html.escape(title or "run status")
        inner = (f'<div class="status status-{html.escape(status)}" role="status" '
                 f'style="background:{bg};border-color:{fg};color:{fg}">'
                 f"{label}: <strong>{html.escape(status)}</strong>"
                 + (f"<ul>{items}</ul>" if items else "") + "</div>")
        self._blocks.append((_slug("status", self._ids), None, inner))

    # ------------------------------------------------------------------ output
    def render(self) -> str:
        """The complete HTML document (plotly.js inline once if there are figures; the
        number of figures is the ``data-figures`` attribute of ``body``)."""
        script = ""
        if self.figures:
            from plotly.offline import get_plotlyjs
            script = f'<script type="text/javascript">{get_plotlyjs()}</script>'
        stamp = datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        from .. import __version__
        toc = "".join(f'<a href="#{sid}">{html.escape(t)}</a>' for sid, t, _ in self._blocks
                      if t)
        sub = f'<p class="subtitle">{html.escape(self.subtitle)}</p>' if self.subtitle else ""
        return "\n".join([
            "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
            '<meta name="viewport" content="width=device-width, initial-scale=1">',
            f"<title>{html.escape(self.title)}</title><style>{_STYLE}</style>{script}</head>",
            f'<body data-figures="{len(self.figures)}"><header>'
            f"<h1>{html.escape(self.title)}</h1>{sub}",
            f'<p class="meta">strapdown {html.escape(__version__)} · generated {stamp}</p>',
            f'<nav class="toc">{toc}</nav></header>' if toc else "</header>",
            *(b for _, _, b in self._blocks), "</body></html>", ""])

    def write(self, directory: str | os.PathLike) -> Path:
        """Write ``directory/index.html`` atomically (temporary file, then
        :func:`os.replace`), creating the directory; return its path."""
        directory = Path(directory)
        text = self.render()        # everything that can fail happens before any file
        directory.mkdir(parents=True, exist_ok=True)
        path = directory / "index.html"
        fd, tmp = tempfile.mkstemp(prefix=".index.", suffix=".html.tmp", dir=directory)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path
