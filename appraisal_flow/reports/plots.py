"""A run's PNG plots, one per plot its graph declares in ``metrics.plots`` (matplotlib).

Three kinds (see docs/graphs.md):

- ``window``: metrics columns per window over the steps, as metrics.csv counts them; a
  partial last window is drawn hollow at the end of a dashed line, its length in the legend;
- ``timeline``: recorded series over the last steps of a run, int series with labels (the
  goal) as coloured bands, events (any bool series) as ticks;
- ``trajectory``: the path on the world map, coloured by time (with a colour bar) or by an
  int series (the goal), events as markers; the legend lists only what occurs.

``info`` is a run's metrics as ``column_info`` keeps them in run.json (or as
``check_metrics`` resolved them). The world map is drawn from the run's ``map.json``
(``reports.maps``): the reports build no simulator.

What the blocks left (``reports.left``) is drawn by what the data is: ``LEFT_PICTURES``
maps a kind to the function that draws it, ``save_left_pictures`` draws each block's
(``plots/<block>_kept.png``; a block leaving several kinds that draw gets the first).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from appraisal_flow.core.environment import (  # noqa: E402
    POSE,
    SUPERVISOR,
    TRUTH_METRICS,
    Truth,
    left_out_note,
    not_offered,
)
from appraisal_flow.reports.left import Left, left_in  # noqa: E402
from appraisal_flow.reports.maps import draw_map  # noqa: E402
from appraisal_flow.reports.metrics import (  # noqa: E402
    DEFAULT_WINDOW,
    EXTENSIVE,
    label_of,
    partial_note,
)
from appraisal_flow.reports.palette import (  # noqa: E402
    PATH,
    START,
    event_style,
    series_colour,
    value_colour,
)
from appraisal_flow.reports.schemes import draw_colour_patterns  # noqa: E402

# room for the axis labels of a 7 x 3.5 in figure; shared by every metric plot
MARGINS = {"left": 0.1, "right": 0.97, "top": 0.9, "bottom": 0.15}
MAX_PATH_POINTS = 200_000  # a longer path is drawn every k-th step (the figure cannot show more)
# a simulator run without its own ``trajectory`` plot gets this one
DEFAULT_TRAJECTORY = {
    "kind": "trajectory",
    "color": "time",
    "title": "Where the robot went",
    "events": [
        {"of": Truth.CONTACT_ONSET.column, "label": "contact"},
        {"of": Truth.ZONE_ENTRY.column, "label": "zone entry"},
    ],
    "last": None,
}
# the parts of a run's report drawn from the ground truth, with the truth each needs
TRUTH_PARTS = {
    "the path on the map": POSE,
    "contacts on the map": (Truth.CONTACT_ONSET,),
    "zone entries on the map": (Truth.ZONE_ENTRY,),
}


def truth_note(columns: list[str]) -> str | None:
    """What a run's report leaves out because its backend does not offer the ground truth
    it is drawn from (its trace's ``columns``: the map's path and events, the default
    metrics), in ``left_out_note``'s words; None when nothing is, or when the run had no
    backend recording any ground truth (a graph without a simulator)."""
    if not any(c.startswith(f"{SUPERVISOR}.") for c in columns):
        return None
    parts = [part for part, needs in TRUTH_PARTS.items() if not_offered(needs, columns)]
    metrics = [
        name
        for name, column in TRUTH_METRICS.items()
        if any(column[k] not in columns for k in ("of", "unless") if k in column)
    ]
    if metrics:
        parts.append(f"the metrics {', '.join(metrics)}")
    if not_offered([Truth.CONTACT_KIND], columns):
        parts.append("contacts by kind of solid")
    missing = not_offered(Truth, columns)
    return left_out_note(missing, "; ".join(parts)) if missing else None


def save_plots(
    table: pd.DataFrame,
    info: dict[str, Any],
    series: dict[str, np.ndarray],
    folder: Path,
    dt: float,
    world: dict[str, Any] | None = None,
) -> list[Path]:
    """Draw every declared plot into ``folder/<name>.png``; a simulator run (its ``world``
    map, ``reports.maps``) whose backend offers the pose also gets ``trajectory.png`` unless
    the graph declares a plot of that name."""
    plots = dict(info.get("plots") or {})
    posed = not not_offered(POSE[:2], series)
    if world is not None and posed and "trajectory" not in plots:
        plots["trajectory"] = default_trajectory(info, series)
    folder.mkdir(parents=True, exist_ok=True)
    written = []
    for name, plot in plots.items():
        kind = plot.get("kind", "window")
        path = folder / f"{name}.png"
        if kind == "window":
            fig = window_figure(table, info, plot, name, dt)
        elif kind == "timeline":
            fig = timeline_figure(series, plot, name)
        elif world is not None:
            fig = trajectory_figure(series, plot, name, dt, world)
        else:
            continue  # a trajectory needs the world map
        save_figure(fig, path, dpi=110 if kind == "window" else 120)
        plt.close(fig)
        written.append(path)
    return written


def default_trajectory(info: dict[str, Any], series: dict[str, np.ndarray]) -> dict[str, Any]:
    """The trajectory a simulator run gets unless it declares one: coloured by time, with
    contacts, zone entries and the events the graph's first window plot counts (hits)."""
    events = [e for e in DEFAULT_TRAJECTORY["events"] if e["of"] in series]
    columns = info.get("columns") or {}
    first = next(
        (p for p in (info.get("plots") or {}).values() if p.get("kind", "window") == "window"), None
    )
    for name in (first or {}).get("columns", []):
        of = columns.get(name, {}).get("of")
        counted = columns.get(name, {}).get("agg") in ("sum", "onsets")
        if (
            counted
            and of in series
            and series[of].dtype == bool
            and of not in [e["of"] for e in events]
        ):
            events.append({"of": of, "label": label_of(name, info)})
    return {**DEFAULT_TRAJECTORY, "events": events}


