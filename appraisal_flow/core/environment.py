"""The boundary between a graph and a simulator (or a real robot): what a backend provides.

A backend is a source of named, typed sensor readings and a sink of named motor commands,
in Gymnasium's shape: ``observations()`` and ``actions()`` declare the ports (from the robot
file), ``reset(seed)`` gives the first readings and ``step(action)`` applies one control
period's commands and gives the next readings with the supervisor's ground truth for that
step. A graph wires the ports by name through the reserved node ``env``
(``env.ir -> reflex.ir``, ``decision.left -> env.left``); no block reads a backend.

A robot file names its backend (``backend: pybullet``): an entry point in the group
``appraisal_flow.environments`` or an import path ``pkg.module:Class``. The class offers
``Backend.ports(robot)`` (the ports, from the robot file alone, so a graph is validated
against a robot without building a simulator) and ``Backend.open(robot, world, dt, gui)``
(the environment). Adding a backend is one
module and one entry point; ``appraisal_flow.testing.check_environment`` checks one.

The ground truth is declared too: ``Truth`` names the columns the framework knows (pose,
contacts by kind, zone entries, danger, ...), each with its kind and each optional. A
backend's ``records()`` says which it offers; what reads a run (the reports, ``compare``,
the Gymnasium tasks, the default metrics, ``truth_metrics``) names them through ``Truth``
and leaves out, with a note (``left_out_note``), what a run's backend did not offer.
"""

from __future__ import annotations

import importlib
import tempfile
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from enum import Enum
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
import yaml

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.ports import PortType, index_of
from appraisal_flow.core.yamlio import YamlMap, load_yaml

ENTRY_POINT_GROUP = "appraisal_flow.environments"
ENV = "env"  # the node a graph wires sensors from and motors to
SUPERVISOR = "supervisor"  # the node a trace, a metric and a task name the ground truth by
DEFAULT_BACKEND = "pybullet"


@runtime_checkable
class Environment(Protocol):
    """What a backend instance offers; see the module docstring."""

    out_of_range: str  # "clip": actions outside their range are clipped; "refuse": ValueError

    def observations(self) -> dict[str, PortType]:
        """Each sensor port with its type (``ir``: float[8] named l90..rear_l, grouped)."""

    def actions(self) -> dict[str, PortType]:
        """Each motor port with its range (``left``, ``right``: -20..20)."""

    def records(self) -> dict[str, PortType]:
        """The supervisor's per-step ground-truth columns (pose, contacts, zones, ...):
        the ``Truth`` it offers, each of its kind, and any of its own; int columns name
        their values (``labels``). Controllers never see them."""

    def reset(self, seed: int | np.random.SeedSequence) -> Mapping[str, Any]:
        """Put the world back to its start, every random draw from ``seed``; the readings
        for the first step."""

    def step(self, action: Mapping[str, Any]) -> tuple[Mapping[str, Any], Mapping[str, Any]]:
        """Apply the commands for one control period: the readings for the next step (a
        backend may compute one when it is first read) and this step's ground truth (a
        Mapping valid until the next step, whose ``copy()`` gives a dict to keep: a dict
        is one)."""

    def take_records(self) -> dict[str, np.ndarray]:
        """The ground truth of the steps since the last call, one array per column, then
        forget it (a long run writes it out piece by piece)."""

    def default_metrics(self) -> dict[str, dict[str, Any]]:
        """Metric columns every run on this backend gets (``contacts``, ...), in the graph's
        metrics format over ``supervisor.<column>``."""

    def state(self) -> dict[str, np.ndarray]:
        """Everything that changes while running (physics, pose, counters, its random
        generator), as named arrays; with ``load_state`` it continues bit for bit."""

    def load_state(self, state: dict[str, np.ndarray]) -> Mapping[str, Any]:
        """Restore what ``state()`` gave, into an environment built from the same files;
        the readings for the coming step. A state that does not fit is a ``ValueError``
        naming what is wrong, and leaves the environment as it was."""

    def identity(self) -> dict[str, str]:
        """Content hashes of the files it was built from (``world``, ``robot``): a
        checkpoint made from other files is refused."""

    def world_map(self) -> dict[str, Any]:
        """The world as plain data for the reports (floor size and colour, border, shapes
        with kind, name, colour, centre, size or radius, yaw, height, solid or forbidden:
        the format of ``appraisal_flow.reports.maps``), which a run keeps as ``map.json``."""

    def close(self) -> None:
        """Release the simulator; a second call does nothing."""


