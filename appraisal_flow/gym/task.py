"""The task: the reward and the end of an episode, declared as data over named columns.

A task is a mapping (a ``task=`` dict, or a YAML file of the same shape)::

    reward:                       # each step: the sum of weight x value
      env.motion.forward: 0.1     # mm moved forward this step (a sensor's entry)
      supervisor.contact: -1      # each step touching something (ground truth)
      supervisor.zone_entry: -10  # each entry into a forbidden zone
    terminate: []                 # columns that end the episode when true (nonzero)

A column is ``supervisor.<record>`` (the backend's ground truth of the step),
``env.<sensor>`` (the readings after the step) or, in an environment wrapped in a graph,
``<block>.<output>``; a vector's entry by its field name or index (``env.ir.l15``,
``state.state.pleasantness``). Bools count 1 when true. Nothing is evaluated as code: a
name that is no column is an error naming the known ones. The default task names the
ground truth through ``Truth``; on a backend that does not offer a column of it (the
point robot has no zones), that term is left out with a warning, not refused.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from appraisal_flow.core.environment import Truth
from appraisal_flow.core.errors import Location, Problem, Problems, UserError
from appraisal_flow.core.ports import PortType
from appraisal_flow.core.yamlio import YamlList, YamlMap, load_yaml

# The default task: drive forward, touch nothing, keep out of the forbidden zones.
DEFAULT_TASK = {
    "reward": {
        "env.motion.forward": 0.1,  # full speed ahead is 5.1 mm a step on the Khepera: 0.51
        Truth.CONTACT.column: -1.0,
        Truth.ZONE_ENTRY.column: -10.0,
        Truth.DANGER.column: -0.5,
    },
    "terminate": [],
}
KEYS = ("reward", "terminate")


@dataclass(frozen=True)
class Term:
    """One column of a task: its port, the entry read from it (None: the scalar) and its
    weight."""

    column: str
    index: int | None
    weight: float


@dataclass(frozen=True)
class Task:
    """A resolved task: the reward's terms and the columns that end an episode, and what
    of the default task was left out (a note, or None)."""

    reward: tuple[Term, ...]
    terminate: tuple[Term, ...]
    left_out: str | None = None


def load_task(task: Mapping | str | Path | None, columns: Mapping[str, PortType]) -> Task:
    """The task given as a mapping or a YAML file (None: ``DEFAULT_TASK``), checked against
    the known ``columns``; every fault at once, as a ``UserError`` at its place. Of the
    default task, the terms over columns the robot does not offer are left out, with a
    warning that says which."""
    left_out = None
    if task is None:
        task, left_out = _default_task(columns)
    if isinstance(task, (str, Path)):
        data = load_yaml(task, what="task file")
        origin = Location(str(task), 1, 1)
    else:
        data, origin = task, Location("<task>")
    problems = Problems()
    if not isinstance(data, Mapping):
        raise UserError(Problem(origin, "a task is a mapping with reward: and terminate:"))
    for key in data:
        if key not in KEYS:
            problems.add(_at(data, key, origin), f"unknown key {key!r} (known: reward, terminate)")
    weights = data.get("reward", {})
    ends = data.get("terminate", [])
    reward, terminate = [], []
    if not isinstance(weights, Mapping):
        problems.add(_at(data, "reward", origin), "reward: expected a mapping column: weight")
        weights = {}
    for column, weight in weights.items():
        where = _at(weights, column, _at(data, "reward", origin))
        number = _finite(weight)
        if number is None:
            shown = repr(weight)[:80]
            problems.add(where, f"reward {column!r}: expected a finite number, got {shown}")
            continue
        term = _term(column, number, columns, where, problems)
        if term:
            reward.append(term)
    if not isinstance(ends, list):
        problems.add(_at(data, "terminate", origin), "terminate: expected a list of columns")
        ends = []
    for k, column in enumerate(ends):
        where = ends.at(k) if isinstance(ends, YamlList) else origin
        term = _term(column, 1.0, columns, where, problems)
        if term:
            terminate.append(term)
    problems.raise_if_any(UserError)
    return Task(tuple(reward), tuple(terminate), left_out)


def _default_task(columns: Mapping[str, PortType]) -> tuple[dict[str, Any], str | None]:
    """``DEFAULT_TASK`` without the terms over columns the robot does not offer, and a note
    (warned) saying which, or None."""
    known = [name for name in DEFAULT_TASK["reward"] if _column_of(name, columns)]
    missing = [name for name in DEFAULT_TASK["reward"] if name not in known]
    if not missing:
        return DEFAULT_TASK, None
    note = f"the default task leaves out {', '.join(missing)}: the robot offers no such column"
    warnings.warn(note, stacklevel=3)
    reward = {name: DEFAULT_TASK["reward"][name] for name in known}
    return {**DEFAULT_TASK, "reward": reward}, note


def _column_of(name: str, columns: Mapping[str, PortType]) -> str | None:
    """The column ``name`` reads (itself, or the vector column it names an entry of)."""
    column = name
    while column not in columns and "." in column:
        column = column.rpartition(".")[0]
    return column if column in columns else None


def _finite(value: Any) -> float | None:
    """The weight as a float, or None when it is no finite number (a bool is none)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    try:
        number = float(value)
    except OverflowError:  # an int beyond float's range
        return None
    return number if math.isfinite(number) else None


def _at(data: Any, key: Any, default: Location) -> Location:
    return data.at(key) if isinstance(data, YamlMap) else default


def _term(
    name: Any, weight: float, columns: Mapping[str, PortType], where: Location, problems
) -> Term | None:
    """The column ``name`` means: a scalar column, or a vector column's entry."""
    if not isinstance(name, str):
        problems.add(where, f"a column is a name, got {repr(name)[:80]}")
        return None
    column = _column_of(name, columns)
    if column is None:
        known = ", ".join(sorted(columns))
        problems.add(where, f"no column {name[:200]!r} (known: {known})")
        return None
    t, entry = columns[column], name[len(column) + 1 :]
    if not entry:
        if t.shape:
            fields = ", ".join(t.fields) if isinstance(t.fields, tuple) else "an index"
            problems.add(where, f"{name} is {t.describe()}: name one entry ({fields})")
            return None
        return Term(column, None, weight)
    index = t.entry(entry)
    if index is None or len(t.shape or ()) != 1:
        problems.add(where, f"{column} ({t.describe()}) has no entry {entry!r}")
        return None
    return Term(column, index, weight)
