"""People and models side by side: ``appraisal-flow compare RUN_OR_SWEEP...``.

One table of the same measures for any mix of drives (a person at the keys), model runs and
sweeps, each per minute of simulated time so runs of different lengths compare. Every
number is counted from the supervisor's columns of the trace, which every simulator run
records whoever drove, as the backend's default metrics count them, and never from a
graph's own metrics columns: any run compares with any other.

A sweep gives one row per variant: the mean and the standard deviation over its completed
members (as ``sweep-report`` gives them). Runs are read through ``rundir`` (its
``RunView``, as the explorer reads them) only; a folder that is no run, a run still
running, a damaged run.json or a trace without any of the ground truth counted is a
``UserError`` naming it. A measure whose ground truth a run's backend does not offer
(``Truth``: the point robot tells no kinds of solid and has no zones) is ``-`` in its row,
with a note on stderr.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from appraisal_flow import rundir
from appraisal_flow.core.environment import (
    SUPERVISOR,
    TRUTH_METRICS,
    Truth,
    kind_metric,
    left_out_note,
    truth_metrics,
)
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.reports.metrics import metric_sources, window_metrics
from appraisal_flow.sweep.report import spread

KIND, ONSET = Truth.CONTACT_KIND.column, Truth.CONTACT_ONSET.column
# (measure, heading with its unit): each a ground-truth metric (``TRUTH_METRICS``), a count
# (or metres, or seconds) per simulated minute
FIXED = {
    "contacts": "contacts /min",
    "danger_entries": "danger entries /min",
    "cells_visited": "coverage cells /min",
    "distance_m": "distance m/min",
    "stuck_s": "stuck s/min",
}
MEASURED = {column: column for column in FIXED} | {"stuck_s": "stuck_steps"}  # its metric
KINDS_UNTOLD = "kinds_untold"  # in the measures of a run whose backend tells no kinds apart


@dataclass
class Row:
    """One row of the table: a run, or a sweep's variant (one entry per member: its
    simulated minutes and its measures per minute)."""

    name: str
    driver: str
    view: str
    members: list[dict[str, float]] = field(default_factory=list)

    def values(self, column: str) -> list[float]:
        """``column`` over the members; 0 where a member never touched a kind of solid its
        backend tells apart, NaN (``-``) where its backend records no such measure."""
        unseen = 0.0 if column.startswith("contacts_") else np.nan  # a kind never touched: 0
        return [m.get(column, np.nan if KINDS_UNTOLD in m else unseen) for m in self.members]


def measure(directory: Path) -> tuple[dict[str, float], tuple[str, str]]:
    """A run's simulated minutes and measures per minute (a kind of solid only if it was
    touched; a measure its backend gives no ground truth for left out, with a note on
    stderr), and (who drove, their view)."""
    where = Location(str(directory))
    rundir.given_folder(directory, "a run's folder")
    info = rundir.read_run(directory)
    if rundir.run_is_live(info):
        raise UserError(Problem(where, f"the run is still running (pid {info.pid})"))
    if info.status == "running":
        print(f"{directory}: {rundir.killed(info)}; compared as far as it ran", file=sys.stderr)
    if info.dt is None:
        raise UserError(Problem(Location(str(Path(directory) / rundir.RUN_JSON)), "has no dt"))
    files = rundir.RunView(directory)
    prefix = f"{SUPERVISOR}."
    truth = truth_metrics([c.removeprefix(prefix) for c in files.columns if c.startswith(prefix)])
    columns = {name: truth[name] for name in MEASURED.values() if name in truth}
    if not columns:
        message = (
            f"the trace has no column {ONSET} nor other ground truth compare counts "
            "(the supervisor's columns: a run of a simulated robot)"
        )
        raise UserError(Problem(where, message))
    if not files.steps:
        raise UserError(Problem(where, "the run has no steps to compare"))
    tells_kinds = KIND in files.columns and "contacts" in columns
    sources = metric_sources({"columns": columns})
    if tells_kinds:
        sources.append(KIND)
    series = files.read(sources)
    wrong = [c for c in sources if series[c].dtype.kind not in "biuf"]
    if wrong:
        raise UserError(Problem(where, f"the trace's column {wrong[0]} holds no numbers"))
    if tells_kinds:
        touched = series[KIND][series[ONSET].astype(bool)]
        kinds = {name: value for name, value in _kinds(info, directory).items() if value in touched}
        by_kind = {f"contacts_{kind}": kind_metric(value) for kind, value in kinds.items()}
        columns = {"contacts": columns["contacts"], **by_kind, **columns}
    whole = window_metrics(series, {"window": files.steps, "columns": columns}, files.steps)
    counts = whole.iloc[0]
    minutes = files.steps * info.dt / 60
    values = {name: float(counts[name]) / minutes for name in columns if name != "stuck_steps"}
    if "stuck_steps" in columns:
        values["stuck_s"] = float(counts["stuck_steps"]) * info.dt / minutes
    if not all(np.isfinite(v) for v in values.values()):
        raise UserError(Problem(where, "the trace's supervisor columns hold non-finite values"))
    _note_left_out(directory, files.columns, columns, tells_kinds)
    if not tells_kinds:
        values[KINDS_UNTOLD] = 1.0
    return {"minutes": minutes, **values}, driver_of(info)


def _note_left_out(directory: Path, recorded: list[str], columns: dict, tells_kinds: bool):
    """Say on stderr which measures the run's backend gives no ground truth for (``-``)."""
    left_out = [FIXED[name] for name, metric in MEASURED.items() if metric not in columns]
    wanted = metric_sources({"columns": {m: TRUTH_METRICS[m] for m in MEASURED.values()}})
    if not tells_kinds:
        left_out.append("contacts by kind")
        wanted.append(KIND)
    missing = [t for t in Truth if t.column in wanted and t.column not in recorded]
    if left_out:
        note = left_out_note(missing, ", ".join(left_out))
        print(f"{directory}: {note} (shown as -)", file=sys.stderr)


