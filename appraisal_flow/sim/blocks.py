"""Simulator blocks: the Khepera's sensors as sources and its motors as a sink.

Each reads what the environment sensed this step (``env.sense`` runs before the
graph) or writes what the environment applies after it (``env.act``). Their port types
come from the robot file (``sims/khepera.yaml``), read once when a graph is validated:
the IR vector's length, top reading and entry names, the camera's width, the motors'
command range.
"""

from __future__ import annotations

from functools import cache
from typing import ClassVar

import numpy as np
from pydantic import Field, model_validator

from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Array, Event, Scalar, Vector
from appraisal_flow.sim.robot import RobotSpec, load_robot


@cache
def robot() -> RobotSpec:
    """The bundled robot file, read once: what the simulator blocks' types are made of."""
    return load_robot()


class KheperaBlock(Block):
    """A block wired to the Khepera backend; checks its types against the robot it drives."""

    environment = "khepera"
    reads: ClassVar[tuple[str, str] | None] = None  # (output port, the sensor it gives)

    def bind(self, env):
        super().bind(env)
        if self.reads is not None:
            port, sensor = self.reads
            mine, robots = self.outputs[port], env.sensors()[sensor]
            if (mine.shape, mine.fields) != (robots.shape, robots.fields):
                raise ValueError(
                    f"{self.name}.{port} is {mine.describe()} but the robot's {sensor} "
                    f"gives {robots.describe()}"
                )


class RobotParams(BlockParams):
    """Params of a simulator block: what it reads of the robot file, as properties."""

    @property
    def sensors(self) -> int:
        return len(robot().ir.sensors)

    @property
    def sensor_names(self) -> tuple[str, ...]:
        return robot().sensor_names

    @property
    def ir_max(self) -> float:
        return robot().ir_max

    @property
    def camera_width(self) -> int:
        return robot().camera.width

    @property
    def command_min(self) -> int:
        return robot().motors.command_min

    @property
    def command_max(self) -> int:
        return robot().motors.command_max


@block("khepera_ir")
class InfraRed(KheperaBlock):
    """The IR proximity sensors, 0 (nothing within range) to the top reading (touching).

    out values: float[sensors] in [0, ir_max]   one entry per sensor of the robot file,
                                                named (Khepera: l90, l45, l15, r15, r45,
                                                r90, rear_r, rear_l; 0..1023)
    """

    class Params(RobotParams):
        count: int | None = Field(
            None, ge=1, description="number of IR sensors, if given checked against the robot's"
        )

        @model_validator(mode="after")
        def _fits_the_robot(self):
            if self.count is not None and self.count != self.sensors:
                raise ValueError(f"the robot has {self.sensors} IR sensors, not {self.count}")
            return self

    values = Out(Vector("sensors", 0, "ir_max", fields="sensor_names"))
    reads = ("values", "ir")

    def step(self):
        return self.env.ir


@block("khepera_camera_row")
class CameraRow(KheperaBlock):
    """The camera's bottom row: one RGB colour per column, left to right.

    out rgb: int[camera_width, 3] in [0, 255]
    """

    class Params(RobotParams):
        width: int | None = Field(
            None, ge=1, description="camera columns, if given checked against the robot's"
        )

        @model_validator(mode="after")
        def _fits_the_robot(self):
            if self.width is not None and self.width != self.camera_width:
                raise ValueError(
                    f"the robot's camera is {self.camera_width} wide, not {self.width}"
                )
            return self

    rgb = Out(Array("camera_width", 3, low=0, high=255, kind="int"))
    reads = ("rgb", "camera_row")

    def step(self):
        return self.env.camera_row().astype("int64")


@block("khepera_motion")
class Motion(KheperaBlock):
    """What the robot moved over the last step (an optic-flow or ground sensor), and what its
    wheels were driven to move (the wheel encoders).

    out motion:    float[3: forward, lateral, rotation]   mm, mm (left +), rad (ccw +)
    out travel:    float[2: left, right]   mm each wheel's contact point actually moved
    out commanded: float[2: left, right]   mm each wheel was driven (command x speed x dt)

    Travel short of the command means the robot pushed against something: a plate the IR
    sensors cannot see shows here.
    """

    motion = Out(Vector(fields=("forward", "lateral", "rotation")))
    travel = Out(Vector(fields=("left", "right")))
    commanded = Out(Vector(fields=("left", "right")))

    def bind(self, env):
        super().bind(env)
        spec = env.spec
        self.half_base = spec.wheels.base_mm / 2
        self.per_command = spec.motors.mm_per_s_per_unit * env.dt

    def step(self):
        motion, env, per_command = self.env.motion, self.env, self.per_command
        forward, _, rotation = motion.tolist()
        turn = rotation * self.half_base
        travel = np.array([forward - turn, forward + turn])
        commanded = np.array([env.left * per_command, env.right * per_command])
        return motion, travel, commanded


@block("khepera_danger")
class Danger(KheperaBlock):
    """The supervisor's danger signal: true while inside a forbidden zone (river, green).

    out danger: bool
    """

    danger = Out(Event())

    def step(self):
        return bool(self.env.danger)


@block("khepera_motors")
class Motors(KheperaBlock):
    """Wheel commands, applied after the step, in the robot's range.

    Khepera: -20..20, 1 unit = 8 mm/s of wheel surface speed.

    in left, right: float in [command_min, command_max]   rounded; out of range is clamped
                                                           and counted
    """

    Params = RobotParams

    left = In(Scalar("command_min", "command_max"))
    right = In(Scalar("command_min", "command_max"))

    def bind(self, env):
        super().bind(env)
        for port, command in env.motors().items():
            mine = self.inputs[port]
            if (mine.low, mine.high) != (command.low, command.high):
                raise ValueError(
                    f"{self.name}.{port} is {mine.describe()} but the robot's {port} motor "
                    f"takes {command.describe()}"
                )

    def step(self, left, right):
        self.env.set_motors(left, right)
