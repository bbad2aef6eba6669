"""The reports in a real headless Chromium (playwright + the Debian ``chromium`` package):
they render, without console or page errors, every figure drawn (an SVG each), no network
request attempted, readable at phone width (390 px: nothing wider than the viewport).

Skipped, with the reason, when the python ``playwright`` package or /usr/bin/chromium is
absent. The report of a simulated car drive is one of the pages."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

CHROMIUM = Path("/usr/bin/chromium")
sync_api = pytest.importorskip("playwright.sync_api",
                               reason="python playwright is not installed (pip playwright)")
if not (CHROMIUM.exists() and os.access(CHROMIUM, os.X_OK)):
    pytest.skip(f"{CHROMIUM} is absent (Debian package chromium)", allow_module_level=True)

ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture(scope="module")
def pages(car_report, command_reports):
    out = {"car_drive": car_report}
    out.update({k: v[0] for k, v in command_reports.items()})
    return out


def _open(browser, path: Path, width: int):
    """Load a page with every non-file request blocked; return (page, problems, requests)."""
    ctx = browser.new_context(viewport={"width": width, "height": 900})
    blocked, problems = [], []

    def route(r):
        if r.request.url.startswith("file://"):
            r.continue_()
        else:
            blocked.append(r.request.url)
            r.abort()
    ctx.route("**/*", route)
    page = ctx.new_page()
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.goto(path.resolve().as_uri(), wait_until="load")
    n = int(page.get_attribute("body", "data-figures"))
    page.wait_for_function(f"document.querySelectorAll('.js-plotly-plot .main-svg').length "
                           f">= {n}", timeout=20_000)
    return ctx, page, n, problems, blocked


# the navigation page of the simulated car drive stands for the navigation reports
NAMES = ["car_drive", "align_analytic", "align_fine", "allan",
         "calibrate", "multi_position", "montecarlo"]


@pytest.mark.parametrize("name", NAMES)
def test_report_renders_in_chromium(browser, pages, name):
    """Desktop width: every figure drawn, no errors, no request; then the same page at
    390 px: no horizontal page scroll (one load per page: parsing plotly.js dominates)."""
    ctx, page, n, problems, blocked = _open(browser, pages[name], 1200)
    try:
        assert n >= 1
        assert page.locator(".js-plotly-plot").count() == n
        assert page.locator(".plotly-graph-div").count() == n
        no_svg = page.evaluate("Array.from(document.querySelectorAll('.js-plotly-plot'))"
                               ".filter(d => !d.querySelector('svg.main-svg')).length")
        assert no_svg == 0
        drawn = page.evaluate("Array.from(document.querySelectorAll('.js-plotly-plot'))"
                              ".filter(d => d.getBoundingClientRect().height > 100 && "
                              "d.getBoundingClientRect().width > 300).length")
        assert drawn == n
        page.set_viewport_size({"width": 390, "height": 800})
        # the responsive figures follow the window: wait until every one fits
        page.wait_for_function("Array.from(document.querySelectorAll('svg.main-svg'))"
                               ".every(s => s.getBoundingClientRect().right <= 391)",
                               timeout=10_000)
        widths = page.evaluate("[document.body.scrollWidth, "
                               "document.documentElement.scrollWidth, window.innerWidth]")
        assert widths[2] == 390
        assert widths[0] <= 391 and widths[1] <= 391, widths
        assert problems == []
        assert blocked == []
    finally:
        ctx.close()


def test_car_drive_report_content(pages):
    text = pages["car_drive"].read_text(encoding="utf-8")
    for title in ("Path", "Position error", "Attitude error", "Filter σ",
                  "Innovations: gnss_pos", "Innovations: gnss_vel", "Estimated sensor errors"):
        assert f"<h2>{title}</h2>" in text, title
    assert (pages["car_drive"].parent / "sensor_errors.csv").exists()