def _kinds(info: rundir.RunInfo, directory: Path) -> dict[str, int]:
    """The kinds of solid the supervisor tells apart, by name, with their values."""
    labels = info.labels.get(KIND)
    if labels is None:
        where = Location(str(Path(directory) / rundir.RUN_JSON))
        raise UserError(Problem(where, f"names no contact kinds (no labels of {KIND})"))
    return {name: labels.low + k for k, name in enumerate(labels.labels) if labels.low + k >= 0}


def driver_of(info: rundir.RunInfo) -> tuple[str, str]:
    """Who drove (``person``, ``agent``, or the model's graph) and what they saw."""
    driver = info.driver
    if driver is None:
        return str(info.graph or "model"), "-"
    return driver.kind, driver.view or "-"


def rows_of(path: Path) -> list[Row]:
    """A run's row, or a sweep's rows (one per variant, over its completed members)."""
    rundir.given_folder(path, "a run's or a sweep's folder")
    if rundir.read_sweep(path) is None and not rundir.member_folders(path):
        runs = [] if rundir.has(path / rundir.RUN_JSON) else rundir.run_folders(path)
        if runs:
            message = (
                f"holds no run but a folder of {len(runs)} runs: give each of them "
                f"({Path(path, '*')}, which the shell spells out as {runs[0]} ...)"
            )
            raise UserError(Problem(Location(str(path)), message))
        values, (driver, view) = measure(path)
        return [Row(str(path), driver, view, [values])]
    rows: dict[str, Row] = {}
    left_out = 0
    for member in rundir.sweep_members(path):
        run = rundir.member_run(path, member.id)
        info = rundir.maybe_run(run) if rundir.has(run) else None
        if info is None or info.status != "completed":
            left_out += 1
            continue
        values, (driver, view) = measure(run)
        row = rows.setdefault(member.variant, Row(f"{path}: {member.variant}", driver, view))
        if driver not in row.driver.split(", "):
            row.driver += f", {driver}"
        row.members.append(values)
    if not rows:
        raise UserError(Problem(Location(str(path)), "the sweep has no completed member"))
    if left_out:
        print(f"{path}: {left_out} member(s) not completed, left out", file=sys.stderr)
    return list(rows.values())


def compare(paths: list[Path]) -> tuple[list[str], list[list[str]]]:
    """The table: headings and one row of cells per run or sweep variant. Every problem
    of every path is reported at once."""
    rows: list[Row] = []
    problems: list[Problem] = []
    for path in paths:
        try:
            rows += rows_of(Path(path))
        except UserError as exc:
            problems += exc.problems
    if problems:
        raise UserError(problems)
    kinds = list(  # the kinds of solid some run touched, in the order first met
        dict.fromkeys(
            c for row in rows for m in row.members for c in m if c.startswith("contacts_")
        )
    )
    order = ["minutes", "contacts", *kinds, *list(FIXED)[1:]]
    headings = ["run", "driver", "view", "runs", "minutes"]
    headings += [FIXED.get(c) or f"{c.removeprefix('contacts_')} contacts /min" for c in order[1:]]
    table = [
        [row.name, row.driver, row.view, str(len(row.members))]
        + [_cell(row.values(c)) for c in order]
        for row in rows
    ]
    return headings, table


def _cell(values: list[float]) -> str:
    """A value, or a sweep variant's mean and standard deviation over its members."""
    mean, sd = spread(values)
    if np.isnan(mean):
        return "-"
    return f"{mean:.2f}" if len(values) == 1 else f"{mean:.2f} ± {sd:.2f}"


def markdown(headings: list[str], table: list[list[str]]) -> str:
    """The table as Markdown (a ``|`` in a name escaped)."""

    def line(cells: list[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return "\n".join([line(headings), "|---" * len(headings) + "|", *map(line, table)]) + "\n"


def print_table(headings: list[str], table: list[list[str]]) -> None:
    """The table on the terminal (as wide as it needs when not on a terminal)."""
    from rich.console import Console
    from rich.table import Table

    shown = Table(*headings, title="per minute of simulated time")
    for cells in table:
        shown.add_row(*cells)
    Console(width=None if sys.stdout.isatty() else 400).print(shown)
