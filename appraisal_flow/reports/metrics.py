"""Per-window metrics: summaries of recorded series, declared as data in the graph.

A graph's ``metrics`` section names the window and the columns::

    metrics:
      window: 1000
      columns:
        hit_onsets: {of: hits.onset, agg: sum}
        reflex_share: {of: selector.source, agg: share, value: 0}
        distance: {of: supervisor.distance, agg: sum, label: distance travelled, unit: m}
      plots:
        hits: {columns: [hit_onsets], title: Hits per window}
        inner: {kind: timeline, series: [state.state, focus.goal], events: [hits.onset]}
        path: {kind: trajectory, color: focus.goal, events: [supervisor.contact_onset]}

``of`` names an output port (``block.port``, a subgraph's exposed output, or one named
entry ``body.pattern.front``) or a supervisor column (``supervisor.contact_onset``); a
vector port is summarised entry by entry unless ``index`` picks one entry (by position or
by field name: ``index: front``). ``count`` counts the steps where ``of`` equals ``value``
(a number, or the label of an int's value: ``value: turn_left``); ``when`` (another series)
keeps only the steps where it is true, e.g. hits by side: ``{of: hits.side, agg: count,
value: 1, when: hits.onset}``, and ``unless`` only those where it is false (cells visited
outside forbidden zones: ``{of: supervisor.cell, agg: distinct, unless: supervisor.danger}``).

``obstacle_radius`` (m, default 0.15) is the distance within which a simulator's
``obstacles_near`` column counts obstacles (solids and forbidden zones) around the robot.

``label`` and ``unit`` say what a column is in legends and axes; ``trapped: true`` marks a
count of steps in a state the robot may not get out of again (stuck, spinning), for
which a sweep's report gives the step from which each member stayed in it. A plot's ``kind`` is
``window`` (the default: columns per window), ``timeline`` (recorded series over the last
steps of a run, with events as ticks) or ``trajectory`` (the path on the world map, coloured
by time or by an int series, with events as markers); see docs/graphs.md.

``check_metrics`` checks a section against the graph's port types and returns it resolved
(ports, integer indexes, numeric values), which is what ``window_metrics`` computes from.
Every series a column or a plot reads is recorded by the run (``metric_sources``).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from appraisal_flow.core.environment import POSE, SUPERVISOR, not_offered
from appraisal_flow.core.errors import GraphError, Location, Problems
from appraisal_flow.core.ports import PortType
from appraisal_flow.core.spec import NAME
from appraisal_flow.core.yamlio import location_of
from appraisal_flow.rundir import WINDOW_COLUMNS  # metrics.csv's own columns

AGGREGATES = (
    "sum", "mean", "max", "min", "last", "onsets", "share", "count", "count_nonzero",
    "changes", "distinct",
)  # fmt: skip
COLUMN_KEYS = ("of", "agg", "value", "index", "when", "unless", "label", "unit", "trapped")
MASKS = ("when", "unless")  # keys naming a series that picks the steps a column counts
# aggregates that grow with the steps a window holds (counts per window: the others are
# per step, or not a rate at all: distinct). A partial window's counts are shown as counted,
# never scaled, with the steps it holds beside them (``partial_note``): one number everywhere
EXTENSIVE = ("sum", "onsets", "count", "count_nonzero", "changes")
PLOT_KEYS = {
    "window": ("kind", "columns", "title", "ylabel"),
    "timeline": ("kind", "series", "events", "last", "title"),
    "trajectory": ("kind", "color", "events", "last", "title"),
}
DEFAULT_LAST = 2000  # steps a timeline shows unless it says ``last``
DEFAULT_WINDOW = 1000
SECTION_KEYS = ("window", "columns", "plots", "summary", "obstacle_radius")
MAX_OBSTACLE_RADIUS = 10.0  # m: a larger radius takes in a whole bundled world many times
# what a run keeps of the simulator's obstacle count: the radius (m) it counted within and
# the same count averaged over the free floor (the simulator's ``count_obstacles``)
OBSTACLE_KEYS = ("obstacle_radius", "obstacles_uniform")
MIN_WINDOWS = 10  # a run shorter than 10 declared windows is counted in smaller ones
Resolver = Callable[[str], "tuple[str, int | None] | None"]


def metric_sources(metrics: dict[str, Any]) -> list[str]:
    """The series the (resolved) metrics and plots read, so the runner records them."""
    columns = metrics.get("columns") or {}
    found = [
        series
        for c in columns.values()
        if isinstance(c, dict)
        for series in (c.get("of"), c.get("when"), c.get("unless"))
        if isinstance(series, str)
    ]
    for plot in (metrics.get("plots") or {}).values():
        if isinstance(plot, dict):
            entries = [*plot.get("series", []), *plot.get("events", [])]
            if isinstance(plot.get("color"), dict):
                entries.append(plot["color"])
            found += [e["of"] for e in entries if isinstance(e, dict) and "of" in e]
    return list(dict.fromkeys(found))


def column_info(metrics: dict[str, Any]) -> dict[str, Any]:
    """What a run keeps of its resolved metrics in ``run.json``: the window, each column's
    source, aggregate, label and unit, the plots, and a simulator's obstacle radius and
    free-floor count (``OBSTACLE_KEYS``), so its reports need no graph."""
    keep = ("of", "agg", "label", "unit", "names", "trapped")
    return {
        "window": metrics.get("window", DEFAULT_WINDOW),
        "columns": {
            name: {k: c[k] for k in keep if k in c}
            for name, c in (metrics.get("columns") or {}).items()
        },
        "plots": metrics.get("plots") or {},
        "summary": metrics.get("summary") or [],
    } | {key: metrics[key] for key in OBSTACLE_KEYS if metrics.get(key) is not None}


def label_of(name: str, info: dict[str, Any]) -> str:
    """A metrics column as a reader names it: its ``label``, else its name in words
    (``hit_onsets`` -> ``hit onsets``); an entry of a vector column keeps its field."""
    columns = info.get("columns") or {}
    if name in columns and columns[name].get("label"):
        return columns[name]["label"]
    for base, column in columns.items():
        if name in (column.get("names") or []) and column.get("label"):
            return column["label"] + name[len(base) :].replace(".", " ")
    return name.replace("_", " ")


def window_for(steps: int, declared: int) -> int:
    """The window a run of ``steps`` steps is counted in: the declared one, or, for a run
    too short to give ``MIN_WINDOWS`` of them, the largest 1-2-5 number of steps that does
    (a curve of one or two points says nothing). Every report reads the run's window, so
    metrics.csv, the plots, the explorer and the summary line count in the same windows."""
    if steps >= declared * MIN_WINDOWS:
        return declared
    best = 1
    for decade in range(10):
        for mantissa in (1, 2, 5):
            size = mantissa * 10**decade
            if size <= declared and size * MIN_WINDOWS <= steps:
                best = size
    return best


def partial_note(table: pd.DataFrame, window: int) -> str | None:
    """How a partial last window is shown, the same words everywhere: counted as is, with
    the steps it holds beside it. None when every window is whole."""
    if not len(table) or int(table["steps"].iloc[-1]) >= window:
        return None
    return (
        f"last window partial: {int(table['steps'].iloc[-1]):,} of {window:,} steps, counted as is"
    )


def check_metrics(
    metrics: dict[str, Any],
    types: dict[str, PortType],
    source: str,
    resolve: Resolver | None = None,
    defaults: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Every malformed part of a ``metrics`` section as a file:line problem, or the
    section resolved: each column's ``of``/``when`` a series in ``types``, ``index`` an
    int, ``value`` a number.

    ``resolve`` maps other names (a subgraph's output, ``port.field``) to (port, index);
    ``defaults`` are columns added unless the section has its own of that name (a
    simulator's own metrics).
    """
    problems = Problems()
    top = location_of(metrics, Location(source))
    window = metrics.get("window", DEFAULT_WINDOW)
    if isinstance(window, bool) or not isinstance(window, int) or not 1 <= window <= 10**9:
        problems.add(
            _at(metrics, "window", top),
            f"metrics.window must be a whole number in 1..1e9, got {window!r}",
        )
    for key in metrics:
        if key not in SECTION_KEYS:
            problems.add(
                _at(metrics, key, top),
                f"metrics: unknown key {key!r} (use {', '.join(SECTION_KEYS)})",
            )
    radius = metrics.get("obstacle_radius")
    if "obstacle_radius" in metrics and not _is_radius(radius):
        problems.add(
            _at(metrics, "obstacle_radius", top),
            f"metrics.obstacle_radius must be a distance in m, above 0 and at most "
            f"{MAX_OBSTACLE_RADIUS:g}, got {radius!r}",
        )
    columns = metrics.get("columns") or {}
    if not isinstance(columns, dict):
        problems.add(_at(metrics, "columns", top), "metrics.columns must map a name to {of, agg}")
        columns = {}
    resolved = {}
    added = {k: v for k, v in (defaults or {}).items() if k not in columns}
    for name, column in [*columns.items(), *added.items()]:
        where = _at(columns, name, top)
        if not isinstance(name, str) or not NAME.match(name) or "." in name:
            problems.add(where, f"metrics column name {name!r} must be an identifier")
            continue
        if name in WINDOW_COLUMNS:
            problems.add(where, f"metrics column name {name!r} is taken by metrics.csv itself")
            continue
        column = _column(name, column, types, resolve, where, problems)
        if column is not None:
            resolved[name] = column
    known = {**columns, **added}
    plots = metrics.get("plots") or {}
    if not isinstance(plots, dict):
        problems.add(_at(metrics, "plots", top), "metrics.plots must map a file name to {columns}")
        plots = {}
    resolved_plots = {}
    for name, plot in plots.items():
        where = _at(plots, name, top)
        if not isinstance(name, str) or not NAME.match(name) or "." in name:
            problems.add(where, f"plot name {name!r} must be an identifier (it names a file)")
            continue
        plot = _plot(name, plot, known, types, resolve, where, problems)
        if plot is not None:
            resolved_plots[name] = plot
    summary = metrics.get("summary", [])
    if not isinstance(summary, list) or any(
        not isinstance(c, str) or c not in known for c in summary
    ):
        problems.add(_at(metrics, "summary", top), "metrics.summary must list metrics columns")
    problems.raise_if_any(GraphError)
    out = {**metrics, "window": window, "columns": resolved, "plots": resolved_plots}
    if radius is not None:
        out["obstacle_radius"] = float(radius)
    return out


