"""The run explorer's figures (Bokeh): the metric curves, the trace's timelines, the map
with the path, the driver against the model in the shadow, and the cursor that moves
through them all; and the page's styles, from the package's ``static/`` files."""

from __future__ import annotations

import base64
import html
import io
import math
from importlib.resources import files
from typing import Any

import numpy as np
import pandas as pd

from appraisal_flow import rundir
from appraisal_flow.core.environment import POSE, SUPERVISOR
from appraisal_flow.reports.maps import draw_map
from appraisal_flow.reports.metrics import label_of, partial_note
from appraisal_flow.reports.palette import (
    BOKEH_MARKERS,
    PATH,
    event_style,
    series_colour,
    value_colour,
)
from appraisal_flow.reports.plots import (
    DEFAULT_TRAJECTORY,
    counts_only,
    default_trajectory,
    window_axis_label,
)
from appraisal_flow.rundir import RunView

PANEL_WIDTH = 620  # px of the cursor's panel beside the map: its table scrolls inside it
LEGEND_ROW, LEGEND_TOP = 22, 70  # px per legend entry, and the figure's title and axis
OVERVIEW_POINTS = 20_000  # points of the whole run's path on the map
AROUND = 2  # steps shown either side of the cursor (the table fits beside the map)
WIDTH = 900
# steps as a reader writes them (40,000; 1,000,000), never Bokeh's default 4.000e+4, which
# it switches to from 100,000 on; a fraction (a zoom between two steps) keeps two decimals
STEP_TICKS = "0,0.[00]"


def static(name: str) -> str:
    """A file of the reports' ``static/`` folder (the page's styles and scripts), as text."""
    return (files(__package__) / "static" / name).read_text(encoding="utf-8")


# styles of the page's text (Bokeh draws each Div in its own shadow root: each carries them)
CSS = "<style>\n" + static("explorer.css") + "</style>"
TAP_JS = static("tap.js")  # a click on a figure moves the cursor there
PANEL_JS = static("cursor.js")  # the cursor moved: the pose, the lines, the table


class Cursor:
    """The time cursor: a slider over the trace range, a line on every figure, and the
    panel of values; all moved by one CustomJS."""

    def __init__(self, start: int, stop: int, dt: float):
        from bokeh.models import Slider

        self.start, self.stop, self.dt = start, stop, dt
        self.slider = Slider(
            start=start,
            end=max(stop - 1, start + 1),
            value=start,  # the range's start: the reader moves forward through it
            step=1,
            format="0,0",  # 190,000, as the panel and the axes write steps
            title="step",
            name="cursor",
            sizing_mode="stretch_width",
        )
        self.spans: list[Any] = []

    def mark(self, fig) -> None:
        """A cursor line on ``fig``; a click on it moves the cursor."""
        from bokeh.models import CustomJS, Span

        span = Span(location=self.start, dimension="height", line_color="black", line_dash="dotted")
        fig.add_layout(span)
        self.spans.append(span)
        fig.js_on_event(
            "tap",
            CustomJS(
                args={"slider": self.slider},
                code=TAP_JS,
            ),
        )

    def panel(self, data: dict, labels: dict, has_pose: bool, map_view):
        from bokeh.layouts import column
        from bokeh.models import ColumnDataSource, CustomJS, Div

        names = sorted(data, key=lambda c: (c.startswith(f"{SUPERVISOR}."), c))
        source = ColumnDataSource({k: data[k] for k in names}, name="trace")
        div = Div(text="", name="cursor_panel", width=PANEL_WIDTH)
        pose = map_view[1] if map_view else ColumnDataSource({"x": [], "y": [], "angle": []})
        code = PANEL_JS
        callback = CustomJS(
            args={
                "slider": self.slider,
                "source": source,
                "div": div,
                "spans": self.spans,
                "pose": pose,
                "first": self.start,
                "dt": self.dt,
                "labels": labels,
                "around": AROUND,
                "has_pose": has_pose,
                "pose_columns": [t.column for t in POSE],
                "css": CSS,
                "width": PANEL_WIDTH,
            },
            code=code,
        )
        self.slider.js_on_change("value", callback)
        self.ready = callback
        return column(self.slider, div, width=PANEL_WIDTH)


# -- figures ----------------------------------------------------------------------------------