def save_figure(fig, path: Path, dpi: int) -> None:
    """Save ``fig`` cropped to what it draws, legends beside the axes included (a map's key
    is an extra artist, which a tight crop would otherwise cut off)."""
    extra = [a for ax in fig.axes for a in (*ax.artists, ax.get_legend()) if a is not None]
    fig.savefig(path, dpi=dpi, bbox_inches="tight", bbox_extra_artists=extra)


# -- per window ----------------------------------------------------------------------------


def window_figure(table: pd.DataFrame, info: dict[str, Any], plot: dict, name: str, dt: float):
    """The plot's columns per window (at the windows' middle steps), as metrics.csv counts
    them; a partial last window hollow at the end of a dashed line, with its length."""
    window = int(info.get("window") or DEFAULT_WINDOW)
    middles = ((table["step_start"] + table["step_end"]) / 2).to_numpy()
    note = partial_note(table, window)
    full = np.ones(len(table), bool)
    if note:
        full[-1] = False
    fig, ax = plt.subplots(figsize=(7, 3.5), dpi=110)
    for k, column in enumerate(plot["columns"]):
        values = table[column].to_numpy()
        (line,) = ax.plot(
            middles[full],
            values[full],
            label=label_of(column, info),
            lw=1.2,
            color=series_colour(k),
        )
        if note:  # the partial tail: dashed from the last full window, hollow marker
            tail = np.flatnonzero(full)[-1:].tolist() + [len(table) - 1]
            ax.plot(middles[tail], values[tail], ls="--", lw=1.2, color=line.get_color())
            ax.plot(middles[-1:], values[-1:], "o", mfc="white", mec=line.get_color(), ms=6)
    handles, labels = ax.get_legend_handles_labels()
    if note:
        handles.append(Line2D([], [], ls="--", marker="o", mfc="white", color="grey"))
        labels.append(note)
    ax.set_xlabel(f"step (windows of {window:,} steps)")
    step_ticks(ax.xaxis)
    ax.set_ylabel(plot.get("ylabel") or window_axis_label(info, plot["columns"], window))
    ax.set_title(plot.get("title", name))
    ax.grid(alpha=0.3)
    if counts_only(info, plot["columns"], [table[c] for c in plot["columns"]]):
        floor_at_zero(ax)
    # beside the axes, never over the curves; the saved picture grows to hold it
    ax.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
    fig.subplots_adjust(**MARGINS)  # fixed margins: tight_layout would draw twice
    return fig


def _agg(info: dict[str, Any], column: str) -> str | None:
    columns = info.get("columns") or {}
    for base, c in columns.items():
        if column == base or column in (c.get("names") or []):
            return c.get("agg", "sum")
    return None


def step_ticks(axis) -> None:
    """Steps as a reader writes them, 40,000 and 1,000,000, never as 0.2 to 1.0 beside a
    "1e6" that matplotlib's default puts at the axis's end from a million on."""
    axis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:,.10g}"))