def _is_radius(value: Any) -> bool:
    return (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and 0 < value <= MAX_OBSTACLE_RADIUS  # NaN is neither
    )


def _plot(name, plot, known, types, resolve, where, problems) -> dict[str, Any] | None:
    """One plot checked and resolved: its kind's keys, columns or series that exist."""
    if not isinstance(plot, dict):
        problems.add(where, f"plot {name!r} must be a mapping (columns, or kind: ...)")
        return None
    kind = plot.get("kind", "window")
    if not isinstance(kind, str) or kind not in PLOT_KEYS:
        problems.add(where, f"plot {name!r}: kind must be one of {', '.join(PLOT_KEYS)}")
        return None
    ok = True
    for key, value in plot.items():
        if key not in PLOT_KEYS[kind]:
            problems.add(where, f"plot {name!r}: unknown key {key!r} for kind {kind}")
            ok = False
        elif key in ("title", "ylabel") and not isinstance(value, str):
            problems.add(where, f"plot {name!r}: {key} must be text")
            ok = False
    last = plot.get("last", DEFAULT_LAST if kind == "timeline" else None)
    if last is not None and (isinstance(last, bool) or not isinstance(last, int) or last < 1):
        problems.add(where, f"plot {name!r}: last must be a whole number of steps >= 1")
        ok = False
    out: dict[str, Any] = {"kind": kind, **{k: plot[k] for k in ("title", "ylabel") if k in plot}}
    if kind == "window":
        cols = plot.get("columns")
        if not isinstance(cols, list) or not cols or any(c not in known for c in cols):
            problems.add(where, f"plot {name!r}: columns must list metrics columns")
            return None
        out["columns"] = cols
        return out if ok else None
    out["last"] = last
    if kind == "trajectory" and not_offered(POSE[:2], types):  # x and y: where it went
        message = f"plot {name!r}: a trajectory needs a simulator's pose ({POSE[0].column})"
        problems.add(where, message)
        return None
    if kind == "timeline":
        series = plot.get("series", [])
        if not isinstance(series, list) or not (series or plot.get("events")):
            problems.add(where, f"plot {name!r}: series must list recorded series")
            return None
        out["series"] = [_entry(name, "series", e, types, resolve, where, problems) for e in series]
    else:
        color = plot.get("color", "time")
        if color == "time":
            out["color"] = "time"
        else:
            entry = _entry(name, "color", color, types, resolve, where, problems)
            if entry is not None and (types[entry["of"]].kind != "int" or types[entry["of"]].shape):
                problems.add(where, f"plot {name!r}: color must be time or an int series")
                entry = None
            out["color"] = entry
    events = plot.get("events", [])
    if not isinstance(events, list):
        problems.add(where, f"plot {name!r}: events must list bool series")
        return None
    out["events"] = [_entry(name, "events", e, types, resolve, where, problems) for e in events]
    for entry in out["events"]:
        if entry is not None and (types[entry["of"]].kind != "bool" or "index" in entry):
            problems.add(where, f"plot {name!r}: event {entry['of']!r} is not a bool series")
            ok = False
    entries = [*out.get("series", []), *out["events"]]
    if not ok or any(e is None for e in entries) or out.get("color", "time") is None:
        return None
    return out


