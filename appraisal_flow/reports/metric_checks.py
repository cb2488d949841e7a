"""A graph's metrics section checked against the graph and its backend, before a run (by
``run`` and ``validate``): ``reports.metrics.check_metrics``, completed by the checks it
does not make yet."""

from __future__ import annotations

from typing import Any

from appraisal_flow.core.environment import SUPERVISOR, Environment
from appraisal_flow.core.errors import GraphError, Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.validate import Graph
from appraisal_flow.core.yamlio import YamlList, YamlMap
from appraisal_flow.reports.metrics import check_metrics


def check_run_metrics(spec: GraphSpec, graph: Graph, env: Environment | None) -> dict[str, Any]:
    """The graph's metrics, checked and resolved, with the backend's own added."""
    _names_are_text(spec)
    defaults = env.default_metrics() if env is not None else {}
    types = series_types(graph, env)
    try:
        metrics = check_metrics(spec.metrics, types, spec.source, graph.endpoint, defaults)
    except UserError as exc:
        raise UserError([_in_derived_file(spec, p) for p in exc.problems]) from None
    _plotted_columns_are_scalar(spec, metrics)
    return metrics


def _in_derived_file(spec: GraphSpec, problem: Problem) -> Problem:
    """A problem in a metrics entry a derived graph inherited, at the derived file's line
    (its ``metrics:``, else its ``extends:``), saying where the entry came from: the file
    to fix (drop the entry or bring back what it names) is the one being validated."""
    if problem.location.file == spec.source:
        return problem
    where = spec.where.get("metrics") or spec.where.get("extends") or Location(spec.source, 1, 1)
    hint = "drop it here with 'NAME: null' under metrics"
    return Problem(where, f"{problem.message} (inherited from {problem.location}; {hint})")


def series_types(graph: Graph, env: Environment | None) -> dict[str, Any]:
    """Every series a run can record: the graph's output ports and the supervisor's columns."""
    types = dict(graph.port_types)
    if env is not None:
        types.update({f"{SUPERVISOR}.{k}": t for k, t in env.records().items()})
    return types


# The two checks below belong in appraisal_flow.reports.metrics.check_metrics, whose
# results they complete; until it makes them, run and validate make them here.


def _names_are_text(spec: GraphSpec) -> None:
    """The column names a metrics section lists (plots' ``columns``, ``summary``) are text,
    each at its line (``check_metrics`` looks each name up: a list there would raise)."""
    metrics = spec.metrics
    where = spec.where.get("metrics", Location(spec.source, 1, 1))
    lists = [("summary", metrics.get("summary"))]
    plots = metrics.get("plots")
    if isinstance(plots, dict):
        lists += [
            (f"plot {name!r}: columns", plot.get("columns"))
            for name, plot in plots.items()
            if isinstance(plot, dict)
        ]
    problems = [
        Problem(
            items.at(i) if isinstance(items, YamlList) else where,
            f"{what}: {item!r} is not a column name",
        )
        for what, items in lists
        if isinstance(items, list)
        for i, item in enumerate(items)
        if not isinstance(item, str)
    ]
    if problems:
        raise GraphError(problems)


def _plotted_columns_are_scalar(spec: GraphSpec, metrics: dict[str, Any]) -> None:
    """A plot draws one line per column: a column of a vector port (``--set`` made a
    constant a vector, say) gives one column per entry, which the plot must name."""
    plots = spec.metrics.get("plots")
    if not isinstance(plots, YamlMap):
        return
    problems = []
    for name, plot in plots.items():
        for column in plot.get("columns") or [] if isinstance(plot, dict) else []:
            names = metrics["columns"].get(column, {}).get("names")
            if names:
                message = (
                    f"plot {name!r}: column {column!r} is a vector ({', '.join(names)}): "
                    "pick an entry with 'index' for a line"
                )
                problems.append(Problem(plots.at(name), message))
    if problems:
        raise GraphError(problems)
