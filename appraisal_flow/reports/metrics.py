"""Per-window metrics: summaries of recorded series, declared as data in the graph.

A graph's ``metrics`` section names the window and the columns::

    metrics:
      window: 1000
      columns:
        hit_onsets: {of: hits.onset, agg: sum}
        reflex_share: {of: selector.source, agg: share, value: 0}
      plots:
        hits: {columns: [hit_onsets], title: Hits per window}

``of`` names a recorded port or a supervisor column (``supervisor.contact_onset``);
a vector port is summarised element-wise unless ``index`` picks one element. ``count``
counts the steps where ``of`` equals ``value``; ``when`` (another series) keeps only the
steps where it is true, e.g. hits by side: ``{of: hits.side, agg: count, value: 1,
when: hits.onset}``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from appraisal_flow.core.errors import GraphError, Location, Problems
from appraisal_flow.core.yamlio import location_of

AGGREGATES = ("sum", "mean", "max", "min", "last", "onsets", "share", "count", "count_nonzero")
DEFAULT_WINDOW = 1000


def metric_sources(metrics: dict[str, Any]) -> list[str]:
    """The series the metrics read, so the runner records them."""
    columns = metrics.get("columns") or {}
    return [
        series
        for c in columns.values()
        if isinstance(c, dict)
        for series in (c.get("of"), c.get("when"))
        if isinstance(series, str)
    ]


def check_metrics(metrics: dict[str, Any], available: set[str], source: str) -> None:
    """Report every malformed column of a ``metrics`` section as a file:line problem."""
    problems = Problems()
    top = location_of(metrics, Location(source))
    window = metrics.get("window", DEFAULT_WINDOW)
    if isinstance(window, bool) or not isinstance(window, int) or window < 1:
        problems.add(
            _at(metrics, "window", top),
            f"metrics.window must be a whole number >= 1, got {window!r}",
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
    for name, column in columns.items():
        where = _at(columns, name, top)
        if not isinstance(column, dict) or "of" not in column:
            problems.add(where, f"metrics column {name!r} needs 'of' (a recorded port) and 'agg'")
            continue
        unknown = set(column) - {"of", "agg", "value", "index", "when"}
        if unknown:
            problems.add(where, f"metrics column {name!r}: unknown keys {sorted(unknown)}")
        if column["of"] not in available:
            problems.add(
                where, f"metrics column {name!r}: no port or supervisor column {column['of']!r}"
            )
        if column.get("agg", "sum") not in AGGREGATES:
            problems.add(
                where, f"metrics column {name!r}: agg must be one of {', '.join(AGGREGATES)}"
            )
        if column.get("agg") in ("share", "count") and "value" not in column:
            problems.add(where, f"metrics column {name!r}: agg {column['agg']} needs a 'value'")
        if "when" in column and column["when"] not in available:
            problems.add(where, f"metrics column {name!r}: no series {column['when']!r} for when")
        if "when" in column and column.get("agg", "sum") not in ("sum", "count", "count_nonzero"):
            problems.add(
                where, f"metrics column {name!r}: when goes with sum, count, count_nonzero"
            )
    plots = metrics.get("plots") or {}
    if not isinstance(plots, dict):
        problems.add(_at(metrics, "plots", top), "metrics.plots must map a file name to {columns}")
        plots = {}
    for name, plot in plots.items():
        cols = plot.get("columns") if isinstance(plot, dict) else None
        if not isinstance(cols, list) or any(c not in columns for c in cols):
            problems.add(_at(plots, name, top), f"plot {name!r}: columns must list metrics columns")
    problems.raise_if_any(GraphError)


def window_metrics(
    series: dict[str, np.ndarray], metrics: dict[str, Any], steps: int
) -> pd.DataFrame:
    """One row per window of steps: ``window``, ``step_start``, ``step_end`` and each column."""
    window = int(metrics.get("window", DEFAULT_WINDOW))
    starts = np.arange(0, steps, window)
    table: dict[str, Any] = {
        "window": np.arange(len(starts)),
        "step_start": starts,
        "step_end": np.minimum(starts + window, steps),
    }
    for name, column in (metrics.get("columns") or {}).items():
        values = np.asarray(series[column["of"]])[:steps]
        if "index" in column:
            values = values[:, int(column["index"])]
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
        if "when" in column:
            values = values * np.asarray(series[column["when"]])[:steps].astype(bool)
        reduced = _reduce(values, starts, agg, window)
        if reduced.ndim == 1:
            table[name] = reduced
        else:
            for k in range(reduced.shape[1]):
                table[f"{name}[{k}]"] = reduced[:, k]
    return pd.DataFrame(table)


def _reduce(values: np.ndarray, starts: np.ndarray, agg: str, window: int) -> np.ndarray:
    if len(values) == 0:
        return np.zeros((0, *values.shape[1:]))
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
