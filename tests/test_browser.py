"""The docs site and the run explorer in a real browser (headless Chromium, marker
``browser``): no console error, nothing fetched from the network, Mermaid drew its SVGs,
the explorer's figures exist and its cursor moves. Screenshots go to the test's folder."""

from __future__ import annotations

import functools
import http.server
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from tests.browser_support import (
    browser_or_skip,
    chromium,
    console_errors,
    file_url,
    requested_urls,
    wait_for,
)
from tests.support import ROOT

pytestmark = pytest.mark.browser

BOKEH = "Bokeh.documents[0]"


def _offline(urls: list[str], allowed: tuple[str, ...]) -> list[str]:
    """The requests that left the page's own origin (chrome:// is the browser's own)."""
    return [u for u in urls if not u.startswith(allowed) and not u.startswith("chrome")]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    browser_or_skip()
    if shutil.which("mkdocs") is None and not _has_module("mkdocs"):
        pytest.skip("mkdocs is not installed (pip install -e '.[docs]')")
    target = tmp_path_factory.mktemp("site")
    built = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(target)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert built.returncode == 0, built.stderr
    return target


def _has_module(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


@pytest.fixture(scope="module")
def served(site):
    """The built site on a loopback port, as ``mkdocs serve`` would give it."""
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    handler.log_message = lambda *a: None
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


def test_docs_site_draws_mermaid_offline_without_console_errors(served, tmp_path):
    with chromium() as driver:
        driver.get(f"{served}/models.html")
        drawn = wait_for(
            driver,
            "const svgs = [...document.querySelectorAll('div.mermaid')]"
            ".map(d => d.shadowRoot && d.shadowRoot.querySelector('svg'));"
            "return svgs.length && svgs.every(Boolean) ? svgs.length : 0;",
        )
        driver.save_screenshot(str(tmp_path / "models.png"))
        assert drawn >= 8  # one diagram per bundled graph
        assert console_errors(driver) == []
        for page in ("index.html", "blocks.html", "api.html", "reproduction/exp1.html"):
            driver.get(f"{served}/{page}")
            wait_for(driver, "return document.readyState === 'complete'")
            assert console_errors(driver) == [], page
        driver.save_screenshot(str(tmp_path / "exp1.png"))
        assert _offline(requested_urls(driver), (served, "data:", "blob:")) == []


def test_docs_link_into_the_repository_opens_the_file_page(served):
    with chromium() as driver:
        driver.get(f"{served}/reproduction/exp1.html")
        link = driver.find_element("css selector", "a[href*='repo/graphs/exp1_reflex']")
        link.click()
        wait_for(driver, "return document.readyState === 'complete'")
        assert "matrix:" in driver.find_element("css selector", "article").text


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Path:
    browser_or_skip()
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.run import RunSettings, run_graph

    out = tmp_path_factory.mktemp("run") / "e2"
    run = assemble("exp2-no-schemes")
    run.spec.metrics["window"] = 500
    result = run_graph(run, RunSettings(steps=1200, out=out, progress=False))
    assert result.status == "completed"
    return out / "report.html"


def test_report_opens_offline_and_its_cursor_shows_another_step(report, tmp_path):
    with chromium() as driver:
        driver.get(file_url(report))
        wait_for(driver, f"return window.Bokeh && Bokeh.documents.length && {BOKEH}.is_idle")
        driver.save_screenshot(str(tmp_path / "report.png"))
        assert console_errors(driver) == []
        assert _offline(requested_urls(driver), ("file:", "data:", "blob:")) == []
        names = driver.execute_script(
            f"return {BOKEH}.all_models ? [...{BOKEH}.all_models].map(m => m.name) : []"
        )
        assert "map" in names and any(str(n).startswith("curve_") for n in names)
        assert any(str(n).startswith("trace_") for n in names)
        canvases = driver.execute_script(
            EVERY_ELEMENT
            + "return all(document).filter(e => e.tagName === 'CANVAS' && e.width > 0).length"
        )
        assert canvases > 3  # the figures were drawn
        panel = f"{BOKEH}.get_model_by_name('cursor_panel').text"
        assert "step 0<" in driver.execute_script(f"return {panel}")  # the range's start
        driver.execute_script(f"{BOKEH}.get_model_by_name('cursor').value = 700")
        shown = wait_for(driver, f"return {panel}.includes('step 700') && {panel}")
        assert "focus.goal" in shown and "supervisor.x" in shown
        pose = driver.execute_script(f"return {BOKEH}.get_model_by_name('pose').data.x[0]")
        trace = driver.execute_script(
            f"return {BOKEH}.get_model_by_name('trace').data['supervisor.x'][700]"
        )
        assert pose == pytest.approx(trace)
        driver.save_screenshot(str(tmp_path / "report-step-700.png"))
        driver.execute_script(f"{BOKEH}.get_model_by_name('cursor').value = 1100")
        assert wait_for(driver, EVERY_ELEMENT + SLIDER_VALUE) == "1,100"  # as the panel writes it
        assert console_errors(driver) == []


EVERY_ELEMENT = """
const all = (root) => [...root.querySelectorAll('*')].flatMap(
  e => e.shadowRoot ? [e, ...all(e.shadowRoot)] : [e]);
"""  # Bokeh draws inside shadow roots: the page's elements and theirs
SLIDER_VALUE = """
const value = all(document).find(e => e.classList && e.classList.contains('bk-slider-value'));
const text = value ? value.textContent.trim() : '';
return text.replaceAll(',', '') === '1100' && text;  // once it shows the new step
"""


LABEL_SIZES = """
const sizes = [];
for (const d of document.querySelectorAll('div.mermaid')) {
  const svg = d.shadowRoot && d.shadowRoot.querySelector('svg');
  if (!svg) continue;
  const box = svg.viewBox.baseVal;
  const scale = box && box.width ? svg.getBoundingClientRect().width / box.width : 1;
  for (const label of svg.querySelectorAll('.nodeLabel, .edgeLabel, text')) {
    if (label.textContent.trim()) sizes.push(parseFloat(getComputedStyle(label).fontSize) * scale);
  }
}
return sizes;
"""
DRAWN = (
    "const svgs = [...document.querySelectorAll('div.mermaid')]"
    ".map(d => d.shadowRoot && d.shadowRoot.querySelector('svg'));"
    "return svgs.length && svgs.every(Boolean) ? svgs.length : 0;"
)


def test_model_diagrams_read_at_11_px_or_more_at_a_1280_px_window(served, tmp_path):
    with chromium() as driver:
        driver.set_window_size(1280, 1000)
        for page in ("models.html", "models/exp2.html"):
            driver.get(f"{served}/{page}")
            wait_for(driver, DRAWN, timeout=60)
            sizes = driver.execute_script(LABEL_SIZES)
            assert sizes and min(sizes) >= 11, (page, min(sizes))
        driver.save_screenshot(str(tmp_path / "exp2-whole.png"))
        assert console_errors(driver) == []


CODE_WIDER_THAN_SHOWN = """
return [...document.querySelectorAll('article pre > code')]
  .filter(c => c.scrollWidth > c.clientWidth + 1)
  .map(c => c.textContent.slice(0, 60));
"""


def test_no_code_block_is_cut_off_at_the_column(served):
    pages = ["index.html", "graphs.html", "write-a-block.html", "worlds.html", "sweeps.html"]
    pages += ["write-a-backend.html", "robots.html", "explorer.html", "guarantees.html"]
    with chromium() as driver:
        driver.set_window_size(1280, 1000)
        for page in pages:
            driver.get(f"{served}/{page}")
            wait_for(driver, "return document.readyState === 'complete'")
            assert driver.execute_script(CODE_WIDER_THAN_SHOWN) == [], page


def test_from_disk_the_site_says_search_needs_a_server(site):
    with chromium() as driver:
        driver.get(file_url(site / "index.html"))
        wait_for(driver, "return document.readyState === 'complete'")
        note = wait_for(
            driver, "const n = document.querySelector('.af-file-note'); return n && n.textContent"
        )
        assert "mkdocs serve" in note


LEGENDS = """
const found = [];
const walk = (view) => {
  if (!view) return;
  if (view.model && view.model.type === 'Legend') found.push(view);
  for (const child of (view.child_views || [])) walk(child);
  if (view.renderer_views) for (const child of view.renderer_views.values()) walk(child);
};
for (const view of Object.values(Bokeh.index)) walk(view);
return found.map(v => [v.parent.model.name, v.model.items.length,
                      [v.bbox.left, v.bbox.right, v.parent.bbox.width],
                      [v.bbox.top, v.bbox.bottom, v.parent.bbox.height]]);
"""


@pytest.fixture(scope="module")
def busy_report(tmp_path_factory) -> Path:
    """exp2 for 2,500 steps: long enough for four kinds of event on its map."""
    browser_or_skip()
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.run import RunSettings, run_graph

    out = tmp_path_factory.mktemp("run") / "busy"
    result = run_graph(assemble("exp2"), RunSettings(steps=2500, out=out, progress=False))
    assert result.status == "completed"
    return out / "report.html"


def test_every_legend_entry_of_the_explorer_is_inside_its_figure(busy_report):
    with chromium() as driver:
        driver.set_window_size(1280, 1000)
        driver.get(file_url(busy_report))
        wait_for(driver, f"return window.Bokeh && Bokeh.documents.length && {BOKEH}.is_idle")
        legends = driver.execute_script(LEGENDS)
        assert len(legends) >= 3
        by_figure = {name: entries for name, entries, _, _ in legends}
        assert by_figure["map"] >= 4  # the events below the map, more than fit in a row
        for name, entries, (left, right, width), (top, bottom, height) in legends:
            assert entries and 0 <= left and right <= width, (name, left, right, width)
            assert 0 <= top and bottom <= height, (name, top, bottom, height)


def test_the_explorers_count_figures_are_drawn_from_zero(report):
    with chromium() as driver:
        driver.get(file_url(report))
        wait_for(driver, f"return window.Bokeh && Bokeh.documents.length && {BOKEH}.is_idle")
        y = f"{BOKEH}.get_model_by_name('curve_contacts').y_range"
        start, end = driver.execute_script(f"return [{y}.start, {y}.end]")
        assert start == 0 and end >= 1, (start, end)  # counts: never below zero
        goals = f"{BOKEH}.get_model_by_name('curve_goals').y_range.start"
        assert driver.execute_script(f"return {goals}") < 0  # shares: padded both ways


SPANS = """
const fig = Bokeh.documents[0].get_model_by_name('curve_other_columns');
const span = (shown) => {
  const ys = fig.renderers.filter(r => r.visible === shown)
    .flatMap(r => Array.from(r.data_source.data.y));
  return [Math.min(...ys), Math.max(...ys)];
};
return [[fig.y_range.start, fig.y_range.end], span(true), span(false)];
"""


def test_the_explorers_other_columns_are_scaled_to_the_series_shown(report):
    """Its y axis was scaled to every series, hidden ones too: the shown ones sat in a strip."""
    with chromium() as driver:
        driver.get(file_url(report))
        wait_for(driver, f"return window.Bokeh && Bokeh.documents.length && {BOKEH}.is_idle")
        (start, end), (low, high), (hidden_low, _) = driver.execute_script(SPANS)
        pad = (high - low) * 0.2
        assert low - pad <= start <= low and high <= end <= high + pad, (start, end, low, high)
        assert hidden_low < start  # a hidden series below: the axis does not reach for it
        lowest = (
            f"const fig = {BOKEH}.get_model_by_name('curve_other_columns');"
            "const lowest = (r) => Math.min(...Array.from(r.data_source.data.y));"
            "const hidden = fig.renderers.filter(r => !r.visible);"
            "hidden.sort((a, b) => lowest(a) - lowest(b));"
            "hidden[0].visible = true;"
        )
        driver.execute_script(lowest)  # as a click on its legend entry shows it
        moved = f"const y = {BOKEH}.get_model_by_name('curve_other_columns').y_range;"
        moved += f"return y.start <= {hidden_low} && [y.start];"
        assert wait_for(driver, moved)[0] <= hidden_low
        assert console_errors(driver) == []


TICK_LABELS = """
const found = {};
const walk = (view, fig) => {
  if (!view) return;
  if (view.model && view.model.type === 'Figure') fig = view.model.name;
  if (view.model && view.model.type === 'LinearAxis' && view.tick_coords) {
    const ticks = view.tick_coords.major[view.dimension];
    (found[fig] = found[fig] || []).push(...view.model.formatter.doFormat(ticks, view));
  }
  for (const child of (view.child_views || [])) walk(child, fig);
  if (view.renderer_views) for (const child of view.renderer_views.values()) walk(child, fig);
};
for (const view of Object.values(Bokeh.index)) walk(view, null);
return found;
"""


def test_a_million_steps_read_as_steps_on_the_sweep_page(tmp_path):
    browser_or_skip()
    import pandas as pd

    from appraisal_flow.reports.sweep_page import write_sweep_page

    starts = range(0, 1_000_000, 100_000)
    windows = pd.concat(
        pd.DataFrame(
            {
                "variant": "a",
                "member": member,
                "window": range(10),
                "step_start": starts,
                "step_end": [s + 100_000 for s in starts],
                "hits": 3,
            }
        )
        for member in ("m0", "m1")
    )
    summary = pd.DataFrame({"member": ["m0", "m1"], "variant": "a", "seed": [0, 1]})
    summary = summary.assign(status="completed", steps_done=1_000_000)
    info = {"metrics": {"columns": {"hits": {"agg": "onsets"}}, "summary": ["hits"]}}
    page = write_sweep_page(tmp_path, summary, windows, info)
    with chromium() as driver:
        driver.get(file_url(page))
        wait_for(driver, f"return window.Bokeh && Bokeh.documents.length && {BOKEH}.is_idle")
        steps = driver.execute_script(TICK_LABELS)["band_hits"]
    assert "1,000,000" in steps and "200,000" in steps, steps  # not 1.000e+6
    assert not any("e+" in label for label in steps), steps


def test_the_explorer_picture_of_the_docs_is_made_by_its_script(tmp_path):
    browser_or_skip()
    import importlib.util

    found = importlib.util.spec_from_file_location("pic", ROOT / "docs" / "explorer_picture.py")
    script = importlib.util.module_from_spec(found)
    found.loader.exec_module(script)
    from matplotlib.image import imread

    picture = imread(script.make_picture(tmp_path / "explorer.png", steps=300))
    assert picture.shape[1] == 1280 and picture.shape[0] > 1000
    assert (ROOT / "docs" / "img" / "explorer.png").is_file()
