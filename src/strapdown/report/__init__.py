"""Reports: self-contained HTML pages of tables and figures, and the plots they show.

:mod:`strapdown.report.html` is generic (a title, sections of text, tables
and figures -> one HTML file with the images embedded); :mod:`strapdown.report.plots`
draws the navigation plots (errors with ±3σ bounds, estimates versus truth,
the map of the path) with matplotlib's Agg backend.

The reports of the commands (``--report DIR``) are interactive and offline:
:mod:`strapdown.report.page` builds one self-contained page (plotly.js embedded
once, no network), :mod:`strapdown.report.figures` holds its plotly figures,
:mod:`strapdown.report.navigation_report` the page of ``navigate`` (map,
errors against the truth with ±3σ, σ, innovations and NIS with χ² bounds,
sensor errors, health) and :mod:`strapdown.report.command_reports` those of
``align``, ``allan``, ``calibrate`` and ``montecarlo``. They need the
``report`` extra (plotly).
"""
from .html import Section, figure_png, render_html, write_html

__all__ = ["Section", "figure_png", "render_html", "write_html"]
