"""Per-window metrics: summaries of recorded series, declared as data in the graph.

A graph's ``metrics`` section names the window and the columns::

    metrics:
      window: 1000
      columns:
        hit_onsets: {of: hits.onset, agg: sum}
        reflex_share: {of: selector.source, agg: share, value: 0}
      plots:
        hits: {columns: [hit_onsets], title: Hits per window}

``of`` names an output port (``block.port``, a subgraph's exposed output, or one named
entry ``body.pattern.front``) or a supervisor column (``supervisor.contact_onset``); a
vector port is summarised entry by entry unless ``index`` picks one entry (by position or
by field name: ``index: front``). ``count`` counts the steps where ``of`` equals ``value``
(a number, or the label of an int's value: ``value: turn_left``); ``when`` (another series)
keeps only the steps where it is true, e.g. hits by side: ``{of: hits.side, agg: count,
value: 1, when: hits.onset}``.

``check_metrics`` checks a section against the graph's port types and returns it resolved
(ports, integer indexes, numeric values), which is what ``window_metrics`` computes from.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd

from appraisal_flow.core.errors import GraphError, Location, Problems
from appraisal_flow.core.ports import PortType
from appraisal_flow.core.spec import NAME
from appraisal_flow.core.yamlio import location_of

AGGREGATES = (
    "sum", "mean", "max", "min", "last", "onsets", "share", "count", "count_nonzero",
    "changes", "distinct",
)  # fmt: skip
COLUMN_KEYS = ("of", "agg", "value", "index", "when")
DEFAULT_WINDOW = 1000
Resolver = Callable[[str], "tuple[str, int | None] | None"]


def metric_sources(metrics: dict[str, Any]) -> list[str]:
    """The series the (resolved) metrics read, so the runner records them."""
    columns = metrics.get("columns") or {}
    return [
        series
        for c in columns.values()
        if isinstance(c, dict)
        for series in (c.get("of"), c.get("when"))
        if isinstance(series, str)
    ]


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
        if key not in ("window", "columns", "plots", "summary"):
            problems.add(
                _at(metrics, key, top),
                f"metrics: unknown key {key!r} (use window, columns, plots, summary)",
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
        column = _column(name, column, types, resolve, where, problems)
        if column is not None:
            resolved[name] = column
    known = {**columns, **added}
    plots = metrics.get("plots") or {}
    if not isinstance(plots, dict):
        problems.add(_at(metrics, "plots", top), "metrics.plots must map a file name to {columns}")
        plots = {}
    for name, plot in plots.items():
        where = _at(plots, name, top)
        if not isinstance(name, str) or not NAME.match(name) or "." in name:
            problems.add(where, f"plot name {name!r} must be an identifier (it names a file)")
        cols = plot.get("columns") if isinstance(plot, dict) else None
        if not isinstance(cols, list) or not cols or any(c not in known for c in cols):
            problems.add(where, f"plot {name!r}: columns must list metrics columns")
        elif isinstance(plot, dict):
            for key, value in plot.items():
                if key not in ("columns", "title", "ylabel"):
                    problems.add(where, f"plot {name!r}: unknown key {key!r}")
                elif key != "columns" and not isinstance(value, str):
                    problems.add(where, f"plot {name!r}: {key} must be text")
    summary = metrics.get("summary", [])
    if not isinstance(summary, list) or any(
        not isinstance(c, str) or c not in known for c in summary
    ):
        problems.add(_at(metrics, "summary", top), "metrics.summary must list metrics columns")
    problems.raise_if_any(GraphError)
    return {**metrics, "window": window, "columns": resolved}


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
    if "when" in column:
        when = _series(column["when"], types, resolve)
        if when is None or when[1] is not None or types[when[0]].shape:
            problems.add(
                where, f"metrics column {name!r}: when {column['when']!r} must name a scalar series"
            )
            return None
        if agg not in ("sum", "count", "count_nonzero"):
            problems.add(
                where, f"metrics column {name!r}: when goes with sum, count, count_nonzero"
            )
            return None
        out["when"] = when[0]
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
    """One row per window of steps: ``window``, ``step_start``, ``step_end`` and each column
    (``metrics`` as ``check_metrics`` resolved it)."""
    window = int(metrics.get("window", DEFAULT_WINDOW))
    starts = np.arange(0, steps, window)
    table: dict[str, Any] = {
        "window": np.arange(len(starts)),
        "step_start": starts,
        "step_end": np.minimum(starts + window, steps),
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
        if "when" in column:
            mask = np.asarray(series[column["when"]])[:steps].astype(bool)
            values = values * mask.reshape(-1, *[1] * (values.ndim - 1))
        reduced = _reduce(values, starts, agg, window)
        if reduced.ndim == 1:
            table[name] = reduced
        else:
            flat = reduced.reshape(len(reduced), -1)
            names = column.get("names") or [f"{name}[{k}]" for k in range(flat.shape[1])]
            for k, column_name in enumerate(names):
                table[column_name] = flat[:, k]
    return pd.DataFrame(table)


def _reduce(values: np.ndarray, starts: np.ndarray, agg: str, window: int) -> np.ndarray:
    if len(values) == 0:
        return np.zeros((0, *values.shape[1:]))
    if agg == "distinct":  # how many different values each window holds (cells visited)
        return np.array(
            [len(np.unique(values[s : s + window], axis=0)) for s in starts], np.float64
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