class Truth(Enum):
    """A ground-truth column the framework knows: its name in ``records()`` (``key``), its
    kind, whether its int values are named (``labelled``: the reports and ``compare`` read
    the names) and what it means. Every one is optional; a backend may record others too.
    ``Truth.X.column`` is its name in a trace, a metric and a task (``supervisor.x``)."""

    X = ("x", "float", False, "m: the robot's centre along the world's x axis")
    Y = ("y", "float", False, "m: the robot's centre along the world's y axis")
    THETA = ("theta", "float", False, "rad in (-pi, pi]: the heading, counter-clockwise from x")
    CONTACT = ("contact", "bool", False, "touching a solid")
    CONTACT_ONSET = ("contact_onset", "bool", False, "touching now, not on the step before")
    CONTACT_ELEMENT = ("contact_element", "int", True, "the element touched (-1: none)")
    CONTACT_KIND = ("contact_kind", "int", True, "the touched element's kind (-1: none)")
    STUCK = ("stuck", "bool", False, "commanded to move, but (almost) did not")
    ZONE = ("zone", "int", True, "the forbidden zone the robot is in (-1: none)")
    ZONE_ENTRY = ("zone_entry", "bool", False, "entered a forbidden zone on this step")
    DANGER = ("danger", "bool", False, "the danger signal sent to the robot")
    DISTANCE = ("distance", "float", False, "m the centre travelled on this step")
    SPINNING = ("spinning", "bool", False, "turning on the spot")
    CELL = ("cell", "int", False, "the coverage grid's cell the centre is in")
    OBSTACLES_NEAR = ("obstacles_near", "int", False, "obstacles near the robot")

    def __init__(self, key: str, kind: str, labelled: bool, meaning: str):
        self.key, self.kind, self.labelled, self.meaning = key, kind, labelled, meaning

    @property
    def column(self) -> str:
        """Its name in a trace, a metric and a task: ``supervisor.<key>``."""
        return f"{SUPERVISOR}.{self.key}"

    @property
    def words(self) -> str:
        """Its name as a reader says it: ``zone entry``."""
        return self.key.replace("_", " ")


POSE = (Truth.X, Truth.Y, Truth.THETA)

# The metric columns of the ground truth, in the graph's metrics format: each a run gets
# when its backend offers the columns it reads (``truth_metrics``).
TRUTH_METRICS: dict[str, dict[str, Any]] = {
    "contacts": {"of": Truth.CONTACT_ONSET.column, "agg": "sum"},
    "contact_steps": {"of": Truth.CONTACT.column, "agg": "sum"},
    "stuck_steps": {"of": Truth.STUCK.column, "agg": "sum", "trapped": True},
    "danger_entries": {"of": Truth.ZONE_ENTRY.column, "agg": "sum"},
    "danger_steps": {"of": Truth.DANGER.column, "agg": "sum"},
    "distance_m": {"of": Truth.DISTANCE.column, "agg": "sum"},
    "spin_steps": {"of": Truth.SPINNING.column, "agg": "sum", "trapped": True},
    "cells_visited": {"of": Truth.CELL.column, "agg": "distinct"},
    "free_cells_visited": {
        "of": Truth.CELL.column,
        "agg": "distinct",
        "unless": Truth.DANGER.column,
    },
    "obstacles_near": {"of": Truth.OBSTACLES_NEAR.column, "agg": "mean"},
}


def kind_metric(kind: str | int) -> dict[str, Any]:
    """The metric column counting the contacts with one kind of solid (its label, or its
    value as a trace holds it)."""
    onset, of = Truth.CONTACT_ONSET.column, Truth.CONTACT_KIND.column
    return {"of": of, "agg": "count", "value": kind, "when": onset}