def _entry(plot, key, entry, types, resolve, where, problems) -> dict[str, Any] | None:
    """A series a plot names (``port``, ``port.field``, ``supervisor.x``, or
    ``{of: ..., label: ...}``) as ``{of, index?, label}``; None with a problem if unknown."""
    text, label = entry, None
    if isinstance(entry, dict):
        text, label = entry.get("of"), entry.get("label")
        unknown = [k for k in entry if k not in ("of", "label")]
        if unknown or not isinstance(label, (str, type(None))):
            problems.add(where, f"plot {plot!r}: {key} entries are a series or {{of, label}}")
            return None
    found = _series(text, types, resolve)
    if found is None:
        problems.add(
            where, f"plot {plot!r}: {key}: no port or supervisor column {text!r} to record"
        )
        return None
    port, index = found
    t = types[port]
    out: dict[str, Any] = {"of": port, "label": label or _words(text), "kind": t.kind}
    if index is not None:
        out["index"] = index
    elif len(t.shape or ()) == 1:
        fields = t.fields if isinstance(t.fields, tuple) else range(t.shape[0])
        out["fields"] = [str(f) for f in fields]
    elif t.shape:
        problems.add(where, f"plot {plot!r}: {key}: {text!r} is not a scalar or a vector")
        return None
    if t.kind == "int" and isinstance(t.labels, tuple):
        out["labels"] = value_labels({port: t})[port]
    return out


