"""The PyBullet backend: a differential-drive robot (a robot file: the Khepera I, the e-puck,
yours) in a world loaded from YAML.

The robot moves in the plane only. Its body is the last link of a prismatic-x,
prismatic-y, revolute-z chain fixed to the world, so it can neither tip, lift nor sink,
whatever it hits. Each physics substep the joints' velocity motors are set from the
differential-drive model; Bullet's contact solver then stops the body at walls and plates.
With a 2.6 mm move per substep at full speed, a 55 mm body cannot tunnel; a head-on hit
at full speed dents a face by at most ~1.5 mm for one step before the solver pushes the
body back out (``substeps: 3`` in the robot file brings that under 1 mm).
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import math
import os
import sys
import tempfile
import warnings
from bisect import bisect_right
from collections.abc import Mapping
from contextlib import contextmanager
from copy import deepcopy
from typing import Any

import numpy as np

from appraisal_flow.core.errors import Problem, UserError
from appraisal_flow.core.ports import Array, Event, Integer, PortType, Vector
from appraisal_flow.sim.raycast import Fan, Solids
from appraisal_flow.sim.robot import RobotSpec, load_robot
from appraisal_flow.sim.supervisor import DEFAULT_METRICS, NEAR_RADIUS, Supervisor
from appraisal_flow.sim.world import Element, World


@contextmanager
def _quiet_c_output():
    """Silence what PyBullet's C code prints on import and connect ("pybullet build time",
    "argv[0]="), which would otherwise litter ``--json`` output, logs and test reports."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C stdio buffers a pipe: empty it while silenced
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with _quiet_c_output():
    import pybullet as p  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


# Collision groups. Bullet's ray tests belong to group 1, so obstacles (group 1) accept
# rays and the robot (group 2) does not: the robot's rays never hit its own body.
OBSTACLE = 1
ROBOT = 2
MAX_SUBSTEPS = 1000  # physics steps in one control step
RAY_BACKOFF = 0.002  # m: rays start this far behind each sensor, inside the hull, so a
# sensor pressed against a face still sees it (a ray starting inside a solid misses it)
JOINTS = [0, 1, 2]  # the planar chain: x slide, y slide, z turn
VELOCITY = p.VELOCITY_CONTROL
ROBOT_COLOR = (0.15, 0.15, 0.15, 1.0)


BYTES = object()  # a state entry of raw bytes (uint8, any length): PyBullet's, the rng's


def _digest(blob: np.ndarray) -> np.ndarray:
    return np.frombuffer(hashlib.sha256(blob.tobytes()).digest(), np.uint8).copy()


ENCODER_STREAM = 0x656E63  # the encoders' noise: a stream of the reset's seed of its own


def _encoder_generator(rng: np.random.Generator) -> np.random.Generator:
    """A generator for the encoders' noise, derived from the one the reset seeded (without
    spawning, which would change the seed sequence a later reset is given)."""
    seed = rng.bit_generator.seed_seq
    key = (*getattr(seed, "spawn_key", ()), ENCODER_STREAM)
    return np.random.default_rng(np.random.SeedSequence(seed.entropy, spawn_key=key))


def _generator_bytes(rng: np.random.Generator) -> np.ndarray:
    return np.frombuffer(json.dumps(rng.bit_generator.state).encode(), np.uint8)


def _generator(values: dict[str, np.ndarray], key: str) -> np.random.Generator:
    """A generator put back from its state's JSON bytes, or a ValueError naming the key."""
    rng = np.random.default_rng()
    try:
        rng.bit_generator.state = json.loads(values[key].tobytes())
    except (ValueError, TypeError, KeyError, RecursionError) as exc:
        raise ValueError(f"environment state {key!r} is not a random generator's: {exc}") from None
    return rng


def _rgba(color: tuple[float, float, float]) -> list[float]:
    return [*color, 1.0]


def _yaw_quaternion(degrees: float) -> list[float]:
    half = math.radians(degrees) / 2
    return [0.0, 0.0, math.sin(half), math.cos(half)]