def truth_metrics(offered: Collection[str], kinds: Iterable[str] = ()) -> dict[str, Any]:
    """The metric columns a run gets from the ground truth its backend offers (``offered``:
    the keys of its ``records()``): each of ``TRUTH_METRICS`` whose columns it records, then
    ``contacts_<kind>`` for each kind of solid its ``contact_kind`` names (``kinds``)."""
    recorded = {f"{SUPERVISOR}.{key}" for key in offered}
    out = {
        name: dict(column)
        for name, column in TRUTH_METRICS.items()
        if recorded.issuperset(column[k] for k in ("of", "unless") if k in column)
    }
    if {Truth.CONTACT_KIND.column, Truth.CONTACT_ONSET.column} <= recorded:
        out |= {f"contacts_{kind}": kind_metric(kind) for kind in kinds}
    return out


def offered(records: Mapping[str, PortType]) -> list[Truth]:
    """The ground truth a backend offers: the ``Truth`` among its ``records()``."""
    return [t for t in Truth if t.key in records]


def not_offered(wanted: Iterable[Truth], columns: Collection[str]) -> list[Truth]:
    """Those of ``wanted`` that a run's trace (its ``columns``) does not hold."""
    return [t for t in wanted if t.column not in columns]


def left_out_note(missing: Iterable[Truth], parts: str) -> str:
    """The one wording of what is left out for want of ground truth: ``its backend records
    no zone entry, danger: the danger measures are left out``."""
    said = f"its backend records no {', '.join(t.words for t in missing)}"
    return f"{said}: {parts} left out" if parts else said


class Watched:
    """An environment that keeps its last step's readings and ground truth, for whoever
    steps a runner around it and reads them after (a drive's page, a Gymnasium wrapper);
    every other attribute is the environment's."""

    def __init__(self, env: Environment):
        self._env = env
        self.readings: Mapping[str, Any] = {}
        self.truth: Mapping[str, Any] = {}

    def reset(self, seed):
        self.readings, self.truth = self._env.reset(seed), {}
        return self.readings

    def step(self, action):
        self.readings, self.truth = self._env.step(action)
        return self.readings, self.truth

    def __getattr__(self, name: str) -> Any:
        return getattr(self._env, name)


@dataclass(frozen=True)
class EnvironmentPorts:
    """A robot's ports, as a graph is validated against them: which file, which backend."""

    robot: Path
    backend: str
    observations: Mapping[str, PortType]
    actions: Mapping[str, PortType]


def backend_of(robot: Path) -> tuple[str, type]:
    """The backend the robot file names (its ``backend:``), loaded: (name, class)."""
    data = load_yaml(robot, what="robot file")
    name = data.get("backend", DEFAULT_BACKEND) if isinstance(data, dict) else DEFAULT_BACKEND
    where = data.value_at("backend") if isinstance(data, YamlMap) and "backend" in data else None
    where = where or Location(str(robot), 1, 1)
    if not isinstance(name, str) or not name:
        raise UserError(Problem(where, f"backend: expected a name, got {name!r}"))
    backend = _load_backend(name, where)
    missing = [m for m in ("ports", "open") if not callable(getattr(backend, m, None))]
    if missing:
        message = f"backend {name!r} is not a backend: it has no {' or '.join(missing)}()"
        raise UserError(Problem(where, message))
    return name, backend


def _load_backend(name: str, where: Location) -> type:
    if ":" in name:
        module_name, _, attr = name.partition(":")
        try:
            module = importlib.import_module(module_name)
        except (Exception, SystemExit) as exc:  # the user's code failing is theirs to see
            raise UserError(
                Problem(where, f"backend {name!r}: cannot import {module_name!r}: {exc}")
            ) from None
        backend = getattr(module, attr, None)
        if backend is None:
            raise UserError(Problem(where, f"backend {name!r}: {module_name} has no {attr!r}"))
        return backend
    found = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    if name not in found:
        known = ", ".join(sorted(found)) or "none"
        raise UserError(Problem(where, f"no backend {name!r} (known: {known})"))
    try:
        return found[name].load()
    except Exception as exc:  # an installed plugin that does not load
        raise UserError(Problem(where, f"backend {name!r} does not load: {exc}")) from None