def step_figure(**options):
    """A Bokeh figure whose x axis is the step, its ticks written ``STEP_TICKS``."""
    from bokeh.models import NumeralTickFormatter
    from bokeh.plotting import figure

    fig = figure(**options)
    fig.xaxis.formatter = NumeralTickFormatter(format=STEP_TICKS)
    return fig


def curve_figures(table: pd.DataFrame, metrics: dict, steps: int, cursor: Cursor) -> list:
    """One figure per window plot, and one of the other columns (hidden until clicked in
    the legend), all on one shared step axis; each y axis spans the series shown."""
    from bokeh.models import ColumnDataSource, HoverTool, Legend, Range1d

    if not len(table):
        return []
    if "window" not in metrics:  # a run from before run.json kept its metrics
        metrics = {
            **metrics,
            "window": int(table["step_end"].iloc[0] - table["step_start"].iloc[0]),
        }
    window = int(metrics["window"])
    note = partial_note(table, window)
    partial = pd.Series(np.zeros(len(table), bool), index=table.index)
    if note:
        partial.iloc[-1] = True
    drawn = table
    middle = (table["step_start"] + table["step_end"]) / 2
    x_range = Range1d(0, max(steps, 1), name="curves_x")
    plots = {
        n: p for n, p in (metrics.get("plots") or {}).items() if p.get("kind", "window") == "window"
    }
    plotted = {c for p in plots.values() for c in p["columns"]}
    window_cols = {"window", "step_start", "step_end", "steps"}
    others = [c for c in table.columns if c not in window_cols and c not in plotted]
    if others:
        plots["other_columns"] = {
            "columns": others,
            "title": "Other columns (click a legend entry to show it)",
        }
    summary = set(metrics.get("summary") or [])
    figures = []
    for name, plot in plots.items():
        entries = len(plot["columns"])
        fig = step_figure(
            height=max(260, LEGEND_TOP + LEGEND_ROW * entries),  # room for every legend entry
            width=WIDTH,
            x_range=x_range,
            title=plot.get("title", name),
            x_axis_label=f"step (windows of {window:,} steps)",
            y_axis_label=plot.get("ylabel") or window_axis_label(metrics, plot["columns"], window),
            tools="xpan,xwheel_zoom,box_zoom,reset,save",
            sizing_mode="stretch_width",
            name=f"curve_{name}",
        )
        fig.y_range.only_visible = True  # scaled to the series shown, as the legend shows them
        if counts_only(metrics, plot["columns"], [drawn[c] for c in plot["columns"] if c in drawn]):
            fig.y_range.start = 0  # a count is never negative; the end still follows the data
        items = []
        for k, col in enumerate(c for c in plot["columns"] if c in drawn):
            colour = series_colour(k)
            full = ~partial.to_numpy()
            src = ColumnDataSource(
                {
                    "x": middle[full].to_numpy(),
                    "y": drawn[col][full].to_numpy(),
                    "steps": (table["step_end"] - table["step_start"])[full].to_numpy(),
                }
            )
            glyphs = [fig.line("x", "y", source=src, color=colour, line_width=1.5)]
            if partial.any():
                tail = np.flatnonzero(full)[-1:].tolist() + np.flatnonzero(~full).tolist()
                glyphs.append(
                    fig.line(
                        middle.iloc[tail], drawn[col].iloc[tail], color=colour, line_dash="dashed"
                    )
                )
                glyphs.append(
                    fig.scatter(
                        middle[~full],
                        drawn[col][~full],
                        size=8,
                        fill_color="white",
                        line_color=colour,
                    )
                )
            visible = name != "other_columns" or col in summary
            for g in glyphs:
                g.visible = visible
            items.append((label_of(col, metrics), glyphs))
        legend = Legend(items=items, click_policy="hide", label_text_font_size="9pt")
        fig.add_layout(legend, "right")
        fig.add_tools(HoverTool(tooltips=[("step", "@x{0,0}"), ("value", "@y{0.[000]}")]))
        if note:
            fig.title.text += f"  (hollow: {note})"
        cursor.mark(fig)
        figures.append(fig)
    return figures


