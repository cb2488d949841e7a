"""A second backend in plain numpy, for the environment contract's tests: a disc-shaped
robot with differential drive in an empty rectangle, its IR rangers cast against the four
walls with a linear response. No physics engine, no camera: small enough to read in one go.

Its robot file is ``tests/point_robot.yaml`` (its own small format); of the world file it
reads only ``size``, so any bundled world serves as an empty arena of that size. Of the
ground truth (``Truth``) it offers the pose and contacts: no kinds of solid, no zones.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from appraisal_flow.core.environment import Truth, truth_metrics
from appraisal_flow.core.ports import Event, PortType, Scalar, Vector

ROBOT = Path(__file__).with_name("point_robot.yaml")


class PointRobot:
    """The environment contract of ``appraisal_flow.core.environment``, in numpy."""

    out_of_range = "clip"

    def __init__(self, robot: Path, world: Path, dt: float, gui: bool = False):
        self.robot_path, self.world_path, self.dt = Path(robot), Path(world), dt
        self.spec = yaml.safe_load(self.robot_path.read_text())
        width, height = yaml.safe_load(self.world_path.read_text())["size"]
        self.radius = self.spec["radius_mm"] / 1000
        self.half = np.array([width / 2, height / 2]) - self.radius  # where the centre may go
        sensors = self.spec["ir"]["sensors"]
        self.headings = np.radians([s["heading_deg"] for s in sensors])
        self._observations, self._actions = self.ports(self.robot_path)
        self.rng = np.random.default_rng(0)
        self.pose = np.zeros(3)  # x m, y m, heading rad
        self.ir = np.zeros(len(sensors))
        self.rows: list[dict[str, Any]] = []
        self.touching = False  # in contact on the last step

    @classmethod
    def open(cls, robot: Path, world: Path | str, dt: float, gui: bool = False) -> PointRobot:
        """The entry point ``appraisal_flow.core.environment.open_environment`` calls."""
        return cls(robot, world, dt, gui)

    @classmethod
    def ports(cls, robot: Path) -> tuple[dict[str, PortType], dict[str, PortType]]:
        """Observations and actions, from the robot file alone."""
        spec = yaml.safe_load(Path(robot).read_text())
        names = tuple(s["name"] for s in spec["ir"]["sensors"])
        command = Scalar(spec["command_min"], spec["command_max"])
        ir = Vector(low=0, high=spec["ir"]["top"], fields=names, groups=spec.get("groups"))
        return {"ir": ir, "danger": Event()}, {"left": command, "right": command}

    def observations(self) -> dict[str, PortType]:
        return dict(self._observations)

    def actions(self) -> dict[str, PortType]:
        return dict(self._actions)

    def records(self) -> dict[str, PortType]:
        """The ground truth it offers: the pose, and whether (and since when) it touches a wall."""
        pose = {t.key: Scalar() for t in (Truth.X, Truth.Y, Truth.THETA)}
        return pose | {Truth.CONTACT.key: Event(), Truth.CONTACT_ONSET.key: Event()}

    def reset(self, seed: int | np.random.SeedSequence) -> dict[str, Any]:
        self.rng = np.random.default_rng(seed)
        x, y = self.rng.uniform(-self.half, self.half)
        self.pose = np.array([x, y, self.rng.uniform(-np.pi, np.pi)])
        self.rows, self.touching = [], False
        self.ir = self._sense()
        return self._readings()

    def step(self, action: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
        low, high = self.spec["command_min"], self.spec["command_max"]
        per_unit = self.spec["mm_per_s_per_unit"] / 1000
        left, right = (float(np.clip(action[w], low, high)) * per_unit for w in ("left", "right"))
        x, y, theta = self.pose
        forward, turn = (left + right) / 2, (right - left) / (self.spec["wheel_base_mm"] / 1000)
        theta = theta + turn * self.dt
        moved = np.array([x, y]) + forward * self.dt * np.array([np.cos(theta), np.sin(theta)])
        inside = np.clip(moved, -self.half, self.half)  # the walls stop the disc
        self.pose = np.array([*inside, np.arctan2(np.sin(theta), np.cos(theta))])
        truth = {
            "x": float(inside[0]),
            "y": float(inside[1]),
            "theta": float(self.pose[2]),
            "contact": bool(np.any(inside != moved)),
        }
        truth["contact_onset"], self.touching = (
            truth["contact"] and not self.touching,
            truth["contact"],
        )
        self.rows.append(truth)
        self.ir = self._sense()
        return self._readings(), truth

    def _sense(self) -> np.ndarray:
        """Each ranger's reading: top at the rim falling linearly to 0 at its range, from
        the nearest wall along its ray, plus Gaussian noise."""
        ir = self.spec["ir"]
        angles = self.pose[2] + self.headings
        directions = np.stack([np.cos(angles), np.sin(angles)], axis=1)
        rims = self.pose[:2] + self.radius * directions
        walls = self.half + self.radius  # the walls' distance from the arena's centre
        with np.errstate(divide="ignore", invalid="ignore"):
            ahead = (np.sign(directions) * walls - rims) / directions  # to each axis' wall
        distance_mm = np.min(np.where(directions != 0, ahead, np.inf), axis=1) * 1000
        value = ir["top"] * np.clip(1 - distance_mm / ir["range_mm"], 0, 1)
        noisy = value + self.rng.normal(0, ir["noise_sd"], len(value))
        return np.clip(noisy, 0, ir["top"])

    def _readings(self) -> dict[str, Any]:
        return {"ir": self.ir.copy(), "danger": False}

    def take_records(self) -> dict[str, np.ndarray]:
        dtypes = {"float": np.float64, "bool": np.bool_}
        columns = {
            name: np.array([row[name] for row in self.rows], dtype=dtypes[t.kind])
            for name, t in self.records().items()
        }
        self.rows = []
        return columns

    def default_metrics(self) -> dict[str, dict[str, Any]]:
        return truth_metrics(self.records())

    def state(self) -> dict[str, np.ndarray]:
        touching = np.array(self.touching)
        return {"pose": self.pose.copy(), "ir": self.ir.copy(), "rng": _rng_words(self.rng)} | {
            "touching": touching
        }

    def load_state(self, state: dict[str, np.ndarray]) -> dict[str, Any]:
        expected = self.state()
        if set(state) != set(expected):
            raise ValueError(f"state has {sorted(state)}, expected {sorted(expected)}")
        for key, value in state.items():
            if np.shape(value) != expected[key].shape:
                raise ValueError(
                    f"state {key!r} has shape {np.shape(value)}, not {expected[key].shape}"
                )
        self.pose, self.ir = np.array(state["pose"], float), np.array(state["ir"], float)
        self.rng = _rng_from_words(state["rng"])
        self.touching = bool(state["touching"])
        return self._readings()

    def identity(self) -> dict[str, str]:
        return {
            "robot": hashlib.sha256(self.robot_path.read_bytes()).hexdigest(),
            "world": hashlib.sha256(self.world_path.read_bytes()).hexdigest(),
        }

    def world_map(self) -> dict[str, Any]:
        """The empty rectangle, in the reports' map format (``reports.maps``)."""
        width, height = ((self.half + self.radius) * 2).tolist()
        floor = [0.75, 0.75, 0.75]
        return {"name": self.world_path.stem, "size": [width, height], "floor_color": floor,
                "border": None, "shapes": []}  # fmt: skip

    def close(self) -> None:
        self.rows = []


def _rng_words(rng: np.random.Generator) -> np.ndarray:
    """A PCG64 generator's state as six uint64 words (its two 128-bit numbers split)."""
    state = rng.bit_generator.state
    mask = (1 << 64) - 1
    pcg, inc = state["state"]["state"], state["state"]["inc"]
    words = [pcg & mask, pcg >> 64, inc & mask, inc >> 64, state["has_uint32"], state["uinteger"]]
    return np.array(words, dtype=np.uint64)


def _rng_from_words(words: np.ndarray) -> np.random.Generator:
    w = [int(x) for x in words]
    rng = np.random.default_rng()
    rng.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": w[0] | w[1] << 64, "inc": w[2] | w[3] << 64},
        "has_uint32": w[4],
        "uinteger": w[5],
    }
    return rng