def interpolator(xs: list[float], ys: list[float]):
    """A piecewise-linear lookup on plain floats, flat beyond the first and last rows, by
    the same expressions as ``np.interp`` (so readings are bit for bit what numpy gave)."""
    xs, ys = [float(x) for x in xs], [float(y) for y in ys]
    slopes = [(ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]) for j in range(len(xs) - 1)]
    first, last = xs[0], xs[-1]

    def lookup(x: float) -> float:
        if x >= last:
            return ys[-1]
        if x < first:
            return ys[0]
        j = bisect_right(xs, x) - 1
        if x == xs[j]:
            return ys[j]
        return slopes[j] * (x - xs[j]) + ys[j]

    return lookup


class Readings(Mapping):
    """The robot's readings for the coming control step, by sensor port: a view of the
    environment, each reading made when it is read (the camera's row only then). Valid
    until the next ``step`` or ``reset``: copy what you keep (``dict(readings)``)."""

    def __init__(self, env: PyBulletEnvironment):
        self._read = {
            "ir": lambda: env.ir,
            "camera_row": lambda: env.camera_row().astype(np.int64),
            "motion": lambda: env.motion,
            "travel": env.travel,
            "commanded": env.commanded,
            "danger": lambda: env.danger,
        }
        if env.spec.encoders:
            self._read["encoders"] = env.encoders

    def __getitem__(self, port: str) -> Any:
        return self._read[port]()

    def __iter__(self):
        return iter(self._read)

    def __len__(self) -> int:
        return len(self._read)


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