def robot_ports(robot: Path) -> EnvironmentPorts:
    """The ports of the robot in this file, by its backend, without building a simulator."""
    name, backend = backend_of(robot)
    observations, actions = backend.ports(robot)
    for what, ports in (("sensor", observations), ("motor", actions)):
        wrong = [p for p, t in dict(ports).items() if not isinstance(t, PortType) or not t.resolved]
        if wrong:
            where = Location(str(robot), 1, 1)
            message = f"backend {name!r} gives {what} {wrong[0]!r} no resolved port type"
            raise UserError(Problem(where, message))
    return EnvironmentPorts(Path(robot), name, dict(observations), dict(actions))


def robot_with(robot: Path, overrides: Mapping[str, Any], where: Mapping[str, Location]) -> str:
    """The text of the robot file ``robot`` with each override set, checked by its backend
    as any robot file is: what a sweep variant's ``robot_set`` runs on.

    A key is the file's own keys, dotted (``ir.rays_per_sensor``); a number picks a list's
    entry (``ir.sensors.0.heading_deg``); the last key may be one the file leaves at its
    default. Every problem, a key that leads nowhere or a value the robot file's schema
    refuses, is reported at the override it concerns (``where[key]``)."""
    data = _plain(load_yaml(robot, what="robot file"))
    problems = []
    for key, value in overrides.items():
        fault = _set_key(data, key, _plain(value))
        if fault:
            problems.append(Problem(where.get(key, Location(str(robot))), f"{key}: {fault}"))
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    with tempfile.TemporaryDirectory(prefix="robot-set-") as scratch:
        path = Path(scratch) / Path(robot).name
        path.write_text(text, encoding="utf-8")
        try:
            robot_ports(path)
        except UserError as exc:  # and the keys that led nowhere: every problem at once
            problems += [_blamed(p, path, overrides, where) for p in exc.problems]
    if problems:
        raise UserError(problems)
    return text


def _set_key(data: Any, key: str, value: Any) -> str | None:
    """Set the entry at the dotted ``key`` inside ``data``; why not, or None when it was."""
    parts = key.split(".")
    if not all(parts):
        return "expected keys of the robot file, dotted: ir.rays_per_sensor"
    node = data
    for depth, part in enumerate(parts):
        last, shown = depth == len(parts) - 1, ".".join(parts[:depth]) or "the robot file"
        if isinstance(node, dict):
            if part not in node and not last:
                return f"{shown} has no key {part!r} (keys: {', '.join(map(str, node))})"
            if last:
                node[part] = value
            else:
                node = node[part]
        elif isinstance(node, list):
            index = index_of(part)
            if index is None or index >= len(node):
                return f"{shown} is a list of {len(node)}: {part!r} is not an index of it"
            if last:
                node[index] = value
            else:
                node = node[index]
        else:
            return f"{shown} is a value ({node!r}): it has no key {part!r}"
    return None


def _blamed(problem: Problem, file: Path, overrides: Mapping[str, Any], where) -> Problem:
    """A problem found in the overridden robot file, moved to the override it concerns: the
    one whose key its path starts with (or that starts with its path), else the first."""
    if problem.location.file != str(file) or not overrides:
        return problem
    message = problem.message
    for prefix in ("unknown key '", "missing key '"):
        message = message.removeprefix(prefix)
    path = message.split(":")[0].split("'")[0].split(" ")[0].replace("[", ".").replace("]", "")
    related = [
        key
        for key in overrides
        if path == key or path.startswith(key + ".") or key.startswith(path + ".")
    ]
    key = max(related, key=len) if related else next(iter(overrides))
    said = problem.message if path == key else f"{key}: {problem.message}"
    return Problem(where.get(key, problem.location), said)


def _plain(value: Any) -> Any:
    """Loaded YAML (mappings and lists that know their lines) as plain data to dump."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def open_environment(robot: Path, world: Path | str, dt: float, gui: bool = False) -> Environment:
    """The robot in this file, in this world, stepped every ``dt`` seconds."""
    _, backend = backend_of(robot)
    return backend.open(Path(robot), world, dt=dt, gui=gui)