def timeline_figures(data, metrics, labels, trace_ports, start, stop, cursor) -> list:
    """The trace range as the graph's timelines, or as every recorded series: lines for
    numbers, coloured bands for labelled ints, ticks for events."""
    from bokeh.models import ColumnDataSource, Legend, Range1d

    steps = np.arange(start, stop)
    plots = [p for p in (metrics.get("plots") or {}).values() if p.get("kind") == "timeline"]
    rows, events = [], []
    if plots:
        for p in plots:
            rows += [e for e in p.get("series", []) if e not in rows]
            events += [e for e in p.get("events", []) if e not in events]
    else:  # every recorded port of the graph, and the supervisor's events
        ports = trace_ports or {c: [c] for c in data if not c.startswith(f"{SUPERVISOR}.")}
        for port, entries in ports.items():
            entries = [c for c in entries if c in data]
            if entries == [port] and data[port].dtype == np.uint8:  # a bool: an event
                events.append({"of": port, "label": port})
            elif entries:
                rows.append({"of": port, "columns": entries, "label": port})
        events += [e for e in DEFAULT_TRAJECTORY["events"] if e["of"] in data]
    x_range = Range1d(start, stop, name="trace_x")
    figures = []
    for entry in rows:
        columns = entry.get("columns") or _columns_of(entry, data)
        if not columns:
            continue
        fig = step_figure(
            height=170,
            width=WIDTH,
            x_range=x_range,
            title=f"{entry['label']} (steps {start:,} to {stop:,})",
            tools="xpan,xwheel_zoom,box_zoom,reset,save",
            sizing_mode="stretch_width",
            name=f"trace_{entry['of']}",
        )
        items = []
        series_labels = entry.get("labels") or labels.get(entry["of"])
        if series_labels and len(columns) == 1:
            values = data[columns[0]].astype(np.int64)
            change = np.flatnonzero(np.r_[True, values[1:] != values[:-1]])
            ends = np.r_[change[1:], len(values)]
            for value in np.unique(values):
                k = change[values[change] == value]
                e = ends[values[change] == value]
                src = ColumnDataSource({"left": steps[k], "right": start + e})
                colour = value_colour(int(value), series_labels)
                bars = fig.quad(
                    left="left", right="right", bottom=0, top=1, source=src, color=colour
                )
                name = _label(int(value), series_labels)
                items.append((f"{name} ({np.mean(values == value):.0%})", [bars]))
            fig.yaxis.visible = False
        else:
            for k, col in enumerate(columns):
                line = fig.step(steps, data[col], mode="after", color=series_colour(k))
                items.append((col.removeprefix(entry["of"]).lstrip(".") or col, [line]))
        fig.add_layout(
            Legend(items=items, click_policy="hide", label_text_font_size="8pt"), "right"
        )
        fig.height = max(fig.height, LEGEND_TOP + LEGEND_ROW * len(items))  # every entry shows
        cursor.mark(fig)
        figures.append(fig)
    occurring = [e for e in events if e["of"] in data and data[e["of"]].any()]
    if occurring:
        names = [f"{e['label']} ({int(data[e['of']].sum()):,})" for e in occurring]
        fig = step_figure(
            height=60 + 28 * len(names),
            width=WIDTH,
            x_range=x_range,
            y_range=names[::-1],
            title=f"events (steps {start:,} to {stop:,})",
            x_axis_label="step",
            tools="xpan,xwheel_zoom,reset,save",
            sizing_mode="stretch_width",
            name="trace_events",
        )
        for entry, label in zip(occurring, names):
            at = steps[data[entry["of"]].astype(bool)]
            fig.scatter(
                at,
                [label] * len(at),
                marker="dash",
                angle=math.pi / 2,
                size=14,
                color=event_style(entry, events)[1],
            )
        cursor.mark(fig)
        figures.append(fig)
    return figures


def _columns_of(entry: dict, data: dict) -> list[str]:
    port = entry["of"]
    if "index" in entry:
        fields = [c for c in data if c.startswith(port + ".") or c.startswith(port + "[")]
        return fields[entry["index"] : entry["index"] + 1]
    if port in data:
        return [port]
    return [c for c in data if c.startswith(port + ".") or c.startswith(port + "[")]


def _label(value: int, labels: dict) -> str:
    k = value - labels.get("low", 0)
    names = labels.get("labels", [])
    return names[k] if 0 <= k < len(names) else str(value)