def counts_only(info: dict[str, Any], columns: list[str], values: list[Any]) -> bool:
    """True for a plot of counts: every column counted per window (an ``EXTENSIVE``
    aggregate) and no value below zero. Its y axis starts at 0: a count is never negative."""
    return (
        bool(columns)
        and all(_agg(info, c) in EXTENSIVE for c in columns)
        and not any((np.asarray(v, dtype=float) < 0).any() for v in values)
    )


def floor_at_zero(ax) -> None:
    """A count axis from 0 (not the -0.05 matplotlib pads an all-zero curve with), up to
    at least 1."""
    ax.set_ylim(0, max(ax.get_ylim()[1], 1))


def window_axis_label(info: dict[str, Any], columns: list[str], window: int) -> str:
    """The columns' common unit (per window, for counts), else "per window of N steps"."""
    declared = info.get("columns") or {}
    units = {declared.get(c, {}).get("unit") for c in columns}
    per = f"per window of {window:,} steps"
    if len(units) == 1 and None not in units:
        unit = units.pop()
        extensive = all(_agg(info, c) in EXTENSIVE for c in columns)
        return f"{unit} {per}" if extensive else unit
    return per


# -- timeline ------------------------------------------------------------------------------


def timeline_figure(series: dict[str, np.ndarray], plot: dict, name: str):
    """The last ``plot['last']`` steps: one row per series, an event strip below."""
    n = _length(series)
    last = plot.get("last") or n
    lo = max(0, n - last)
    steps = np.arange(lo, n)
    rows = plot.get("series", [])
    events = [(e, _values(series, e)[lo:].astype(bool)) for e in plot.get("events", [])]
    occurring = [(e, v) for e, v in events if v.any()]
    heights = [2.0] * len(rows) + [0.35 * max(1, len(occurring)) + 0.3] * bool(events)
    fig, axes = plt.subplots(
        len(heights),
        1,
        figsize=(9, sum(heights) + 1.0),
        sharex=True,
        squeeze=False,
        gridspec_kw={"height_ratios": heights},
    )
    axes = axes[:, 0]
    for ax, entry in zip(axes, rows):
        values = _values(series, entry)[lo:]
        if "labels" in entry:
            _bands(ax, steps, values, entry["labels"])
        elif values.ndim == 2:
            for k, field in enumerate(entry["fields"]):
                ax.plot(steps, values[:, k], lw=0.9, label=field)
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False)
        else:
            ax.plot(steps, values, lw=0.9, drawstyle="steps-post")
        ax.set_ylabel(entry["label"], fontsize=8)
        ax.grid(alpha=0.3)
    if events:
        ax = axes[-1]
        for k, (entry, flags) in enumerate(occurring):
            _, colour = event_style(entry, plot.get("events", []))
            ax.vlines(steps[flags], k - 0.4, k + 0.4, color=colour, lw=0.8)
        ax.set_yticks(range(len(occurring)))
        ax.set_yticklabels([f"{e['label']} ({int(v.sum()):,})" for e, v in occurring], fontsize=8)
        ax.set_ylim(-0.6, max(1, len(occurring)) - 0.4)
        missing = [e["label"] for e, v in events if not v.any()]
        if missing:
            ax.set_title(f"none in these steps: {', '.join(missing)}", fontsize=8, loc="left")
    axes[-1].set_xlabel("step")
    step_ticks(axes[-1].xaxis)
    axes[-1].set_xlim(lo, max(n, lo + 1))
    fig.suptitle(plot.get("title") or f"{name}: the last {n - lo:,} steps")
    return fig


def _bands(ax, steps: np.ndarray, values: np.ndarray, labels: dict[str, Any]) -> None:
    """An int series with labels as coloured bands, one legend entry per value that occurs."""
    values = values.astype(np.int64)
    if not len(values):
        return
    starts = np.flatnonzero(np.r_[True, values[1:] != values[:-1]])
    ends = np.r_[starts[1:], len(values)]
    handles = []
    for value in np.unique(values):
        runs = [(steps[s], e - s) for s, e in zip(starts, ends) if values[s] == value]
        colour = value_colour(int(value), labels)
        ax.broken_barh(runs, (0, 1), facecolors=colour, lw=0)
        share = float(np.mean(values == value))
        handles.append(Patch(color=colour, label=f"{label_name(value, labels)} ({share:.0%})"))
    ax.set_yticks([])
    ax.set_ylim(0, 1)
    ax.legend(
        handles=handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1), frameon=False
    )


# -- trajectory ----------------------------------------------------------------------------


