"""Simulator blocks: the Khepera's sensors as sources and its motors as a sink.

Each reads what the environment sensed this step (``env.sense`` runs before the
graph) or writes what the environment applies after it (``env.act``).
"""

from __future__ import annotations

from pydantic import Field

from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Array, Event, Scalar, Vector


class KheperaBlock(Block):
    """A block wired to the Khepera backend; checks its sizes against the robot file."""

    environment = "khepera"


@block("khepera_ir")
class InfraRed(KheperaBlock):
    """The 8 IR proximity sensors, 0 (nothing within range) to 1023 (touching).

    out values: float[8] in [0, 1023]   sensors 0-5 front (left to right), 6-7 rear
    """

    class Params(BlockParams):
        count: int = Field(8, ge=1, le=64, description="number of IR sensors on the robot")

    values = Out(Vector("count", 0, 1023))

    def bind(self, env):
        super().bind(env)
        if len(env.spec.ir.sensors) != self.params.count:
            raise ValueError(
                f"robot has {len(env.spec.ir.sensors)} IR sensors, "
                f"block expects {self.params.count}"
            )

    def step(self):
        return self.env.ir


@block("khepera_camera_row")
class CameraRow(KheperaBlock):
    """The camera's bottom row: one RGB colour per column, left to right.

    out rgb: int[width, 3] in [0, 255]
    """

    class Params(BlockParams):
        width: int = Field(160, ge=1, le=4096, description="camera columns")

    rgb = Out(Array("width", 3, low=0, high=255, kind="int"))

    def step(self):
        return self.env.camera_row().astype("int64")


@block("khepera_motion")
class Motion(KheperaBlock):
    """What the robot actually moved over the last step (an optic-flow or ground sensor).

    out motion: float[3]   forward mm, lateral mm (left +), rotation rad (counter-clockwise +)
    """

    motion = Out(Vector(3))

    def step(self):
        return self.env.motion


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
    """Wheel commands, -20..20 per wheel (1 unit = 8 mm/s), applied after the step.

    in left, right: float in [-20, 20]   rounded; out of range is clamped and counted
    """

    left = In(Scalar(-20, 20))
    right = In(Scalar(-20, 20))

    def step(self, left, right):
        self.env.set_motors(left, right)
