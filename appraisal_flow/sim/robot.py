"""A robot file (``sims/robots/<name>.yaml``) as a validated model.

Every number about a robot lives in its YAML file; code reads it from here, converted to
SI units (metres, radians) by the properties at the bottom of ``RobotSpec``. The file's
``groups`` name its IR sensors by role (``front``, ``left``, ...): graphs pick sensors by
those roles, so one graph drives every robot whose file declares them.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from appraisal_flow.core.defaults import find_robot
from appraisal_flow.core.ports import Array, Event, PortType, Scalar, Vector
from appraisal_flow.core.yamlio import FieldError, Located, load_model

# Sane ranges for a small wheeled robot: each a generous bound on what a real one has, so
# a mistyped number is refused at its line rather than met by PyBullet mid-run.
Millimetres = Annotated[float, Field(ge=0.01, le=10_000)]  # 10 micrometres to 10 m
Offset = Annotated[float, Field(ge=-10_000, le=10_000)]  # mm from the robot's centre
Angle = Annotated[float, Field(ge=-360, le=360)]  # degrees
MAX_PIXELS = 1024  # camera width and height


class Spec(BaseModel):
    """Base for the file's sections: unknown keys are errors, numbers finite."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Body(Spec):
    diameter_mm: Millimetres
    height_mm: Millimetres
    mass_kg: float = Field(ge=0.001, le=1000)
    ground_clearance_mm: float = Field(
        ge=0, le=10_000, description="gap between floor and body shell"
    )


class Wheels(Spec):
    radius_mm: Millimetres
    base_mm: Millimetres = Field(description="distance between the two wheels")


class Motors(Spec):
    command_min: int = Field(ge=-1_000_000, le=1_000_000)
    command_max: int = Field(ge=-1_000_000, le=1_000_000)
    mm_per_s_per_unit: float = Field(
        gt=0, le=10_000, description="wheel surface speed per command unit"
    )

    @model_validator(mode="after")
    def _range(self) -> Motors:
        if self.command_min >= self.command_max:
            raise FieldError([(("command_max",), "must be above command_min")])
        return self


class ResponsePoint(Spec):
    distance_mm: float = Field(ge=0, le=100_000)
    value: float = Field(ge=-1e9, le=1e9)


class NoisePoint(Spec):
    distance_mm: float = Field(ge=0, le=100_000)
    relative_sd: float = Field(ge=0, le=10)


class Sensor(Spec):
    name: str = Field(
        min_length=1, max_length=100, description="names the sensor's entry in the IR vector"
    )
    x_mm: Offset
    y_mm: Offset
    heading_deg: Angle


def _not_increasing(points: list, what: str) -> list[tuple[tuple, str]]:
    """A fault at each table row whose distance does not exceed the row before it."""
    return [
        (
            (what, i, "distance_mm"),
            f"{b.distance_mm:g} after {a.distance_mm:g}: {what} distances must increase",
        )
        for i, (a, b) in enumerate(zip(points, points[1:]), start=1)
        if b.distance_mm <= a.distance_mm
    ]


class Infrared(Spec):
    height_mm: Millimetres
    range_mm: Millimetres
    response: list[ResponsePoint] = Field(min_length=2, max_length=1000)
    noise: list[NoisePoint] = Field(min_length=1, max_length=1000)
    sensors: list[Sensor] = Field(min_length=1, max_length=64)
    rays_per_sensor: int = Field(1, ge=1, le=15)
    aperture_deg: float = Field(0.0, ge=0, le=120)

    @model_validator(mode="after")
    def _tables_sorted(self) -> Infrared:
        faults = _not_increasing(self.response, "response") + _not_increasing(self.noise, "noise")
        if faults:
            raise FieldError(faults)
        return self

    @field_validator("sensors")
    @classmethod
    def _names_distinct(cls, sensors: list[Sensor]) -> list[Sensor]:
        names = [sensor.name for sensor in sensors]
        repeated = sorted({name for name in names if names.count(name) > 1})
        if repeated:
            raise ValueError(f"IR sensor names must differ: {', '.join(repeated)} repeat")
        return sensors


class Camera(Spec):
    x_mm: Offset
    y_mm: Offset
    height_mm: Millimetres
    tilt_deg: float = Field(ge=-90, le=90, description="downwards from horizontal")
    fov_deg: float = Field(gt=0, lt=180, description="vertical field of view")
    width: int = Field(ge=1, le=MAX_PIXELS)
    height: int = Field(ge=1, le=MAX_PIXELS)
    max_range_mm: float = Field(gt=0, le=1_000_000)


class Encoders(Spec):
    """Wheel encoders: each counts its wheel's actual rotation in ticks, with noise."""

    tick_mm: float = Field(gt=0, le=100, description="wheel surface travel per encoder tick, mm")
    relative_sd: float = Field(
        0.0, ge=0, le=1, description="relative sd of each step's count (slip, irregular ticks)"
    )


