"""The PyBullet backend: a differential-drive robot (a robot file: the Khepera I, the e-puck,
yours) in a world loaded from YAML.

The robot moves in the plane only. Its body is the last link of a prismatic-x,
prismatic-y, revolute-z chain fixed to the world, so it can neither tip, lift nor sink,
whatever it hits. Each physics substep the joints' velocity motors are set from the
differential-drive model; Bullet's contact solver then stops the body at walls and plates.
With a 2.6 mm move per substep at full speed, a 55 mm body cannot tunnel; a head-on hit
at full speed dents a face by at most ~1.5 mm for one step before the solver pushes the
body back out (``substeps: 3`` in the robot file brings that under 1 mm).

``PyBulletEnvironment`` keeps the Environment protocol (reset, step, the records) and is
made of one part per concern, each in its own module: ``building.WorldBuilding`` (the world
and the robot as bodies), ``sensing.Sensing`` (IR, camera, motion and wheel sensors),
``motors.WheelMotors`` (commands, the physics substeps, encoders) and ``state.EnvironmentState``
(checkpoints); ``bullet`` imports PyBullet quietly.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from copy import deepcopy
from typing import Any

import numpy as np

from appraisal_flow.core.errors import Problem, UserError
from appraisal_flow.core.ports import PortType
from appraisal_flow.sim.building import WorldBuilding
from appraisal_flow.sim.bullet import BulletClient, p, quiet_c_output
from appraisal_flow.sim.motors import WheelMotors, encoder_generator
from appraisal_flow.sim.robot import RobotSpec, load_robot
from appraisal_flow.sim.sensing import Readings, Sensing
from appraisal_flow.sim.state import EnvironmentState
from appraisal_flow.sim.supervisor import DEFAULT_METRICS, NEAR_RADIUS, Supervisor
from appraisal_flow.sim.world import World

MAX_SUBSTEPS = 1000  # physics steps in one control step


class Truth(Mapping):
    """The supervisor's ground truth of the last control step, by column: a view, valid
    until the next ``step`` or ``reset``."""

    def __init__(self, supervisor: Supervisor):
        self._supervisor = supervisor
        self._index = {name: k for k, name in enumerate(supervisor.columns)}

    def __getitem__(self, column: str) -> Any:
        return self._supervisor.last[self._index[column]]

    def __iter__(self):
        return iter(self._index)

    def __len__(self) -> int:
        return len(self._index)

    def copy(self) -> dict[str, Any]:
        """The row as a dict of its own (one ``zip``: what ``dict(truth)`` gives, cheaper)."""
        return dict(zip(self._index, self._supervisor.last))  # the index's keys: row order


class PyBulletEnvironment(WorldBuilding, Sensing, WheelMotors, EnvironmentState):
    """A simulated robot: IR rangers, a camera's bottom row, motion and wheel sensors, the
    supervisor's danger signal, and two wheel motors, as the robot file declares them.

    ``reset(seed)`` gives the first readings; ``step({"left": l, "right": r})`` drives one
    control period ``dt`` and gives the next readings and the step's ground truth. Commands
    outside the motors' range are clipped and counted. The constructor resets with seed 0.
    """

    out_of_range = "clip"

    def __init__(
        self, world: World, robot: RobotSpec | None = None, dt: float = 0.032, gui: bool = False
    ):
        self.world = world
        self.spec = robot or load_robot()
        self.dt = dt
        finest = self.spec.control.period_s / self.spec.control.substeps
        self.substeps = max(1, math.ceil(dt / finest - 1e-9))
        if self.substeps > MAX_SUBSTEPS:
            raise UserError(
                Problem(
                    self.spec.where("control", "substeps"),
                    f"a control step of {dt:g} s takes {self.substeps:,} physics steps at "
                    f"{finest:g} s each (at most {MAX_SUBSTEPS:,}): lengthen control.period_s "
                    "or take fewer substeps",
                )
            )
        self._constants()
        with quiet_c_output():
            self.client = BulletClient(connection_mode=p.GUI if gui else p.DIRECT)
        self.client.setGravity(0, 0, 0)
        self.client.setPhysicsEngineParameter(
            fixedTimeStep=dt / self.substeps, numSubSteps=1, deterministicOverlappingPairs=1
        )
        # Bound once: BulletClient looks each name up again on every attribute access.
        self._ray_batch = self.client.rayTestBatch
        self._step = self.client.stepSimulation
        self._motors = self.client.setJointMotorControlArray
        self._joint_states = self.client.getJointStates
        self._contacts = self.client.getContactPoints
        self._build_world()
        if gui:
            extent = max(world.size)
            self.client.resetDebugVisualizerCamera(extent, 0, -60, [0, 0, 0])
        self._prepare_sensors()
        self.supervisor = Supervisor(world.forbidden_zones, self.solids, world.size)
        self._readings, self._truth = Readings(self), Truth(self.supervisor)
        self._body: int | None = None
        self.reset(0)

    # -- the Environment protocol ------------------------------------------------------------

    def observations(self) -> dict[str, PortType]:
        """Each sensor port with its type, from the robot file (``RobotSpec.observations``)."""
        return self.spec.observations()

    def actions(self) -> dict[str, PortType]:
        """Each wheel's command (``left``, ``right``) in the robot file's range."""
        return self.spec.actions()

    def reset(self, seed: int | np.random.SeedSequence) -> Readings:
        """Robot to the world's start pose (random starts drawn from a generator seeded with
        ``seed``), records cleared; the first readings."""
        self._reset(np.random.default_rng(seed))
        self.sense()
        return self._readings

    def step(self, action: Mapping[str, Any]) -> tuple[Readings, Truth]:
        """Drive one control period at these wheel commands (rounded; outside the range
        clipped and counted), then read the sensors for the next."""
        self.set_motors(action["left"], action["right"])
        self.act()
        self.sense()
        return self._readings, self._truth

    def _reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self.encoder_rng = encoder_generator(rng)
        self._counts = (0.0, 0.0)
        x, y, theta = self.world.start_pose(rng, self.spec.radius + 0.005)
        if len(self._solids.center) and self._solids.gaps(np.array([x, y, 0.0])).min() < (
            self.spec.radius
        ):
            start = self.world.start
            where = self.world.where(*(("starts", start) if isinstance(start, int) else ("start",)))
            message = f"start ({x:g}, {y:g}) puts the robot inside a solid"
            raise UserError(Problem(where, message))
        self._add_robot(x, y, theta)
        self._pose = (x, y, theta)
        self.supervisor.reset(x, y)
        self.left = self.right = 0
        self.clamped_commands = 0
        self._warned = False
        self.steps = 0
        self.ir = np.zeros(len(self._ir_heading))
        self._draws = np.zeros(len(self._ir_heading))  # the IR noise drawn each step
        self._motion = (0.0, 0.0, 0.0)
        self._row_cache: tuple[int, np.ndarray] | None = None

    def pose(self) -> tuple[float, float, float]:
        """The robot's pose now: x m, y m, heading rad (as PyBullet's joints hold it, not
        wrapped; the records' ``theta`` is wrapped to (-pi, pi])."""
        return self._pose

    def records(self) -> dict[str, PortType]:
        """The supervisor's per-step columns with their types: all the ground truth the
        framework knows (``core.environment.Truth``: pose, contacts by element and by kind,
        stuck, zones, danger, distance, spinning, coverage, obstacles near), int columns
        naming their values."""
        return dict(self.supervisor.columns)

    def take_records(self) -> dict[str, np.ndarray]:
        """The records of the steps since the last call (or the reset), then forget them."""
        return self.supervisor.take()

    def ground_truth(self) -> dict[str, np.ndarray]:
        """The records since the reset or the last ``take_records``, kept."""
        return self.supervisor.ground_truth()

    def default_metrics(self) -> dict[str, dict[str, Any]]:
        """Metric columns every run on this backend gets: contacts (in all and by element
        kind), stuck, danger and spinning steps, distance travelled, obstacles near."""
        return deepcopy(DEFAULT_METRICS)

    def count_obstacles(self, radius: float | None) -> dict[str, Any]:
        """Count the obstacles within ``radius`` (m; None: the supervisor's own
        ``NEAR_RADIUS``) of the robot's centre from now on (the records' ``obstacles_near``):
        the radius, and the same count averaged over the free floor, where this robot could
        be put (``Nearby.uniform``), to read a run's against."""
        radius = NEAR_RADIUS if radius is None else radius
        uniform = self.supervisor.count_within(radius, self.spec.radius)
        return {"obstacle_radius": radius, "obstacles_uniform": uniform}

    # -- pictures ----------------------------------------------------------------------

    def world_map(self) -> dict[str, Any]:
        """The world as plain data, for the reports to draw and find places in, with the
        robot's radius (m: how far its body reaches from the pose)."""
        from appraisal_flow.sim.maps import world_map

        return {**world_map(self.world), "robot_radius": self.spec.radius}

    def close(self) -> None:
        if self.client is not None:
            self.client.disconnect()
            self.client = None

    # -- more sensors ------------------------------------------------------------------------
