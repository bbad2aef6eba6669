"""Reports: self-contained HTML pages of tables and figures, and the plots they show.

:mod:`strapdown.report.html` is generic (a title, sections of text, tables
and figures -> one HTML file with the images embedded); :mod:`strapdown.report.plots`
draws the navigation plots (errors with ±3σ bounds, estimates versus truth,
the map of the path) with matplotlib's Agg backend.
"""
from .html import Section, figure_png, render_html, write_html

__all__ = ["Section", "figure_png", "render_html", "write_html"]