class PyBulletEnvironment:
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
        with _quiet_c_output():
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

    # -- building --------------------------------------------------------------------------

    def _constants(self) -> None:
        """The robot file's numbers that act() and set_motors() use every step, in SI units."""
        spec = self.spec
        self._speed_per_unit, self._wheel_base = spec.speed_per_unit, spec.wheel_base
        self._half_base = spec.wheel_base / 2
        self._substep = self.dt / self.substeps
        force = spec.physics.motor_force_n
        self._forces = [force, force, force * spec.radius]
        self._contact_tolerance = spec.physics.contact_tolerance_mm / 1000
        self._command_range = (spec.motors.command_min, spec.motors.command_max)
        self._half_base_mm = spec.wheels.base_mm / 2
        self._per_command = spec.motors.mm_per_s_per_unit * self.dt
        self._encoders = spec.encoders

    def _add_body(self, collision: int, visual: int, position, orientation) -> int:
        body = self.client.createMultiBody(
            0, collision, visual, position, orientation, useMaximalCoordinates=True
        )
        if collision >= 0:
            self.client.setCollisionFilterGroupMask(body, -1, OBSTACLE, OBSTACLE | ROBOT)
        return body

    def _add_box(self, center, size, height, z, yaw_deg, color, solid=True) -> int:
        half = [size[0] / 2, size[1] / 2, height / 2]
        collision = self.client.createCollisionShape(p.GEOM_BOX, halfExtents=half) if solid else -1
        visual = self.client.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=_rgba(color))
        position = [center[0], center[1], z + height / 2]
        return self._add_body(collision, visual, position, _yaw_quaternion(yaw_deg))

    def _add_element(self, element: Element, layer: int) -> int:
        if element.kind == "cylinder":
            shape = {"radius": element.radius}
            collision = self.client.createCollisionShape(
                p.GEOM_CYLINDER, height=element.top, **shape
            )
            visual = self.client.createVisualShape(
                p.GEOM_CYLINDER, length=element.top, rgbaColor=_rgba(element.color), **shape
            )
            position = [element.center[0], element.center[1], element.top / 2]
            return self._add_body(collision, visual, position, [0, 0, 0, 1])
        if element.solid:
            return self._add_box(
                element.center, element.size, element.top, 0.0, element.yaw_deg, element.color
            )
        return self._add_box(  # floor paint, stacked in file order so later zones lie on top
            element.center,
            element.size,
            1e-4,
            1e-4 * layer,
            element.yaw_deg,
            element.color,
            solid=False,
        )

    def _build_world(self) -> None:
        world = self.world
        self._add_box((0, 0), world.size, 1e-3, -1e-3, 0, world.floor_color, solid=False)
        self._element_of: dict[int, int] = {}  # body id -> index among the solids
        for layer, element in enumerate(world.border_walls() + world.elements):
            body = self._add_element(element, layer)
            if element.solid:
                self._element_of[body] = len(self._element_of)
        self.solids = world.border_walls() + world.solids  # what contact_element numbers
        self._solids = Solids(self.solids)
        self._solid_elements = self._solids.boxes + self._solids.cylinders  # cast's order
        self._floor_rgb = np.round(np.asarray(world.floor_color) * 255).astype(np.uint8)
        # floor zones as arrays, so a row's points are tested against the near ones at once
        zones = world.floor_zones
        self._zones = Solids(zones)  # for their gaps: which lie near the camera
        yaw = [math.radians(zone.yaw_deg) for zone in zones]
        self._zone_center = np.array([zone.center for zone in zones]).reshape(-1, 2)
        self._zone_cos = np.array([math.cos(a) for a in yaw])[:, None]
        self._zone_sin = np.array([math.sin(a) for a in yaw])[:, None]
        self._zone_half = np.array([(z.size[0] / 2, z.size[1] / 2) for z in zones]).reshape(-1, 2)
        self._zone_rgb = np.array(
            [np.round(np.asarray(zone.color) * 255) for zone in zones], np.uint8
        ).reshape(-1, 3)

    def _add_robot(self, x: float, y: float, theta: float) -> None:
        """A fresh robot body (no contact caches from a previous run), at rest at the pose."""
        self._sent = None  # the wheel velocities last sent to its motors
        if self._body is not None:
            self.client.removeBody(self._body)
        spec, c = self.spec, self.client
        radius, height = spec.radius, spec.body.height_mm / 1000
        collision = c.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height)
        visual = c.createVisualShapeArray(  # the body and a yellow mark showing its front
            shapeTypes=[p.GEOM_CYLINDER, p.GEOM_BOX],
            radii=[radius, 0],
            lengths=[height, 0],
            halfExtents=[[0, 0, 0], [0.006, 0.004, 0.001]],
            visualFramePositions=[[0, 0, 0], [0.01, 0, height / 2 + 0.001]],
            rgbaColors=[ROBOT_COLOR, [1.0, 0.85, 0.0, 1.0]],
        )
        z = spec.body.ground_clearance_mm / 1000 + height / 2
        tiny = 1e-4  # kg: the two massless-in-spirit carriages of the planar chain
        self._body = c.createMultiBody(
            baseMass=0,
            basePosition=[0, 0, z],
            linkMasses=[tiny, tiny, spec.body.mass_kg],
            linkCollisionShapeIndices=[-1, -1, collision],
            linkVisualShapeIndices=[-1, -1, visual],
            linkPositions=[[0, 0, 0]] * 3,
            linkOrientations=[[0, 0, 0, 1]] * 3,
            linkInertialFramePositions=[[0, 0, 0]] * 3,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3,
            linkParentIndices=[0, 1, 2],
            linkJointTypes=[p.JOINT_PRISMATIC, p.JOINT_PRISMATIC, p.JOINT_REVOLUTE],
            linkJointAxis=[[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        )
        for joint in range(3):
            c.changeDynamics(
                self._body,
                joint,
                linearDamping=0,
                angularDamping=0,
                jointDamping=0,
                lateralFriction=spec.physics.friction,
            )
        for joint, value in enumerate((x, y, theta)):
            c.resetJointState(self._body, joint, value, 0.0)
        c.setCollisionFilterGroupMask(self._body, 2, ROBOT, OBSTACLE)

    def _prepare_sensors(self) -> None:
        spec = self.spec
        poses = spec.sensor_poses()
        back = RAY_BACKOFF * np.c_[np.cos(poses[:, 2]), np.sin(poses[:, 2])]
        # Each sensor is a cone of rays_per_sensor rays across aperture_deg; it reads the
        # nearest thing any of its rays meets, so a thin edge between two sensors' axes
        # is still seen, as by the real sensor's wide beam.
        rays = spec.ir.rays_per_sensor
        spread = np.radians(spec.ir.aperture_deg) * (
            np.linspace(-0.5, 0.5, rays) if rays > 1 else np.zeros(1)
        )
        start = np.repeat(poses[:, :2] - back, rays, axis=0)
        heading = (poses[:, 2:3] + spread).ravel()
        # plain floats: a Python loop over a few rays costs less than numpy's call overhead
        self._ir_rays = list(
            zip(
                start[:, 0].tolist(),
                start[:, 1].tolist(),
                np.cos(heading).tolist(),
                np.sin(heading).tolist(),
            )
        )
        self._ir_rays_per_sensor = rays
        self._rays_heading, self._rays_turned = math.nan, []  # see _turn_rays
        self._ir_heading = poses[:, 2].tolist()
        response, noise = spec.ir.response, spec.ir.noise
        self._ir_response = interpolator(
            [q.distance_mm for q in response], [q.value for q in response]
        )
        self._ir_noise = interpolator(
            [q.distance_mm for q in noise], [q.relative_sd for q in noise]
        )
        self._ir_length = spec.ir.range_mm / 1000 + RAY_BACKOFF
        far_mm = max(1.0 * self._ir_length - RAY_BACKOFF, 0.0) * 1000
        far_value = self._ir_response(far_mm)
        self._ir_far = (far_value, self._ir_noise(far_mm) * far_value)
        self._ir_z = spec.ir.height_mm / 1000
        self._ir_max = spec.ir_max
        cam = spec.camera
        self._cam_pos = np.array([cam.x_mm, cam.y_mm, cam.height_mm]) / 1000
        # Bottom-row pixel rays in the robot frame, through pixel centres.
        tan_v = math.tan(math.radians(cam.fov_deg) / 2)
        tan_h = tan_v * cam.width / cam.height
        across = (np.arange(cam.width) + 0.5) / cam.width * 2 - 1  # -1 left edge .. 1 right
        down = 1 - 1 / cam.height
        tilt = math.radians(cam.tilt_deg)
        forward = np.array([math.cos(tilt), 0, -math.sin(tilt)])
        up = np.array([math.sin(tilt), 0, math.cos(tilt)])
        right = np.array([0, -1.0, 0])
        rays = forward + np.outer(across * tan_h, right) - down * tan_v * up
        self._row_dirs = rays / np.linalg.norm(rays, axis=1, keepdims=True)
        self._cam_range = cam.max_range_mm / 1000
        # A turn about the vertical leaves each ray's slope as it is: so are these.
        slope = -self._row_dirs[:, 2]
        self._row_to_floor = np.where(
            slope > 1e-9, self._cam_pos[2] / np.maximum(slope, 1e-9), np.inf
        )
        self._row_reach = min(float(self._row_to_floor.max()), self._cam_range)
        self._row_sees_floor = self._row_to_floor <= self._cam_range
        self._row_fan = Fan.of(self._row_dirs)  # the wedge they sweep, to skip what is aside
        self._bare_row = np.zeros((cam.width, 3), np.uint8)  # the row with nothing ahead
        self._bare_row[self._row_sees_floor] = self._floor_rgb
        self._row_heading, self._row_turned = None, None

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
        self.encoder_rng = _encoder_generator(rng)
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

    def sense(self) -> None:
        """Read the IR sensors (one batched ray test for all) at the current pose.

        In plain floats: on 8 readings numpy's per-call overhead costs more than the
        arithmetic, and ``interpolator`` computes what ``np.interp`` did, so the readings
        are the ones numpy gave.
        """
        x, y, theta = self._pose
        if theta != self._rays_heading:  # the rays turn with the robot; straight, they do not
            self._rays_heading, self._rays_turned = theta, self._turn_rays(theta)
        z, length = self._ir_z, self._ir_length
        rays = [(x + cu - sv, y + su + cv, ex, ey) for cu, sv, su, cv, ex, ey in self._rays_turned]
        hits = self._ray_batch(
            [(sx, sy, z) for sx, sy, _, _ in rays],
            [(sx + ex, sy + ey, z) for sx, sy, ex, ey in rays],
            numThreads=1,
            collisionFilterMask=OBSTACLE,
        )
        fraction = [hit[2] if hit[0] >= 0 else 1.0 for hit in hits]
        beam = self._ir_rays_per_sensor
        if beam > 1:  # each sensor reads the nearest of its beam's rays
            fraction = [min(fraction[k : k + beam]) for k in range(0, len(fraction), beam)]
        draws = self.rng.standard_normal(out=self._draws).tolist()  # n values, as before
        far_value, far_sd = self._ir_far  # what a ray that meets nothing reads
        if min(fraction) == 1.0:  # nothing in reach (a fraction is at most 1): the usual case
            readings = [far_value + far_sd * draw for draw in draws]
        else:
            response, noise = self._ir_response, self._ir_noise
            readings = []
            for f, draw in zip(fraction, draws):
                if f == 1.0:
                    readings.append(far_value + far_sd * draw)
                else:
                    distance_mm = max(f * length - RAY_BACKOFF, 0.0) * 1000
                    value = response(distance_mm)
                    readings.append(value + noise(distance_mm) * value * draw)
        top = self._ir_max
        self.ir = np.array([0.0 if r < 0.0 else top if r > top else r for r in readings])

    def _turn_rays(self, theta: float) -> list[tuple[float, ...]]:
        """The IR rays turned by the heading theta: for each, the terms its start and end
        are made of (start x + c u - s v, y + s u + c v; end the start plus the direction)."""
        c, s, length = math.cos(theta), math.sin(theta), self._ir_length
        return [
            (
                c * u,
                s * v,
                s * u,
                c * v,
                length * (c * cos_h - s * sin_h),
                length * (s * cos_h + c * sin_h),
            )
            for u, v, cos_h, sin_h in self._ir_rays
        ]

    def set_motors(self, left: float, right: float) -> None:
        """Wheel commands, integers in the robot's range; others are rounded and clamped."""
        low, high = self._command_range
        if low <= left <= high and low <= right <= high:  # the usual case, and not NaN
            self.left, self.right = int(round(left)), int(round(right))
            return
        commands = []
        for value in (left, right):
            if not math.isfinite(value):
                raise ValueError(f"motor command {value} is not a finite number")
            if not low <= value <= high:
                self.clamped_commands += 1
                if not self._warned:
                    warnings.warn(f"motor command {value} clamped to {low}..{high}", stacklevel=2)
                    self._warned = True
                value = min(max(value, low), high)
            commands.append(int(round(value)))
        self.left, self.right = commands

    def act(self) -> None:
        """Drive one control period at the commanded wheel speeds, then let the supervisor look."""
        body, unit, h = self._body, self._speed_per_unit, self._substep
        v_left, v_right = self.left * unit, self.right * unit
        speed, turn = (v_left + v_right) / 2, (v_right - v_left) / self._wheel_base
        x0, y0, theta0 = self._pose
        for k in range(self.substeps):
            if turn or not k:  # going straight, every substep has the same velocity
                mid = theta0 + turn * h * (k + 0.5)  # heading at mid-substep: arcs, not chords
                velocity = [speed * math.cos(mid), speed * math.sin(mid), turn]
                if velocity != self._sent:  # the motors hold what they were sent last
                    self._motors(
                        body, JOINTS, VELOCITY, targetVelocities=velocity, forces=self._forces
                    )
                    self._sent = velocity
            self._step()
        (x, *_), (y, *_), (theta, *_) = self._joint_states(body, JOINTS)
        if not math.isfinite(x + y + theta):
            raise RuntimeError(f"physics diverged at step {self.steps}: pose {(x, y, theta)}")
        self._pose = (x, y, theta)
        dx, dy = x - x0, y - y0
        cos0, sin0 = math.cos(theta0), math.sin(theta0)
        forward, lateral, rotation = cos0 * dx + sin0 * dy, -sin0 * dx + cos0 * dy, theta - theta0
        self._motion = (forward * 1000, lateral * 1000, rotation)
        nearest, element = self._contact_tolerance, -1  # the touched solid, nearest first
        for point in self._contacts(bodyA=body):
            if point[8] < nearest:  # contactDistance, m
                nearest, element = point[8], self._element_of[point[2]]  # bodyUniqueIdB
        half_base = self._half_base
        commanded = max(abs(v_left), abs(v_right)) * self.dt
        moved = max(abs(forward - rotation * half_base), abs(forward + rotation * half_base))
        wrapped = math.atan2(math.sin(theta), math.cos(theta))
        self.supervisor.update((x, y, wrapped), math.hypot(dx, dy), element, commanded, moved)
        if self._encoders:
            self._count_wheels(forward * 1000, rotation)
        self.steps += 1

    def _count_wheels(self, forward_mm: float, rotation: float) -> None:
        """What each wheel's encoder counted over the step, mm: the wheel's rotation (here
        the travel of its contact point along the heading; the wheels do not slip, so a
        robot pushing against a plate stalls its wheels), disturbed by the robot file's
        relative noise and counted in whole ticks. Its own generator, so the IR's noise
        stays as it was whether or not a robot has encoders."""
        tick, sd = self._encoders.tick_mm, self._encoders.relative_sd
        turn = rotation * self._half_base_mm
        draw_left, draw_right = self.encoder_rng.standard_normal(2).tolist() if sd else (0, 0)
        self._counts = (
            round((forward_mm - turn) * (1 + sd * draw_left) / tick) * tick,
            round((forward_mm + turn) * (1 + sd * draw_right) / tick) * tick,
        )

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

    # -- checkpoints ---------------------------------------------------------------------

    def state(self) -> dict[str, np.ndarray]:
        """Everything that changes while running, as named arrays: PyBullet's whole state
        (``bullet``: its ``.bullet`` file as bytes, with their sha256), the pose, motor
        commands, motion and IR reading the backend holds, its counters, its random
        generator (``rng``: its state as JSON bytes) and the supervisor's. Not the records
        (take them first)."""
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "state.bullet")
            self.client.saveBullet(path)
            with open(path, "rb") as file:
                blob = np.frombuffer(file.read(), np.uint8).copy()
        return {
            "bullet": blob,
            "bullet_sha256": _digest(blob),
            "pose": np.array(self._pose),
            "motors": np.array([self.left, self.right]),
            "motion": np.array(self._motion),
            "ir": self.ir.copy(),
            "steps": np.array(self.steps),
            "clamped_commands": np.array(self.clamped_commands),
            "warned": np.array(self._warned),
            "rng": _generator_bytes(self.rng),
            "encoder_rng": _generator_bytes(self.encoder_rng),
            "counts": np.array(self._counts),
        } | {f"supervisor.{key}": value for key, value in self.supervisor.state().items()}

    def load_state(self, state: dict[str, np.ndarray]) -> Readings:
        """Continue from what ``state()`` gave, in an environment built from the same files
        and reset; the readings for the coming step. A state that does not fit (a missing
        or unknown key, a wrong shape or type, a corrupt or foreign PyBullet blob) is a
        ``ValueError`` naming what is wrong, and leaves the environment as it was."""
        expected = self._state_types()
        missing = [key for key in expected if key not in state]
        if missing:
            raise ValueError(f"environment state does not fit: missing {', '.join(missing)}")
        unknown = [key for key in state if key not in expected]
        if unknown:
            raise ValueError(f"environment state does not fit: unknown {', '.join(unknown)}")
        values = {key: np.asarray(value) for key, value in state.items()}
        for key, t in expected.items():
            value = values[key]
            if t is BYTES:
                fits = value.dtype == np.uint8 and value.ndim == 1 and value.size
                why = None if fits else f"{value.dtype}{list(value.shape)}, not bytes"
            else:
                why = t.check_array(value)
            if why:
                raise ValueError(f"environment state {key!r}: {why}")
        blob = values["bullet"]
        if not np.array_equal(_digest(blob), values["bullet_sha256"]):
            raise ValueError("environment state 'bullet' is corrupt: its sha256 does not match")
        supervisor = {
            key.removeprefix("supervisor."): value
            for key, value in values.items()
            if key.startswith("supervisor.")
        }
        rng, encoder_rng = _generator(values, "rng"), _generator(values, "encoder_rng")
        pose = tuple(float(v) for v in values["pose"])
        self._restore_bullet(blob, pose)
        self._pose = pose
        self.left, self.right = (int(v) for v in values["motors"])
        self._motion = tuple(float(v) for v in values["motion"])
        self.ir = values["ir"].astype(np.float64)
        self.steps = int(values["steps"])
        self.clamped_commands = int(values["clamped_commands"])
        self._warned = bool(values["warned"])
        self.rng, self.encoder_rng = rng, encoder_rng
        self._counts = tuple(float(v) for v in values["counts"])
        self.supervisor.load_state(supervisor)
        self._row_cache = None
        return self._readings

    def _state_types(self) -> dict[str, PortType | object]:
        """Each state key's type (``BYTES``: bytes of any length), checked by the port types
        as any value is: a command outside the motors' range, a zone this world lacks or a
        reading beyond the top are refused like a wrong shape or kind."""
        low, high = self._command_range
        types = {
            "bullet": BYTES,
            "bullet_sha256": Array(32, low=0, high=255, kind="int"),
            "pose": Vector(3),
            "motors": Vector(2, low, high, kind="int"),
            "motion": Vector(3),
            "ir": Vector(len(self.ir), 0, self._ir_max),
            "steps": Integer(0),
            "clamped_commands": Integer(0),
            "warned": Event(),
            "rng": BYTES,
            "encoder_rng": BYTES,
            "counts": Vector(2),
        }
        return types | {f"supervisor.{k}": t for k, t in self.supervisor.state_types().items()}

    def _restore_bullet(self, blob: np.ndarray, pose: tuple[float, float, float]) -> None:
        """Put PyBullet's state back from a ``.bullet`` blob, or leave it as it was and say
        why: PyBullet refuses it, or the robot it puts back is not at ``pose``."""
        undo = self.client.saveState()
        try:
            with tempfile.TemporaryDirectory() as folder:
                path = os.path.join(folder, "state.bullet")
                with open(path, "wb") as file:
                    file.write(blob.tobytes())
                with _quiet_c_output():
                    self.client.restoreState(fileName=path)
                self._sent = None  # send the next velocities whatever PyBullet kept
            restored = tuple(s[0] for s in self._joint_states(self._body, JOINTS))
            if restored != pose:
                raise ValueError(
                    f"its robot stands at {restored}, the state's pose is {pose}: the blob "
                    "belongs to another state"
                )
        except (p.error, ValueError) as exc:
            self.client.restoreState(stateId=undo)
            reason = "PyBullet cannot restore it" if isinstance(exc, p.error) else str(exc)
            raise ValueError(
                f"environment state 'bullet' does not fit this world: {reason}"
            ) from None
        finally:
            self.client.removeState(undo)

    def identity(self) -> dict[str, str]:
        """Content hashes of the world and robot descriptions this environment was built
        from: a checkpoint made from other files does not fit."""
        return {
            "world": hashlib.sha256(self.world.model_dump_json().encode()).hexdigest()[:16],
            "robot": hashlib.sha256(self.spec.model_dump_json().encode()).hexdigest()[:16],
        }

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

    @property
    def motion(self) -> np.ndarray:
        """What the robot moved over the last step: forward mm, lateral mm, rotation rad
        (an optic-flow or ground sensor; an array made when asked)."""
        return np.array(self._motion)

    @property
    def danger(self) -> bool:
        """The supervisor's danger signal: inside a forbidden zone."""
        return self.supervisor.danger

    def travel(self) -> np.ndarray:
        """How far each wheel's contact point moved over the last step, mm (left, right)."""
        forward, _, rotation = self._motion
        turn = rotation * self._half_base_mm
        return np.array([forward - turn, forward + turn])

    def encoders(self) -> np.ndarray:
        """What each wheel's encoder counted over the last step, mm (left, right)."""
        return np.array(self._counts)

    def commanded(self) -> np.ndarray:
        """How far each wheel was driven over the last step, mm (command x speed x dt):
        travel short of it means the robot pushed against something."""
        return np.array([self.left * self._per_command, self.right * self._per_command])

    def camera_row(self) -> np.ndarray:
        """Colours (width, 3) uint8 of the camera's bottom row, left to right.

        Each pixel's ray is cast against the solids (``raycast.Solids``); a ray that reaches
        the floor first takes the colour of the floor zone it lands in. Only the solids and
        zones in the wedge the rays sweep are tested: with none there, the row is the bare
        floor. Computed at most once per control step.
        """
        if self._row_cache is not None and self._row_cache[0] == self.steps:
            return self._row_cache[1]
        x, y, theta = self._pose
        if theta != self._row_heading:  # the rays turn with the robot; straight, they do not
            c, s = math.cos(theta), math.sin(theta)
            rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            fan = self._row_fan and self._row_fan.turned(c, s)
            self._row_heading, self._row_turned = (
                theta,
                ((rot @ self._cam_pos).tolist(), self._row_dirs @ rot.T, fan),
            )
        (dx, dy, dz), dirs, fan = self._row_turned
        eye = np.array([x + dx, y + dy, dz])
        to_floor, reach = self._row_to_floor, self._row_reach
        wedge = fan and fan.wedge(eye, reach)
        solids = self._solids.facing(eye, reach, wedge)
        zones = self._zones.facing(eye, reach, wedge) if len(self._zone_rgb) else []
        if not solids and not zones:
            row = self._bare_row.copy()
        else:
            row = np.zeros((len(dirs), 3), np.uint8)
            floor = self._row_sees_floor
            if solids:
                distance, index = self._solids.cast(eye, dirs, reach, solids)
                solid = (distance <= to_floor) & (distance <= self._cam_range)
                floor = ~solid & floor
                row[solid] = self._solids.colors[index[solid]]
            landing = eye + dirs[floor] * to_floor[floor, None]
            row[floor] = self._floor_colors(landing[:, 0], landing[:, 1], zones)
        self._row_cache = (self.steps, row)
        return row

    def _floor_colors(self, x: np.ndarray, y: np.ndarray, zones: list[int]) -> np.ndarray:
        """Floor colour at each point: the last of these zones (in file order) containing
        it, else the floor (``Element.contains`` for the zones at once)."""
        colors = np.empty((len(x), 3), np.uint8)
        colors[:] = self._floor_rgb
        if not zones:
            return colors
        near = np.array(zones)
        dx = x - self._zone_center[near, :1]
        dy = y - self._zone_center[near, 1:]
        cos, sin = self._zone_cos[near], self._zone_sin[near]
        u = cos * dx + sin * dy
        v = -sin * dx + cos * dy
        half = self._zone_half[near]
        inside = (np.abs(u) <= half[:, :1]) & (np.abs(v) <= half[:, 1:])
        last = len(inside) - 1 - np.argmax(inside[::-1], axis=0)
        zoned = inside.any(axis=0)
        colors[zoned] = self._zone_rgb[near[last[zoned]]]
        return colors

    def camera_frame(self) -> np.ndarray:
        """The full camera image (height, width, 3) uint8, by the tiny renderer.

        Lit by ambient light only, so each element shows its own colour, as in camera_row.
        """
        cam = self.spec.camera
        x, y, theta = self._pose
        c, s = math.cos(theta), math.sin(theta)
        eye = [
            x + c * self._cam_pos[0] - s * self._cam_pos[1],
            y + s * self._cam_pos[0] + c * self._cam_pos[1],
            self._cam_pos[2],
        ]
        tilt = math.radians(cam.tilt_deg)
        look = [c * math.cos(tilt), s * math.cos(tilt), -math.sin(tilt)]
        up = [c * math.sin(tilt), s * math.sin(tilt), math.cos(tilt)]
        view = self.client.computeViewMatrix(eye, [e + d for e, d in zip(eye, look)], up)
        projection = self.client.computeProjectionMatrixFOV(
            cam.fov_deg, cam.width / cam.height, 0.002, self._cam_range
        )
        _, _, rgba, _, _ = self.client.getCameraImage(
            cam.width,
            cam.height,
            view,
            projection,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            lightAmbientCoeff=1.0,
            lightDiffuseCoeff=0.0,
            lightSpecularCoeff=0.0,
            shadow=0,
        )
        return np.asarray(rgba, np.uint8).reshape(cam.height, cam.width, 4)[:, :, :3].copy()