def value_labels(types: dict[str, PortType]) -> dict[str, dict[str, Any]]:
    """The labels of every scalar int series that names its values, as ``{"low": first
    value, "labels": [...]}``: the goals, the supervisor's zones and element kinds."""
    return {
        name: {
            "low": int(t.low) if isinstance(t.low, (int, float)) else 0,
            "labels": list(t.labels),
        }
        for name, t in types.items()
        if t.kind == "int" and not t.shape and isinstance(t.labels, tuple)
    }


def _words(series: str) -> str:
    """``supervisor.contact_onset`` -> ``contact onset``; a port keeps its block's name."""
    block, _, rest = series.partition(".")
    return (rest if block == SUPERVISOR else series).replace("_", " ")


def _column(name, column, types, resolve, where, problems) -> dict[str, Any] | None:
    if not isinstance(column, dict) or "of" not in column:
        problems.add(where, f"metrics column {name!r} needs 'of' (a recorded port) and 'agg'")
        return None
    unknown = [k for k in column if k not in COLUMN_KEYS]
    if unknown:
        problems.add(where, f"metrics column {name!r}: unknown keys {sorted(map(str, unknown))}")
    agg = column.get("agg", "sum")
    of = _series(column["of"], types, resolve)
    if not isinstance(agg, str) or agg not in AGGREGATES:
        problems.add(where, f"metrics column {name!r}: agg must be one of {', '.join(AGGREGATES)}")
    if of is None:
        problems.add(
            where, f"metrics column {name!r}: no port or supervisor column {column['of']!r}"
        )
    if of is None or agg not in AGGREGATES:
        return None
    port, index = of
    t = types[port]
    out: dict[str, Any] = {"of": port, "agg": agg}
    for key in ("label", "unit"):
        if key in column:
            if not isinstance(column[key], str):
                problems.add(where, f"metrics column {name!r}: {key} must be text")
                return None
            out[key] = column[key]
    if "trapped" in column:
        if not isinstance(column["trapped"], bool):
            problems.add(where, f"metrics column {name!r}: trapped must be true or false")
            return None
        out["trapped"] = column["trapped"]
    if "index" in column:
        if index is not None:
            problems.add(
                where, f"metrics column {name!r}: {column['of']!r} already names one entry"
            )
            return None
        index = t.field_index(column["index"]) if isinstance(column["index"], (int, str)) else None
        if index is None or isinstance(column["index"], bool):
            fields = f" or one of {', '.join(t.fields)}" if isinstance(t.fields, tuple) else ""
            length = t.shape[0] if len(t.shape or ()) == 1 else None
            span = f"0..{length - 1}{fields}" if length else "nothing: not a vector"
            problems.add(
                where, f"metrics column {name!r}: index {column['index']!r} must be {span}"
            )
            return None
    if index is not None:
        out["index"] = index
    elif t.shape:
        out["names"] = [c.replace(port, name, 1) for c in t.column_names(port)]
    if agg in ("share", "count"):
        if "value" not in column:
            problems.add(where, f"metrics column {name!r}: agg {agg} needs a 'value'")
            return None
        value = t.label_value(column["value"])
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            labels = f" or one of {', '.join(t.labels)}" if isinstance(t.labels, tuple) else ""
            problems.add(
                where,
                f"metrics column {name!r}: value {column['value']!r} must be a number{labels}",
            )
            return None
        out["value"] = value
    for key in MASKS:
        if key not in column:
            continue
        mask = _series(column[key], types, resolve)
        if mask is None or mask[1] is not None or types[mask[0]].shape:
            problems.add(
                where, f"metrics column {name!r}: {key} {column[key]!r} must name a scalar series"
            )
            return None
        if agg not in ("sum", "count", "count_nonzero", "distinct"):
            problems.add(
                where,
                f"metrics column {name!r}: {key} goes with sum, count, count_nonzero, distinct",
            )
            return None
        out[key] = mask[0]
    return out


