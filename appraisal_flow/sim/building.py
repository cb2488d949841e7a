"""The world and the robot as PyBullet bodies: the floor, the walls and elements of a world
file, and the robot's planar chain, from its robot file."""

from __future__ import annotations

import math

import numpy as np

from appraisal_flow.sim.bullet import OBSTACLE, ROBOT, p
from appraisal_flow.sim.raycast import Solids
from appraisal_flow.sim.world import Element

ROBOT_COLOR = (0.15, 0.15, 0.15, 1.0)


def _rgba(color: tuple[float, float, float]) -> list[float]:
    return [*color, 1.0]


def _yaw_quaternion(degrees: float) -> list[float]:
    half = math.radians(degrees) / 2
    return [0.0, 0.0, math.sin(half), math.cos(half)]


class WorldBuilding:
    """How ``PyBulletEnvironment`` builds its world and puts its robot in it."""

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