class Control(Spec):
    period_s: float = Field(ge=0.0001, le=10)
    substeps: int = Field(ge=1, le=1000)


class Physics(Spec):
    contact_tolerance_mm: float = Field(ge=0, le=1000)
    motor_force_n: float = Field(gt=0, le=10_000)
    friction: float = Field(ge=0, le=100)


GroupName = Annotated[str, Field(min_length=1, max_length=100)]


class RobotSpec(Spec, Located):
    """A differential-drive robot with IR rangers and a forward camera."""

    name: str
    backend: str = Field(
        "pybullet",
        min_length=1,
        max_length=200,
        description="the backend that simulates it: an entry point name in the group "
        "appraisal_flow.environments, or an import path pkg.module:Class",
    )
    groups: dict[GroupName, list[GroupName]] = Field(
        default_factory=dict, max_length=64, description="IR sensors by role"
    )
    body: Body
    wheels: Wheels
    motors: Motors
    ir: Infrared
    camera: Camera
    encoders: Encoders | None = Field(
        None, description="wheel encoders (the port encoders); none: the robot has none"
    )
    control: Control
    physics: Physics

    @model_validator(mode="after")
    def _groups_name_sensors(self) -> RobotSpec:
        names = set(self.sensor_names)
        faults = []
        for group, members in self.groups.items():
            if group in names:
                faults.append((("groups", group), f"group {group!r} has a sensor's name"))
            if not members:
                faults.append((("groups", group), f"group {group!r} names no sensor"))
            for i, member in enumerate(members):
                if member not in names:
                    known = ", ".join(self.sensor_names)
                    message = f"no IR sensor {member!r} (sensors: {known})"
                    faults.append((("groups", group, i), message))
                elif members.index(member) != i:
                    faults.append((("groups", group, i), f"{member!r} is in the group twice"))
        if faults:
            raise FieldError(faults)
        return self

    @property
    def radius(self) -> float:
        """Body radius, m."""
        return self.body.diameter_mm / 2000

    @property
    def wheel_base(self) -> float:
        """Distance between the wheels, m."""
        return self.wheels.base_mm / 1000

    @property
    def speed_per_unit(self) -> float:
        """Wheel surface speed per motor command unit, m/s."""
        return self.motors.mm_per_s_per_unit / 1000

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """The IR sensors' names, in the order of the IR vector."""
        return tuple(sensor.name for sensor in self.ir.sensors)

    @property
    def ir_max(self) -> float:
        """The largest IR reading (the response table's top)."""
        return max(point.value for point in self.ir.response)

    def observations(self) -> dict[str, PortType]:
        """What the robot senses, each a port type: the IR vector (entries named after the
        sensors, grouped by the file's roles), the camera's bottom row, the motion sensor
        (forward mm, lateral mm, rotation rad over the last step), each wheel's travel and
        commanded travel (mm over the last step), the wheel encoders' counts (mm over the last
        step, when the file declares encoders) and the supervisor's danger signal."""
        wheels = ("left", "right")
        encoders = {"encoders": Vector(fields=wheels)} if self.encoders else {}
        return {
            "ir": Vector(
                len(self.ir.sensors), 0, self.ir_max, fields=self.sensor_names, groups=self.groups
            ),
            "camera_row": Array(self.camera.width, 3, low=0, high=255, kind="int"),
            "motion": Vector(fields=("forward", "lateral", "rotation")),
            "travel": Vector(fields=wheels),
            "commanded": Vector(fields=wheels),
            **encoders,
            "danger": Event(),
        }

    def actions(self) -> dict[str, PortType]:
        """Each wheel's command, in the motors' range."""
        command = Scalar(self.motors.command_min, self.motors.command_max)
        return {"left": command, "right": command}

    def sensor_poses(self) -> np.ndarray:
        """IR sensors as rows (x m, y m, heading rad) in the robot frame."""
        return np.array(
            [(s.x_mm / 1000, s.y_mm / 1000, math.radians(s.heading_deg)) for s in self.ir.sensors]
        )

    def ir_value(self, distance_mm: np.ndarray) -> np.ndarray:
        """Noise-free IR reading for each distance, by the response table."""
        table = self.ir.response
        return np.interp(distance_mm, [p.distance_mm for p in table], [p.value for p in table])

    def ir_noise_sd(self, distance_mm: np.ndarray) -> np.ndarray:
        """Relative noise sd for each distance, by the noise table."""
        table = self.ir.noise
        return np.interp(
            distance_mm, [p.distance_mm for p in table], [p.relative_sd for p in table]
        )


def load_robot(path: Path | str | None = None) -> RobotSpec:
    """The robot file at ``path``, by default the default robot's (``core.defaults``)."""
    return load_model(RobotSpec, path or find_robot(None), "robot")