def _series(text: Any, types: dict[str, PortType], resolve: Resolver | None):
    if not isinstance(text, str):
        return None
    if text in types:
        return text, None
    found = resolve(text) if resolve is not None else None
    return found if found is not None and found[0] in types else None


def window_metrics(
    series: dict[str, np.ndarray], metrics: dict[str, Any], steps: int
) -> pd.DataFrame:
    """One row per window of steps: ``window``, ``step_start``, ``step_end``, ``steps`` (how
    many steps it holds: fewer in a last, partial window) and each column (``metrics`` as
    ``check_metrics`` resolved it), as counted, not scaled."""
    window = int(metrics.get("window", DEFAULT_WINDOW))
    starts = np.arange(0, steps, window)
    ends = np.minimum(starts + window, steps)
    table: dict[str, Any] = {
        "window": np.arange(len(starts)),
        "step_start": starts,
        "step_end": ends,
        "steps": ends - starts,
    }
    for name, column in (metrics.get("columns") or {}).items():
        values = np.asarray(series[column["of"]])[:steps]
        if column.get("index") is not None:
            values = values[:, column["index"]]
        agg = column.get("agg", "sum")
        if agg == "onsets":
            flag = values.astype(bool)
            values = flag & ~np.concatenate([np.zeros((1, *flag.shape[1:]), bool), flag[:-1]])
            agg = "sum"
        elif agg == "share":
            values = values == column["value"]
            agg = "mean"
        elif agg == "count":
            values = values == column["value"]
            agg = "sum"
        elif agg == "count_nonzero":
            values = values != 0
            agg = "sum"
        elif agg == "changes":
            values = np.concatenate(
                [np.zeros((1, *values.shape[1:]), bool), values[1:] != values[:-1]]
            )
            agg = "sum"
        mask = None
        if "when" in column:
            mask = np.asarray(series[column["when"]])[:steps].astype(bool)
        if "unless" in column:
            unless = ~np.asarray(series[column["unless"]])[:steps].astype(bool)
            mask = unless if mask is None else mask & unless
        if mask is not None and agg != "distinct":
            values = values * mask.reshape(-1, *[1] * (values.ndim - 1))
        reduced = _reduce(values, starts, agg, window, mask)
        if reduced.ndim == 1:
            table[name] = reduced
        else:
            flat = reduced.reshape(len(reduced), int(np.prod(reduced.shape[1:])))  # 0 rows too
            names = column.get("names") or [f"{name}[{k}]" for k in range(flat.shape[1])]
            for k, column_name in enumerate(names):
                table[column_name] = flat[:, k]
    return pd.DataFrame(table)


def _reduce(
    values: np.ndarray, starts: np.ndarray, agg: str, window: int, mask: np.ndarray | None = None
) -> np.ndarray:
    if len(values) == 0:
        return np.zeros((0, *values.shape[1:]))
    if agg == "distinct":  # how many different values each window holds (cells visited)
        kept = np.ones(len(values), bool) if mask is None else mask
        return np.array(
            [len(np.unique(values[s : s + window][kept[s : s + window]], axis=0)) for s in starts],
            np.float64,
        )
    values = values.astype(np.float64)
    if agg == "last":
        ends = np.minimum(starts + window, len(values)) - 1
        return values[ends]
    ufunc = {"sum": np.add, "max": np.maximum, "min": np.minimum, "mean": np.add}[agg]
    reduced = ufunc.reduceat(values, starts, axis=0)
    if agg == "mean":
        lengths = np.diff(np.append(starts, len(values))).reshape(-1, *[1] * (values.ndim - 1))
        reduced = reduced / lengths
    return reduced


def _at(mapping: Any, key: str, default: Location) -> Location:
    at = getattr(mapping, "at", None)
    return at(key) if at else default