def trajectory_figure(
    series: dict[str, np.ndarray], plot: dict, name: str, dt: float, world: dict[str, Any]
):
    """The path on the world map (``reports.maps.draw_map``), coloured by time or by an
    int series, events as markers; long paths are drawn every k-th step."""
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_map(world, ax)
    x, y = series[Truth.X.column], series[Truth.Y.column]
    n = len(x)
    lo = max(0, n - plot["last"]) if plot.get("last") else 0
    every = max(1, math.ceil((n - lo) / MAX_PATH_POINTS))
    picked = np.arange(lo, n, every)
    if len(picked) and picked[-1] != n - 1:
        picked = np.append(picked, n - 1)
    points = np.column_stack([x[picked], y[picked]])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    handles: list[Any] = []
    if len(points) > 1:  # a light outline under the path: it shows on any floor colour
        ax.plot(points[:, 0], points[:, 1], color=PATH["outline"], lw=1.8, alpha=0.8)
    colour = plot.get("color", "time")
    if colour == "time":  # by step, as the run explorer colours its range
        lines = LineCollection(segments, cmap="viridis", array=picked[:-1], linewidths=0.7)
        ax.add_collection(lines)
        if len(picked) > 1:
            bar = fig.colorbar(lines, ax=ax, orientation="horizontal", fraction=0.04, pad=0.09)
            bar.set_label("step")
            step_ticks(bar.ax.xaxis)
    else:
        values = _values(series, colour)[picked[:-1]].astype(np.int64)
        colours = [value_colour(int(v), colour["labels"]) for v in values]
        ax.add_collection(LineCollection(segments, colors=colours, linewidths=0.7))
        for value in np.unique(values):
            share = float(np.mean(values == value))
            handles.append(
                Line2D(
                    [],
                    [],
                    color=value_colour(int(value), colour["labels"]),
                    lw=2,
                    label=f"{colour['label']}: {label_name(value, colour['labels'])} ({share:.0%})",
                )
            )
    if len(picked):
        marker, tint = START
        (start,) = ax.plot(
            x[lo], y[lo], marker, color=tint, mec=PATH["outline"], ms=6, label="start"
        )
        handles.append(start)
    for entry in plot.get("events", []):
        flags = _values(series, entry)[lo:n].astype(bool)
        if not flags.any():
            continue  # the legend lists only what occurs
        marker, tint = event_style(entry, plot.get("events", []))
        size = 6 if flags.sum() < 2000 else 3
        (dots,) = ax.plot(
            x[lo:n][flags],
            y[lo:n][flags],
            marker,
            ls="none",
            color=tint,
            mec="black" if marker != "x" else tint,
            mew=0.5 if marker != "x" else 1.0,
            ms=size,
            alpha=0.8,
            label=f"{entry['label']} ({int(flags.sum()):,})",
        )
        handles.append(dots)
    ax.legend(
        handles=handles, loc="lower left", bbox_to_anchor=(1.02, 0), fontsize=8, frameon=False
    )
    span = f"steps {lo:,} to {n:,}" if lo else f"{n:,} steps"
    ax.set_title(f"{plot.get('title') or name} ({span})")
    return fig


# -- what blocks left ---------------------------------------------------------------------

LEFT_PICTURES: dict[str, Callable[[Path, Left, Path], None]] = {
    "colour_patterns": draw_colour_patterns,  # (a run, what was left, the PNG to write)
}


def save_left_pictures(run: Path, folder: Path) -> list[Path]:
    """``folder/<block>_kept.png`` for each block of the run that left a kind of data
    ``LEFT_PICTURES`` draws (the first such, if it left several)."""
    written: dict[str, Path] = {}
    for left in left_in(run):
        if left.kind in LEFT_PICTURES and left.block not in written:
            path = folder / f"{left.block}_kept.png"
            folder.mkdir(parents=True, exist_ok=True)
            LEFT_PICTURES[left.kind](run, left, path)
            written[left.block] = path
    return list(written.values())


# -- shared --------------------------------------------------------------------------------


def label_name(value: Any, labels: dict[str, Any] | None) -> str:
    """The label of one value of an int series (``1`` -> ``turn_left``), else the value."""
    if not labels:
        return str(value)
    k = int(value) - labels.get("low", 0)
    names = labels.get("labels", [])
    return names[k] if 0 <= k < len(names) else str(value)


def _values(series: dict[str, np.ndarray], entry: dict[str, Any]) -> np.ndarray:
    values = np.asarray(series[entry["of"]])
    return values[:, entry["index"]] if "index" in entry else values


def _length(series: dict[str, np.ndarray]) -> int:
    return len(next(iter(series.values()))) if series else 0
