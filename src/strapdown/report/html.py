"""One self-contained HTML report: title, sections of text, tables (DataFrames) and figures.

Figures are embedded as base64 PNG (``data:`` URIs), so the file can be
mailed or archived alone; no script, no external style sheet. Text is
escaped; tables are rendered by :meth:`pandas.DataFrame.to_html` (escaped).

Example::

    from strapdown.report import Section, write_html
    write_html("report.html", "Run 1", [Section("Metrics", tables=[("summary", df)]),
                                         Section("Plots", figures=[("errors", fig)])])
"""
from __future__ import annotations

import base64
import html
import io
import os
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Sequence

import pandas as pd

__all__ = ["Section", "figure_png", "render_html", "write_html"]

_STYLE = """
body { font-family: sans-serif; margin: 2em auto; max-width: 1100px; color: #222; }
h1 { border-bottom: 2px solid #446; padding-bottom: .2em; }
h2 { margin-top: 1.6em; color: #334; }
table { border-collapse: collapse; margin: .6em 0 1.2em 0; font-size: 90%; }
th, td { border: 1px solid #bbb; padding: .25em .6em; text-align: right; }
th { background: #eef; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: .3em 0; }
figure { margin: 1em 0; }
figcaption { font-size: 90%; color: #555; }
img { max-width: 100%; }
.meta { color: #666; font-size: 85%; }
"""


@dataclass
class Section:
    """A part of a report.

    Parameters
    ----------
    title
        Heading of the section.
    text
        Paragraphs (plain text; escaped, blank-line separated paragraphs kept).
    tables
        ``(caption, DataFrame)`` pairs, rendered in order.
    figures
        ``(caption, figure)`` pairs; a figure is a matplotlib ``Figure`` or
        PNG bytes.
    """

    title: str
    text: str = ""
    tables: Sequence[tuple[str, pd.DataFrame]] = field(default_factory=list)
    figures: Sequence[tuple[str, Any]] = field(default_factory=list)


def figure_png(fig: Any, dpi: int = 100) -> bytes:
    """PNG bytes of a matplotlib figure (or the bytes themselves if already PNG)."""
    if isinstance(fig, (bytes, bytearray)):
        return bytes(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def _paragraphs(text: str) -> str:
    parts = [p.strip() for p in text.split("\n\n") if p.strip()]
    return "\n".join(f"<p>{html.escape(p)}</p>" for p in parts)


def _table(caption: str, df: pd.DataFrame) -> str:
    body = df.to_html(escape=True, border=0, na_rep="",
                      float_format=lambda v: f"{v:.6g}")
    # pandas emits no caption element; add it inside the table tag
    return body.replace(">", f"><caption>{html.escape(caption)}</caption>", 1)


def render_html(title: str, sections: Sequence[Section],
                meta: dict[str, Any] | None = None) -> str:
    """The report as an HTML string.

    Parameters
    ----------
    title
        Page title and top heading.
    sections
        :class:`Section` objects, in order.
    meta
        Key/value pairs shown under the title (e.g. software version, seed);
        the generation time (UTC) is added.

    Returns
    -------
    str
        A complete HTML5 document with every image embedded.
    """
    meta = dict(meta or {})
    meta.setdefault("generated", datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"))
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>",
           f"<h1>{html.escape(title)}</h1>",
           '<p class="meta">' + " &middot; ".join(
               f"{html.escape(str(k))}: {html.escape(str(v))}" for k, v in meta.items()) + "</p>"]
    for sec in sections:
        out.append(f"<section><h2>{html.escape(sec.title)}</h2>")
        if sec.text:
            out.append(_paragraphs(sec.text))
        for caption, df in sec.tables:
            out.append(_table(caption, df))
        for caption, fig in sec.figures:
            data = base64.b64encode(figure_png(fig)).decode("ascii")
            cap = html.escape(caption)
            out.append(f'<figure><img alt="{cap}" src="data:image/png;base64,{data}">'
                       f"<figcaption>{cap}</figcaption></figure>")
        out.append("</section>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def write_html(path: str | os.PathLike, title: str, sections: Sequence[Section],
               meta: dict[str, Any] | None = None) -> Path:
    """Write :func:`render_html` to ``path`` atomically (temporary file, then rename).

    Returns
    -------
    Path
        The file written.
    """
    path = Path(path)
    text = render_html(title, sections, meta)
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
