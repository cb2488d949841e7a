"""The graph a drive runs, as data: a ``commands`` block named ``driver`` wired to the motors,
and, with a model, that model in the shadow (every block of it, its motor connections cut).

The graph is YAML text saved as the run's ``graph.yaml`` and named as the run's graph file,
so ``drive --resume`` loads it again like any run's graph.
"""

from __future__ import annotations

from pathlib import Path

from appraisal_flow import rundir
from appraisal_flow.core.defaults import DEFAULT_DT, DEFAULT_WORLD
from appraisal_flow.core.environment import ENV
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.spec import GraphSpec, parse_graph
from appraisal_flow.core.yamlio import load_yaml

DRIVER = "driver"
MOTORS = ("left", "right")


def drive_spec(
    model: GraphSpec | None, robot: Path, world: str | None
) -> tuple[GraphSpec, rundir.Shadow | None]:
    """The drive's graph (its blocks where the model's files wrote them, for errors) and
    the model in the shadow, if any: the endpoints that fed the motors are recorded, with
    the model's own records, beside the person's commands."""
    low, high = motor_range(robot)
    if model is None:
        spec = GraphSpec(name="drive", dt=control_period(robot))
        spec.description = "a person drives the robot through its own sensors and motors"
        spec.world = world or DEFAULT_WORLD
        shadow = None
    else:
        spec, shadow = _shadowed(model, world)
    spec.robot = str(robot)
    spec.add(DRIVER, "commands", low=low, high=high)
    for motor in MOTORS:
        spec.connect(f"{DRIVER}.{motor}", f"{ENV}.{motor}")
    record = [f"{DRIVER}.{m}" for m in MOTORS]
    if shadow is not None:
        record += [shadow.left, shadow.right]
    spec.record = list(dict.fromkeys([*spec.record, *record]))
    return spec, shadow


def as_saved(spec: GraphSpec, out: Path) -> GraphSpec:
    """The graph as the run in ``out`` saves it (``graph.yaml``, its graph file), so that
    ``drive --resume`` loads the same graph from there."""
    return parse_graph(spec.to_yaml(), str(out / rundir.GRAPH))


def _shadowed(model: GraphSpec, world: str | None) -> tuple[GraphSpec, rundir.Shadow]:
    """The model with its connections into the motors removed, and those connections'
    sources as its shadow."""
    if DRIVER in model.blocks:
        where = model.blocks[DRIVER].where
        raise UserError(Problem(where, f"a block is named {DRIVER!r}: the drive's own name"))
    fed = {c.dst_port: c.source for c in model.connections if c.dst == ENV}
    missing = [m for m in MOTORS if m not in fed]
    if missing:
        where = Location(model.source, 1, 1)
        message = f"drives no {' or '.join(f'{ENV}.{m}' for m in missing)}: no model to shadow"
        raise UserError(Problem(where, message))
    spec = GraphSpec(
        name=f"drive-{model.name}",
        description=f"a person drives; {model.name} runs in the shadow",
        dt=model.dt,
        world=world or model.world or DEFAULT_WORLD,
        blocks=dict(model.blocks),
        connections=[c for c in model.connections if c.dst != ENV],
        record=list(model.record),
        metrics=model.metrics,
    )
    return spec, rundir.Shadow(graph=model.name, left=fed["left"], right=fed["right"])


def _robot_data(robot: Path) -> dict:
    data = load_yaml(robot, what="robot file")
    return data if isinstance(data, dict) else {}


def motor_range(robot: Path) -> tuple[float, float]:
    """The motors' command range, as the robot's ports declare it."""
    from appraisal_flow.core.environment import robot_ports

    left = robot_ports(robot).actions["left"]
    return float(left.low), float(left.high)


def control_period(robot: Path) -> float:
    """The robot's control period (its file's ``control.period_s``), else 32 ms."""
    control = _robot_data(robot).get("control")
    period = control.get("period_s") if isinstance(control, dict) else None
    return float(period) if isinstance(period, int | float) and period > 0 else DEFAULT_DT


def outline(robot: Path) -> dict:
    """The robot as the page draws it: its body's diameter and each IR sensor's place and
    heading, from the robot file (a file without them: sensors evenly round a 55 mm body)."""
    data = _robot_data(robot)
    body = data.get("body") if isinstance(data.get("body"), dict) else {}
    ir = data.get("ir") if isinstance(data.get("ir"), dict) else {}
    sensors = [
        {
            "name": str(s.get("name", i)),
            "x_mm": float(s.get("x_mm", 0)),
            "y_mm": float(s.get("y_mm", 0)),
            "heading_deg": float(s.get("heading_deg", 0)),
        }
        for i, s in enumerate(ir.get("sensors") or [])
        if isinstance(s, dict)
    ]
    return {
        "name": str(data.get("name", robot.stem)),
        "diameter_mm": float(body.get("diameter_mm", 55)),
        "sensors": sensors,
    }
