"""Rays against the world's solids in numpy, for the camera row.

Measured with pybullet 3.2.7: once the robot has moved, rays starting next to it cost
~20 us each (0.5 us elsewhere), although its own body is filtered out, so a 160-ray
camera row took ~3 ms. The world's solids are upright boxes and cylinders, so an exact
slab test against the few solids within reach of the rays costs ~0.1 ms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from appraisal_flow.sim.world import Element

TINY = 1e-12
CELL = 0.02  # m: the grid that remembers which solids lie near each place
SLACK = 1e-6  # m: how far apart a wedge and a footprint must be to be told apart


def _safe_inverse(values: np.ndarray) -> np.ndarray:
    return 1.0 / np.where(np.abs(values) < TINY, TINY, values)


@dataclass(frozen=True)
class Fan:
    """The horizontal wedge that rays from one point sweep: its two outermost directions
    (unit, horizontal) and 1 / cos of half the angle between them. A camera row's rays
    look ahead, a few tens of degrees wide, so most solids near the camera lie outside it.
    """

    left: tuple[float, float]
    right: tuple[float, float]
    stretch: float

    @classmethod
    def of(cls, dirs: np.ndarray) -> Fan | None:
        """The fan of these unit rays; None when they span half a turn or more, or one is
        nearly vertical (no wedge holds them)."""
        xy = dirs[:, :2]
        if len(xy) == 0 or np.hypot(xy[:, 0], xy[:, 1]).min() < 0.1:
            return None
        mx, my = xy.sum(axis=0) / np.hypot(*xy.sum(axis=0))
        angle = np.arctan2(xy[:, 1] * mx - xy[:, 0] * my, xy[:, 0] * mx + xy[:, 1] * my)
        low, high = float(angle.min()), float(angle.max())
        if high - low >= math.radians(170):
            return None
        base = math.atan2(my, mx)
        return cls(
            (math.cos(base + high), math.sin(base + high)),
            (math.cos(base + low), math.sin(base + low)),
            1.0 / math.cos((high - low) / 2),
        )

    def turned(self, c: float, s: float) -> Fan:
        """The same fan turned by the angle whose cosine and sine are (c, s)."""
        (lx, ly), (rx, ry) = self.left, self.right
        return Fan(
            (c * lx - s * ly, s * lx + c * ly), (c * rx - s * ry, s * rx + c * ry), self.stretch
        )

    def wedge(self, origin: np.ndarray, reach: float) -> Wedge:
        """A triangle holding every point of the rays within ``reach`` of the origin (the
        fan's sector of that radius), and its edges' unit normals."""
        ox, oy = float(origin[0]), float(origin[1])
        far = reach * self.stretch
        (lx, ly), (rx, ry) = self.left, self.right
        points = [(ox, oy), (ox + far * lx, oy + far * ly), (ox + far * rx, oy + far * ry)]
        ex, ey = rx - lx, ry - ly
        length = math.hypot(ex, ey) or 1.0
        return points, [(-ly, lx), (-ey / length, ex / length), (-ry, rx)]


Wedge = tuple[list[tuple[float, float]], list[tuple[float, float]]]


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
        self._near: dict[tuple[int, int, float], list[int]] = {}
        # boxes turned alike share their slabs' inverse steps, for as long as the rays
        # (``dirs``, the same object while the robot does not turn) stay the same
        turns = list(zip(self.cos.tolist(), self.sin.tolist()))
        self._turn = [turns.index(t) for t in turns]
        self._rays: np.ndarray | None = None
        self._inverse_z = np.zeros(0)
        self._inverse: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        # each footprint as a box for the wedge test (a cylinder: the square around it):
        # its centre, its two axes with their half lengths, its corners
        self._outlines = []
        for e in ordered:
            cx, cy, c, s, hx, hy = e.frame
            if e.kind == "cylinder":
                c, s, hx, hy = 1.0, 0.0, e.radius, e.radius
            axes = [(c, s, hx), (-s, c, hy)]
            corners = [
                (cx + a * hx * c - b * hy * s, cy + a * hx * s + b * hy * c)
                for a, b in ((1, 1), (1, -1), (-1, -1), (-1, 1))
            ]
            self._outlines.append((cx, cy, axes, corners))

    def facing(self, origin: np.ndarray, reach: float, wedge: Wedge | None) -> list[int]:
        """Indices of the solids near the origin whose footprint meets the wedge (all near
        ones without a wedge): a superset of those rays inside it can meet within reach."""
        near = self.near(origin, reach)
        if not near or wedge is None:
            return near
        points, normals = wedge
        return [i for i in near if self._meets(i, points, normals)]

    def _meets(self, i: int, points: list, normals: list) -> bool:
        """Whether solid i's footprint and the triangle overlap on every separating axis
        (theirs and the triangle's: two convex shapes apart are apart on one of them)."""
        cx, cy, axes, corners = self._outlines[i]
        (ox, oy), (lx, ly), (rx, ry) = points  # written out: this runs a few times a step
        for ux, uy, half in axes:  # the footprint's own axes, from its centre
            o = (ox - cx) * ux + (oy - cy) * uy
            left = (lx - cx) * ux + (ly - cy) * uy
            right = (rx - cx) * ux + (ry - cy) * uy
            if min(o, left, right) > half + SLACK or max(o, left, right) < -half - SLACK:
                return False
        for nx, ny in normals:  # the triangle's edges
            o, left, right = ox * nx + oy * ny, lx * nx + ly * ny, rx * nx + ry * ny
            seen = [x * nx + y * ny for x, y in corners]
            if min(seen) > max(o, left, right) + SLACK or max(seen) < min(o, left, right) - SLACK:
                return False
        return True

    def near(self, origin: np.ndarray, reach: float) -> list[int]:
        """Indices of the solids that may lie within ``reach`` (horizontally) of the origin:
        a superset of those that do, remembered per 2 cm grid cell. A gap changes by at
        most the distance moved, so a solid within reach of the origin is within reach plus
        half a cell's diagonal of the cell's centre."""
        x, y = float(origin[0]), float(origin[1])
        key = (int(x // CELL), int(y // CELL), reach)
        found = self._near.get(key)
        if found is None:
            centre = np.array([(key[0] + 0.5) * CELL, (key[1] + 0.5) * CELL, 0.0])
            found = np.flatnonzero(self.gaps(centre) <= reach + CELL * 0.7072).tolist()
            self._near[key] = found
        return found

    def cast(
        self,
        origin: np.ndarray,
        dirs: np.ndarray,
        max_distance: float,
        candidates: list[int] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """First hit along each unit ray within max_distance: (distance, solid index);
        (inf, -1) where a ray hits nothing. Only the ``candidates`` are tested (default: the
        solids ``near`` the origin). Solids beyond reach are hit, if at all, beyond it, so
        testing a few of them too changes nothing."""
        if candidates is None:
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