def map_figure(files: RunView, data: dict, start: int, stop: int, cursor):
    """The world map with the whole path (thinned), the range's path coloured by step, its
    events, and the robot's pose at the cursor."""
    from bokeh.layouts import column
    from bokeh.models import (
        ColorBar,
        ColumnDataSource,
        Div,
        Legend,
        LinearColorMapper,
        NumeralTickFormatter,
        Range1d,
    )
    from bokeh.palettes import Viridis256
    from bokeh.plotting import figure

    every = max(1, math.ceil(files.steps / OVERVIEW_POINTS))
    x_of, y_of, theta_of = (t.column for t in POSE)
    whole = files.read([x_of, y_of])
    x, y = whole[x_of][::every], whole[y_of][::every]
    world = rundir.read_json(files.directory / rundir.MAP)
    image, extent, legend = _map_image(world) if world else (None, None, [])
    note = None if world else "no world map: the run directory holds no map.json"
    if extent is None:
        pad = 0.05
        extent = (
            float(np.min(x)) - pad,
            float(np.max(x)) + pad,
            float(np.min(y)) - pad,
            float(np.max(y)) + pad,
        )
    x0, x1, y0, y1 = extent
    side = 520
    fig = figure(
        width=side,
        height=int(side * (y1 - y0) / (x1 - x0)),
        x_range=Range1d(x0, x1),
        y_range=Range1d(y0, y1),
        match_aspect=True,
        title=f"{files.info.get('world') or 'world'}: the whole path (dark, outlined), "
        f"steps {start:,} to {stop:,} (colour)",
        tools="pan,wheel_zoom,box_zoom,reset,save",
        x_axis_label="x (m)",
        y_axis_label="y (m)",
        name="map",
    )
    if image is not None:
        fig.image_url(url=[image], x=x0, y=y1, w=x1 - x0, h=y1 - y0, anchor="top_left")
    fig.line(x, y, color=PATH["outline"], alpha=0.9, line_width=2.4)  # shows on any floor
    fig.line(x, y, color=PATH["colour"], alpha=0.6, line_width=0.8)
    rx, ry = data[x_of], data[y_of]
    mapper = LinearColorMapper(palette=Viridis256, low=start, high=max(stop - 1, start + 1))
    seg = ColumnDataSource(
        {
            "x0": rx[:-1],
            "y0": ry[:-1],
            "x1": rx[1:],
            "y1": ry[1:],
            "step": np.arange(start, stop - 1),
        }
    )
    fig.segment(
        "x0",
        "y0",
        "x1",
        "y1",
        source=seg,
        line_width=1.4,
        color={"field": "step", "transform": mapper},
    )
    ticks = NumeralTickFormatter(format=STEP_TICKS)
    fig.add_layout(ColorBar(color_mapper=mapper, title="step", width=8, formatter=ticks), "right")
    trajectory = next(
        (
            p
            for p in (files.info.get("metrics") or {}).get("plots", {}).values()
            if p.get("kind") == "trajectory"
        ),
        None,
    )
    events = (
        trajectory
        or default_trajectory(
            files.info.get("metrics") or {},
            {k: v.astype(bool) if v.dtype == np.uint8 else v for k, v in data.items()},
        )
    )["events"]
    items = []
    for entry in (e for e in events if e["of"] in data and data[e["of"]].any()):
        flags = data[entry["of"]].astype(bool)
        marker, colour = event_style(entry, events)
        dots = fig.scatter(
            rx[flags],
            ry[flags],
            marker=BOKEH_MARKERS[marker],
            size=8,
            color=colour,
            line_color="black" if marker != "x" else colour,
        )
        items.append((f"{entry['label']} ({int(flags.sum()):,})", [dots]))
    pose = ColumnDataSource(
        {
            "x": [float(rx[0])],
            "y": [float(ry[0])],
            "angle": [float(data[theta_of][0]) - math.pi / 2],
        },
        name="pose",
    )
    fig.scatter(
        "x",
        "y",
        angle="angle",
        source=pose,
        marker="triangle",
        size=16,
        fill_color="white",
        line_color="black",
        line_width=2,
    )
    if items:  # below the map, never over the buildings; two to a row, or a row of four
        # would run past the figure's left edge, where the canvas cuts it off
        events_key = Legend(
            items=items, orientation="horizontal", ncols=2, label_text_font_size="8pt"
        )
        fig.add_layout(events_key, "below")
    keys = " ".join(  # a swatch and its name on one line: a line may break between kinds
        f"<span class='af-kind'><span class='af-key' style='background:{c}'></span>"
        f"{html.escape(t)}</span>"
        for t, c in legend
    )
    why = f"<p>{html.escape(note)}</p>" if note else ""
    caption = Div(text=f"{CSS}<div class='af'>{keys}{why}</div>", name="map_legend", width=side)
    return column(fig, caption), pose


