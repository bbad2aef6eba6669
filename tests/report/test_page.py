"""ReportPage: self-contained HTML (no external resource, one plotly.js), tables without
index columns, formatted numbers, escaping, atomic writes."""
from __future__ import annotations

import math
import re
from html.parser import HTMLParser

import numpy as np
import pandas as pd
import pytest

from strapdown.errors import InputError
from strapdown.report.page import ReportPage, flatten_mapping, format_value

go = pytest.importorskip("plotly.graph_objects")


class _Collector(HTMLParser):
    """Attributes of every tag, the header cells of every table, and the text outside
    scripts."""

    def __init__(self):
        super().__init__()
        self.attrs, self.tags, self.headers, self.text = [], [], [], []
        self._in_script = self._in_th = False

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.attrs += [(tag, k, v or "") for k, v in attrs]
        self._in_script = tag == "script"
        if tag == "thead":
            self.headers.append([])
        self._in_th = tag == "th"

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = False
        if tag == "th":
            self._in_th = False

    def handle_data(self, data):
        if self._in_th:
            self.headers[-1].append(data)
        if not self._in_script:
            self.text.append(data)


def _parse(text: str) -> _Collector:
    c = _Collector()
    c.feed(text)
    return c


def _figure(n=10):
    return go.Figure(go.Scatter(x=np.arange(n), y=np.arange(n) ** 2, name="y"))


def _page():
    page = ReportPage("Test <report>", subtitle="sub & title")
    page.add_status("degraded", ["gnss_pos: 12% rejected"])
    page.add_summary({"x": 0.1 + 0.2, "big": 1234567.891, "tiny": 1.23456789e-7,
                      "nested": {"a": {"b": 1}}, "flag": True, "missing": math.nan,
                      "list": [1.0 / 3.0, 2], "events": [{"t": 1.5, "aid": "baro"}]})
    page.add_table(pd.DataFrame({"a": [1.0 / 3.0, 2.0], "b": ["p", "q"]}), "Plain table")
    page.add_figure(_figure(), "First figure", caption="zoom me")
    page.add_figure(_figure(20), "Second figure")
    page.add_text("<script>alert(1)</script> with **bold** and `code`\n\n- one\n- two")
    return page


def test_self_contained_one_plotly_js(tmp_path):
    from plotly.offline import get_plotlyjs

    path = _page().write(tmp_path / "r")
    text = path.read_text(encoding="utf-8")
    c = _parse(text)
    links = [(t, k, v) for t, k, v in c.attrs if k in ("src", "href")]
    assert all(not re.match(r"\s*(https?:)?//", v) for _, _, v in links), links
    assert all(v.startswith("#") for _, _, v in links)     # only the contents links
    assert "link" not in c.tags and "iframe" not in c.tags
    assert not any(k == "src" for t, k, v in c.attrs if t == "script")
    assert text.count(get_plotlyjs()[:300]) == 1
    assert text.count('class="plotly-graph-div"') == 2
    assert 'data-figures="2"' in text
    assert 'name="viewport"' in text and "width=device-width" in text
    assert "cdn" not in " ".join(v for _, _, v in c.attrs).lower()


def test_tables_have_no_index_column_and_numbers_are_formatted(tmp_path):
    page = _page()
    page.add_table(pd.DataFrame({"v": [1.0]}, index=pd.Index([7])), "With index", index=True)
    text = page.write(tmp_path).read_text(encoding="utf-8")
    c = _parse(text)
    heads = c.headers
    assert heads[0] == ["item", "value"]
    assert heads[1] == ["a", "b"]
    assert heads[2] == ["row", "v"]
    assert not any(h.strip() == "" or "Unnamed" in h for row in heads for h in row)
    body = " ".join(c.text)
    for cell in ("0.3", "1.23457e+06", "1.23457e-07", "nested.a.b", "yes", "–",
                 "0.333333, 2", "events[0].aid", "baro"):
        assert cell in body, cell
    assert not re.search(r"\d\.\d{9,}", body)       # no 17-digit floats anywhere visible


def test_escaping_text_and_status(tmp_path):
    text = _page().write(tmp_path).read_text(encoding="utf-8")
    assert "<script>alert(1)</script>" not in text
    assert "&lt;script&gt;alert(1)&lt;/script&gt;" in text
    assert "<strong>bold</strong>" in text and "<code>code</code>" in text
    assert "<li>one</li><li>two</li>" in text
    assert 'class="status status-degraded"' in text and "gnss_pos: 12% rejected" in text
    assert "<title>Test &lt;report&gt;</title>" in text


def test_write_is_atomic_and_creates_the_directory(tmp_path, monkeypatch):
    target = tmp_path / "a" / "b"
    path = ReportPage("one").write(target)
    assert path == target / "index.html" and path.exists()
    assert "one" in path.read_text()
    ReportPage("two").write(target)                       # overwrite
    assert "two" in path.read_text()
    page = ReportPage("three")

    def boom(*a, **k):
        raise RuntimeError("disk full")
    monkeypatch.setattr("strapdown.report.page.os.replace", boom)
    with pytest.raises(RuntimeError):
        page.write(target)
    assert "two" in path.read_text()                      # the old page is untouched
    assert sorted(p.name for p in target.iterdir()) == ["index.html"]


def test_page_without_figures_has_no_script(tmp_path):
    page = ReportPage("plain")
    page.add_table(pd.DataFrame({"x": [1]}), "t")
    assert "<script" not in page.write(tmp_path).read_text()


def test_missing_plotly_is_an_input_error(monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "plotly.graph_objects", None)
    with pytest.raises(InputError, match=r"--report needs plotly: pip install "
                                         r"'strapdown\[report\]'"):
        ReportPage("x").add_figure(None, "f")


def test_format_value_and_flatten():
    assert format_value(0.1 + 0.2) == "0.3"
    assert format_value(np.float64(2.0)) == "2"
    assert format_value(np.int64(3)) == "3"
    assert format_value(None) == "–" and format_value(float("nan")) == "–"
    assert format_value(np.bool_(False)) == "no"
    assert format_value(np.array([1.5, 2.25])) == "1.5, 2.25"
    rows = flatten_mapping({"a": {"b": {}, "c": [1, 2]}, "d": [{"e": i} for i in range(15)]},
                           max_items=3)
    assert rows[:2] == [("a.b", ""), ("a.c", [1, 2])]
    assert ("d[2].e", 2) in rows and ("d", "… 12 more") in rows
