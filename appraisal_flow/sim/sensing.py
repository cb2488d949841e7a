"""The robot's senses: its IR rangers (one batched ray test), the camera's bottom row (and
its whole frame), the motion, wheel and danger sensors, and ``Readings``, the view of them
a step gives."""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Mapping
from typing import Any

import numpy as np

from appraisal_flow.sim.bullet import OBSTACLE, p
from appraisal_flow.sim.raycast import Fan

RAY_BACKOFF = 0.002  # m: rays start this far behind each sensor, inside the hull, so a
# sensor pressed against a face still sees it (a ray starting inside a solid misses it)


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

    def __init__(self, env: Sensing):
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


class Sensing:
    """How ``PyBulletEnvironment`` reads its sensors at the current pose."""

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