def _map_image(world: dict[str, Any]) -> tuple[str | None, tuple | None, list]:
    """The world's map (``reports.maps.draw_map``) as a PNG data URI, the data extent it
    covers, and the legend of element kinds it drew (text, colour)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.colors as mcolors
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(6, 6))
    ax = fig.add_axes([0, 0, 1, 1])
    draw_map(world, ax)
    legend = []
    legends = [a for a in ax.artists if hasattr(a, "legend_handles")]
    if ax.get_legend() is not None and ax.get_legend() not in legends:
        legends.append(ax.get_legend())
    for artist in legends:  # the kinds' legend goes beside the map, as HTML
        for handle, text in zip(artist.legend_handles, artist.get_texts()):
            colour = handle.get_facecolor() if hasattr(handle, "get_facecolor") else "#888"
            legend.append((text.get_text(), mcolors.to_hex(colour)))
        artist.set_visible(False)
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    ax.set_aspect("auto")
    ax.set_title("")
    ax.axis("off")
    fig.set_size_inches(6, 6 * (y1 - y0) / (x1 - x0))
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    plt.close(fig)
    uri = "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode()
    return uri, (x0, x1, y0, y1), legend


# -- the driver and the model in the shadow ---------------------------------------------------

DISAGREE = 1.0  # commands further apart than this (one step of the Khepera's motors) differ
DIFFER = "#f9dada"  # the bands where the driver and the shadow differ


def shadow_figures(info: dict, data: dict, start: int, stop: int, cursor, x_range) -> list:
    """When a model ran in the shadow: per wheel, the driver's commands and the ones the
    model would have given, over the trace range, shaded where they differ by more than
    ``DISAGREE``; nothing for a run without a shadow (or without its commands recorded)."""
    from bokeh.models import ColumnDataSource, Legend, Range1d

    driver = info.get("driver") or {}
    shadow = driver.get("shadow")
    if not shadow:
        return []
    wheels = [(w, driver[w], shadow[w]) for w in ("left", "right")]
    if any(a not in data or b not in data for _, a, b in wheels):
        return []  # a drive recorded without the commands: nothing to set side by side
    steps = np.arange(start, stop)
    apart = np.zeros(len(steps), bool)
    for _, a, b in wheels:
        apart |= np.abs(data[a].astype(float) - data[b].astype(float)) > DISAGREE
    change = np.flatnonzero(np.diff(np.r_[False, apart, False].astype(np.int8)))
    spans = ColumnDataSource({"left": steps[0] + change[0::2], "right": steps[0] + change[1::2]})
    x_range = Range1d(start, stop) if x_range is None else x_range
    who = driver["kind"]
    figures = []
    for wheel, mine, theirs in wheels:
        fig = step_figure(
            height=170,
            width=WIDTH,
            x_range=x_range,
            title=f"{wheel} wheel: the {who}'s commands and the model {shadow['graph']}'s in "
            f"the shadow (shaded where either wheel differs: {apart.mean():.0%} of steps {start:,} "
            f"to {stop:,})",
            tools="xpan,xwheel_zoom,box_zoom,reset,save",
            sizing_mode="stretch_width",
            name=f"shadow_{wheel}",
        )
        band = fig.quad(
            left="left", right="right", bottom=-1e6, top=1e6, source=spans, color=DIFFER
        )
        driven = fig.step(steps, data[mine], mode="after", color=series_colour(0), line_width=1.5)
        model = fig.step(
            steps, data[theirs], mode="after", color=series_colour(1), line_dash="dashed"
        )
        fig.y_range.renderers = [driven, model]  # the bands do not stretch the axis
        items = [(f"{who} ({mine})", [driven]), (f"shadow ({theirs})", [model]), ("differ", [band])]
        fig.add_layout(
            Legend(items=items, click_policy="hide", label_text_font_size="8pt"), "right"
        )
        cursor.mark(fig)
        figures.append(fig)
    return figures
