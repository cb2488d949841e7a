"""A sweep's page: ``report.html`` of a sweep directory, its variants' curves over seeds
and its members, each with a link to its own page."""

from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Any

import pandas as pd

from appraisal_flow import rundir
from appraisal_flow.reports.explorer_figures import CSS, LEGEND_ROW, LEGEND_TOP, WIDTH, step_figure
from appraisal_flow.reports.metrics import label_of
from appraisal_flow.reports.palette import (
    BAND_ALPHA,
    series_colour,
)
from appraisal_flow.reports.plots import (
    counts_only,
)


def write_sweep_page(
    out: Path, summary: pd.DataFrame, windows: pd.DataFrame, info: dict, band: str = "sd"
) -> Path:
    """``out/report.html``: per metric, each variant's mean over seeds and its band, linked
    on one step axis, and the members with their final values and a link to each one's
    page. ``windows`` are the completed members' windows; ``info`` one member's run.json."""
    from bokeh.embed import file_html
    from bokeh.layouts import column
    from bokeh.models import ColumnDataSource, Div, HoverTool, Legend, Range1d
    from bokeh.resources import INLINE

    from appraisal_flow.reports.bands import BANDS, band_edges, band_table, floor_of

    metrics = info.get("metrics") or {}
    plots = [
        p for p in (metrics.get("plots") or {}).values() if p.get("kind", "window") == "window"
    ]
    names = [c for p in plots for c in p["columns"]] + list(metrics.get("summary") or [])
    names = [c for c in dict.fromkeys(names) if c in windows] or [
        c for c in windows.columns if c.startswith(("hit", "contact"))
    ]
    drawn = windows
    x_range = Range1d(0, float(windows["step_end"].max()) if len(windows) else 1.0)
    figures = []
    for name in names:
        table = band_table(drawn, name)
        floor = floor_of(drawn, name)
        fig = step_figure(
            height=240,
            width=WIDTH,
            x_range=x_range,
            title=f"{label_of(name, metrics)}: mean over seeds, band {BANDS[band]}",
            x_axis_label="step",
            tools="xpan,xwheel_zoom,box_zoom,reset,save",
            sizing_mode="stretch_width",
            name=f"band_{name}",
        )
        if counts_only(metrics, [name], [drawn[name]]):
            fig.y_range.start = 0  # a count is never negative; the end still follows the data
        items = []
        for k, (variant, rows) in enumerate(table.groupby("variant", sort=False)):
            x = (rows["step_start"] + rows["step_end"]) / 2
            low, high = band_edges(rows, band, floor)
            src = ColumnDataSource({"x": x.to_numpy(), "y": rows["mean"].to_numpy()})
            colour = series_colour(k)
            area = fig.varea(
                x=x.to_numpy(),
                y1=low.to_numpy(),
                y2=high.to_numpy(),
                color=colour,
                alpha=BAND_ALPHA,
            )
            line = fig.line("x", "y", source=src, color=colour, line_width=1.5)
            items.append((f"{variant} (n={rows['count'].max()})", [line, area]))
        fig.add_layout(
            Legend(items=items, click_policy="hide", label_text_font_size="9pt"), "right"
        )
        fig.height = max(fig.height, LEGEND_TOP + LEGEND_ROW * len(items))  # every entry shows
        fig.add_tools(HoverTool(tooltips=[("step", "@x{0,0}"), ("mean", "@y{0.[000]}")]))
        figures.append(fig)
    shown = ["member", "variant", "seed", "status", "steps_done"]
    shown += [f"final_{c}" for c in names if f"final_{c}" in summary]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in [*shown, "page"])
    body = ""
    for _, row in summary.iterrows():
        page = out / rundir.RUNS / str(row["member"]) / rundir.REPORT
        link = (
            f"<a href='runs/{html.escape(str(row['member']))}/report.html'>report</a>"
            if page.is_file()
            else "none"
        )
        cells = "".join(f"<td>{html.escape(_fmt(row[c]))}</td>" for c in shown)
        body += f"<tr>{cells}<td>{link}</td></tr>"
    counts = ", ".join(f"{n} {s}" for s, n in summary["status"].value_counts().items())
    stamp = ", ".join(f"{k} {v}" for k, v in (info.get("versions") or {}).items())
    text = (
        f"{CSS}<div class='af'><h1>{html.escape(out.name)}: a sweep of "
        f"{html.escape(str(info.get('graph')))}</h1><p>{len(summary)} members ({counts}); "
        f"curves over the completed members. Code: {html.escape(stamp)}.</p>"
        f"<table class='af-trace'><tr>{head}</tr>{body}</table></div>"
    )
    document = column(Div(text=text, sizing_mode="stretch_width", name="members"), *figures)
    target = out / rundir.REPORT
    rundir.write_text(target, file_html(document, INLINE, title=f"{out.name}: sweep report"))
    return target


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:g}"
    return str(value)
