"""The one door to a run: a graph, its robot, its world and its overrides, put together in
one order for every caller (``run`` and ``run --resume``, sweep members, ``drive``,
``validate``, ``render`` and the Gymnasium environments), as ``gymnasium.make`` is one door
to an environment.

The order is what a user's mistakes are told in: first the files (the graph, the robot,
the world), each found where it was named (the command line, ``make``, a run.json, or the
line of the file that named it) and a missing one said alone, before any graph is
checked against it; then the graph's folder goes on the import path (its custom block
modules load the same way everywhere); then the overrides, and the graph is validated
against the robot's ports. The robot file names its backend (``backend:``), which
``Assembly.open`` builds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from appraisal_flow.core.block import find_blocks_beside
from appraisal_flow.core.defaults import find_robot, find_world
from appraisal_flow.core.environment import Environment, open_environment, robot_ports
from appraisal_flow.core.errors import COMMAND_LINE, Location, Problem, UserError
from appraisal_flow.core.files import resolve
from appraisal_flow.core.spec import GraphSpec, load_graph
from appraisal_flow.core.validate import Graph, check_steps, validate, wires_environment


@dataclass(frozen=True)
class Assembly:
    """A graph validated against its robot, with the world it runs in: a run ready to open
    (``open``) and step. ``graph.spec`` is the spec, its overrides applied."""

    graph: Graph
    robot: Path | None  # the robot file given, else the graph's if it wires env
    world: str | None  # the world as given or as the graph names it (run.json's ``world``)
    world_file: Path | None  # None: the graph wires no robot, or names no world
    overrides: dict[str, Any] = field(default_factory=dict)  # the --set values (run.json's)

    @property
    def spec(self) -> GraphSpec:
        return self.graph.spec

    def open(self, gui: bool = False) -> Environment | None:
        """The robot in the world, stepped every ``dt`` of the graph (``gui``: in a window),
        or None for a graph that does not wire ``env``."""
        if self.graph.environment is None or self.world_file is None:
            return None
        return open_environment(self.graph.environment.robot, self.world_file, self.spec.dt, gui)


def assemble(
    graph: str | Path | GraphSpec,
    robot: str | Path | None = None,
    world: str | None = None,
    overrides: Mapping[str, Any] | None = None,
    *,
    where: Location = COMMAND_LINE,
    overrides_where: Mapping[str, Location] | None = None,
    steps: int | None = None,
    structure_only: bool = False,
) -> Assembly:
    """The run of ``graph`` (a bundled name, a file, or a spec built in code) on ``robot``,
    in ``world`` (each None: the graph's own, else the default robot; see the module
    docstring for the order). ``where`` is where the graph, robot and world were given;
    ``overrides_where[key]`` where each override was (default ``where``). ``steps``: the
    run's length, checked against the blocks' params. ``structure_only`` as in
    ``core.validate.validate`` (``validate``: a module not installed is a note)."""
    path = None if isinstance(graph, GraphSpec) else resolve(str(graph), "graph", where)
    given_robot = None if robot is None else find_robot(robot, where=where)
    given_world = None if world is None else find_world(world, where=where)
    spec = graph if path is None else load_graph(path)
    wired = wires_environment(spec)  # the graph's own robot and world matter only then
    robot_file = given_robot or (find_robot(None, spec) if wired else None)
    world_file = given_world or (find_world(None, spec) if wired else None)
    if wired and world_file is None:
        message = "the graph wires the robot (env) but names no world: add 'world:' or pass --world"
        raise UserError(Problem(Location(spec.source, 1, 1), message))
    find_blocks_beside(Path(spec.source))
    overrides = dict(overrides or {})
    at = overrides_where or {}
    spec.set_params((key, value, at.get(key, where)) for key, value in overrides.items())
    ports = robot_ports(robot_file) if wired else None
    validated = validate(spec, ports, structure_only)
    if steps is not None:
        check_steps(validated, steps)
    named = (world if world is not None else spec.world) if wired else None
    return Assembly(validated, robot_file, named, world_file if wired else None, overrides)
