"""Rays against the world's solids in numpy, for the camera row.

Measured with pybullet 3.2.7: once the robot has moved, rays starting next to it cost
~20 us each (0.5 us elsewhere), although its own body is filtered out, so a 160-ray
camera row took ~3 ms. The world's solids are upright boxes and cylinders, so an exact
slab test against the few solids within reach of the rays costs ~0.1 ms.
"""

from __future__ import annotations

import numpy as np

from appraisal_flow.sim.world import Element

TINY = 1e-12
CELL = 0.02  # m: the grid that remembers which solids lie near each place


def _safe_inverse(values: np.ndarray) -> np.ndarray:
    return 1.0 / np.where(np.abs(values) < TINY, TINY, values)


class Solids:
    """The world's solids as arrays: oriented boxes and upright cylinders, floor to top."""

    def __init__(self, elements: list[Element]):
        self.boxes = [e for e in elements if e.kind != "cylinder"]
        self.cylinders = [e for e in elements if e.kind == "cylinder"]
        ordered = self.boxes + self.cylinders
        self.colors = np.array(
            [np.round(np.asarray(e.color) * 255) for e in ordered], np.uint8
        ).reshape(-1, 3)
        self.center = np.array([e.center for e in ordered]).reshape(-1, 2)
        self.top = np.array([e.top for e in ordered])
        self.half = np.array([(e.size[0] / 2, e.size[1] / 2) for e in self.boxes]).reshape(-1, 2)
        yaw = np.radians([e.yaw_deg for e in self.boxes])
        self.cos, self.sin = np.cos(yaw), np.sin(yaw)
        self.radius = np.array([e.radius for e in self.cylinders])
        self._near: dict[tuple[int, int, float], np.ndarray] = {}
        # boxes turned alike share their slabs' inverse steps, for as long as the rays
        # (``dirs``, the same object while the robot does not turn) stay the same
        turns = list(zip(self.cos.tolist(), self.sin.tolist()))
        self._turn = [turns.index(t) for t in turns]
        self._rays: np.ndarray | None = None
        self._inverse_z = np.zeros(0)
        self._inverse: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def near(self, origin: np.ndarray, reach: float) -> np.ndarray:
        """Indices of the solids that may lie within ``reach`` (horizontally) of the origin:
        a superset of those that do, remembered per 2 cm grid cell. A gap changes by at
        most the distance moved, so a solid within reach of the origin is within reach plus
        half a cell's diagonal of the cell's centre."""
        key = (int(origin[0] // CELL), int(origin[1] // CELL), reach)
        found = self._near.get(key)
        if found is None:
            centre = np.array([(key[0] + 0.5) * CELL, (key[1] + 0.5) * CELL, 0.0])
            found = np.flatnonzero(self.gaps(centre) <= reach + CELL * 0.7072)
            self._near[key] = found
        return found

    def cast(
        self, origin: np.ndarray, dirs: np.ndarray, max_distance: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """First hit along each unit ray within max_distance: (distance, solid index);
        (inf, -1) where a ray hits nothing. Solids beyond reach are hit, if at all, beyond
        it, so testing a few of them too (``near``) changes nothing."""
        candidates = self.near(origin, max_distance)
        distance = np.full(len(dirs), np.inf)
        index = np.full(len(dirs), -1)
        if not len(candidates):
            return distance, index
        if dirs is not self._rays:
            self._rays, self._inverse_z, self._inverse = dirs, _safe_inverse(dirs[:, 2]), {}
        inv_z = self._inverse_z
        for i in candidates:  # a handful at most: the bottom row looks ~10 cm ahead
            t = (
                self._box(i, origin, dirs)
                if i < len(self.boxes)
                else self._cylinder(i, origin, dirs)
            )
            z1, z2 = -origin[2] * inv_z, (self.top[i] - origin[2]) * inv_z
            near = np.maximum(t[0], np.minimum(z1, z2))
            far = np.minimum(t[1], np.maximum(z1, z2))
            hit = np.where((near <= far) & (far >= 0), np.maximum(near, 0), np.inf)
            closer = hit < distance
            distance[closer], index[closer] = hit[closer], i
        return distance, index

    def gaps(self, origin: np.ndarray) -> np.ndarray:
        """Horizontal distance from the origin to each solid's footprint (0 above it)."""
        ox, oy = origin[0] - self.center[:, 0], origin[1] - self.center[:, 1]
        boxes = len(self.boxes)
        u = np.abs(self.cos * ox[:boxes] + self.sin * oy[:boxes]) - self.half[:, 0]
        v = np.abs(-self.sin * ox[:boxes] + self.cos * oy[:boxes]) - self.half[:, 1]
        box_gap = np.hypot(np.maximum(u, 0), np.maximum(v, 0))
        cylinder_gap = np.hypot(ox[boxes:], oy[boxes:]) - self.radius
        return np.concatenate([box_gap, cylinder_gap])

    def _box(self, i: int, origin: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, ...]:
        """Entry and exit distances of the rays through box i's footprint slabs."""
        c, s = self.cos[i], self.sin[i]
        ox, oy = origin[0] - self.center[i, 0], origin[1] - self.center[i, 1]
        start = (c * ox + s * oy, -s * ox + c * oy)
        inverses = self._inverse.get(self._turn[i])
        if inverses is None:
            step = (c * dirs[:, 0] + s * dirs[:, 1], -s * dirs[:, 0] + c * dirs[:, 1])
            inverses = self._inverse[self._turn[i]] = tuple(_safe_inverse(x) for x in step)
        near, far = -np.inf, np.inf
        for axis, inverse in enumerate(inverses):
            t1 = (-self.half[i, axis] - start[axis]) * inverse
            t2 = (self.half[i, axis] - start[axis]) * inverse
            near, far = np.maximum(near, np.minimum(t1, t2)), np.minimum(far, np.maximum(t1, t2))
        return near, far

    def _cylinder(self, i: int, origin: np.ndarray, dirs: np.ndarray) -> tuple[np.ndarray, ...]:
        """Entry and exit distances of the rays through cylinder i's circle."""
        ox, oy = origin[0] - self.center[i, 0], origin[1] - self.center[i, 1]
        dx, dy = dirs[:, 0], dirs[:, 1]
        a = np.maximum(dx * dx + dy * dy, TINY)
        b = 2 * (ox * dx + oy * dy)
        c = ox * ox + oy * oy - self.radius[i - len(self.boxes)] ** 2
        disc = b * b - 4 * a * c
        root = np.sqrt(np.maximum(disc, 0))
        miss = disc < 0
        near = np.where(miss, np.inf, (-b - root) / (2 * a))
        far = np.where(miss, -np.inf, (-b + root) / (2 * a))
        return near, far
