"""The supervisor: ground truth the robot's controller never sees directly.

Each control step it records the pose, what the robot touches (which element, of which
kind), whether it is stuck, which forbidden zone it is in, the distance it travelled and how
many obstacles lie near it (``Nearby``). It also raises the danger signal while the robot is
inside a forbidden zone (the paper's "policeman").
"""

from __future__ import annotations

import math
from collections import Counter
from typing import Any

import numpy as np

from appraisal_flow.core.environment import Truth, truth_metrics
from appraisal_flow.core.ports import Event, Integer, PortType, Scalar
from appraisal_flow.sim.world import SOLID_KINDS, Element

SPIN_TURN = math.radians(2.0)  # rad per step; spinning in place at 10/-10 turns ~5.6 deg a step
SPIN_DISTANCE = 0.0005  # m per step; driving forward at 10 covers 2.6 mm a step
COVERAGE_CELL = 0.05  # m: the side of the grid cells that coverage counts
# m: obstacles_near counts the obstacles within this distance of the robot's centre unless
# the graph's metrics say otherwise (obstacle_radius): half the usual gap between two city
# blocks (0.3 m), three times the Khepera's IR range (50 mm), so it tells an open street or
# square (0) from a place beside a building, a wall or a park (1 or more), not only a contact
NEAR_RADIUS = 0.15
NEAR_CELL = 0.01  # m: the side of the grid cells whose sure counts Nearby works out at once
NEAR_CELLS = 400  # at most this many cells a side (a larger floor gets larger cells)
UNIFORM_STEP = 0.01  # m: the grid of places the uniform reference averages over
UNIFORM_POINTS = 250_000  # at most this many places (a larger floor: a coarser grid)

# Metric columns every simulator run gets, in the graph's metrics format: it offers all the
# ground truth (``record_types``), contacts by each kind of solid included.
DEFAULT_METRICS: dict[str, dict[str, Any]] = truth_metrics([t.key for t in Truth], SOLID_KINDS)


def labels(elements: list[Element]) -> tuple[str, ...]:
    """``none`` then a distinct name per element: its own, else its kind and index; a name
    that repeats (or is ``none``) gets ``#1``, ``#2``, ... in order."""
    names = [e.name or f"{e.kind} {i}" for i, e in enumerate(elements)]
    counts = Counter(["none", *names])
    seen: Counter[str] = Counter()
    distinct = []
    for name in names:
        if counts[name] > 1:
            seen[name] += 1
            name = f"{name} #{seen[name]}"
        distinct.append(name)
    return ("none", *distinct)


def record_types(zones: list[Element], solids: list[Element]) -> dict[str, PortType]:
    """The supervisor's per-step columns, in row order, with their types: all the ground
    truth the framework knows (``Truth``)."""
    return {
        Truth.X.key: Scalar(),  # m
        Truth.Y.key: Scalar(),  # m
        Truth.THETA.key: Scalar(-math.pi, math.pi),  # rad
        Truth.CONTACT.key: Event(),  # touching a solid
        Truth.CONTACT_ONSET.key: Event(),  # touching now, not on the step before
        # the nearest touched, and its kind
        Truth.CONTACT_ELEMENT.key: Integer(-1, len(solids) - 1, labels(solids)),
        Truth.CONTACT_KIND.key: Integer(-1, len(SOLID_KINDS) - 1, ("none", *SOLID_KINDS)),
        Truth.STUCK.key: Event(),  # commanded to move but (almost) did not
        Truth.ZONE.key: Integer(-1, len(zones) - 1, labels(zones)),  # the zone it is in
        Truth.ZONE_ENTRY.key: Event(),  # entered a forbidden zone this step
        Truth.DANGER.key: Event(),  # the danger signal sent to the robot
        Truth.DISTANCE.key: Scalar(0, None),  # m travelled by the centre this step
        Truth.SPINNING.key: Event(),  # turned more than SPIN_TURN, the centre (almost) still
        Truth.CELL.key: Integer(0, None),  # the COVERAGE_CELL grid cell the centre is in
        # solids and zones near (Nearby)
        Truth.OBSTACLES_NEAR.key: Integer(0, len(solids) + len(zones)),
    }


def gaps(element: Element, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """How far each point lies from the element's footprint, m (0 on or inside it)."""
    u, v = element.local(x, y)
    if element.kind == "cylinder":
        return np.maximum(np.hypot(u, v) - element.radius, 0.0)
    half_x, half_y = element.size[0] / 2, element.size[1] / 2
    return np.hypot(np.maximum(np.abs(u) - half_x, 0.0), np.maximum(np.abs(v) - half_y, 0.0))


class Nearby:
    """How many obstacles lie within ``radius`` (m) of a point: the solids (border walls,
    walls, boxes, buildings, cylinders, plates) and the forbidden zones (rivers, green
    spaces: the paper's robot is to keep out of them too) whose footprint's nearest point
    is that close, each element counted once (streets are not obstacles).

    Exact and cheap: the floor is cut into cells, and each cell knows at once the obstacles
    every point of it is near (its centre within ``radius`` less half the cell's diagonal:
    a gap changes by at most the distance moved) and the few on the edge, which ``count``
    measures for the point itself."""

    def __init__(
        self,
        solids: list[Element],
        zones: list[Element],
        size: tuple[float, float],
        radius: float = NEAR_RADIUS,
    ):
        self.solids, self.zones, self.radius = solids, zones, radius
        self.half_x, self.half_y = size[0] / 2, size[1] / 2
        self.cell = max(NEAR_CELL, max(size) / NEAR_CELLS)
        self.cells_x, self.cells_y = math.ceil(size[0] / self.cell), math.ceil(size[1] / self.cell)
        ix, iy = np.meshgrid(np.arange(self.cells_x), np.arange(self.cells_y))
        x = -self.half_x + (ix.ravel() + 0.5) * self.cell  # cell k = ix + cells_x * iy
        y = -self.half_y + (iy.ravel() + 0.5) * self.cell
        reach = self.cell * math.sqrt(0.5) + 1e-9  # half the diagonal, and rounding
        sure = np.zeros(len(x), np.int64)
        edges: dict[int, list[tuple[float, ...]]] = {}
        for element in self.obstacles:
            between = gaps(element, x, y)
            sure += between + reach <= radius
            for k in np.flatnonzero((between - reach <= radius) & (between + reach > radius)):
                edges.setdefault(int(k), []).append(self._shape(element))
        # per cell: its count when no obstacle is on the edge, else (sure count, edge shapes)
        self.cells: list[Any] = sure.tolist()
        for k, shapes in edges.items():
            self.cells[k] = (self.cells[k], tuple(shapes))
        self.everything = (0, tuple(self._shape(e) for e in self.obstacles))  # off the floor

    @property
    def obstacles(self) -> list[Element]:
        return [*self.solids, *self.zones]

    def _shape(self, element: Element) -> tuple[float, ...]:
        """What ``count`` measures an obstacle on a cell's edge by: centre, yaw's cosine and
        sine, half sizes, and for a cylinder the square of its radius plus ``radius`` (else
        -1)."""
        cx, cy, c, s, half_x, half_y = element.frame
        reach = (element.radius + self.radius) ** 2 if element.kind == "cylinder" else -1.0
        return cx, cy, c, s, half_x, half_y, reach

    def count(self, x: float, y: float) -> int:
        """The obstacles within the radius of (x, y): the cell's sure count, and those on its
        edge measured (written out, in plain floats: it runs every step)."""
        ix, iy = int((x + self.half_x) // self.cell), int((y + self.half_y) // self.cell)
        if 0 <= ix < self.cells_x and 0 <= iy < self.cells_y:
            cell = self.cells[ix + self.cells_x * iy]
            if cell.__class__ is int:  # no obstacle on the edge: the usual case
                return cell
        else:
            cell = self.everything
        found, shapes = cell
        radius = self.radius
        for cx, cy, c, s, half_x, half_y, reach in shapes:
            dx, dy = x - cx, y - cy
            u, v = c * dx + s * dy, c * dy - s * dx
            if reach >= 0:  # a cylinder: its centre within its radius plus ours
                found += u * u + v * v <= reach
                continue
            u, v = abs(u) - half_x, abs(v) - half_y  # a box: how far out along each side
            if u <= 0:
                found += v <= radius
            elif v <= 0:
                found += u <= radius
            else:
                found += u * u + v * v <= radius * radius
        return found

    def uniform(self, clearance: float) -> float | None:
        """The mean count over the free floor, the reference a robot's time-weighted mean
        is read against: the places where a robot of radius ``clearance`` (m) could be put
        (its body on the floor and clear of the solids, its centre outside the forbidden
        zones), on a fixed grid (centres of ``UNIFORM_STEP`` cells, coarser on a large
        floor); None when there is no such place."""
        step = max(UNIFORM_STEP, math.sqrt(4 * self.half_x * self.half_y / UNIFORM_POINTS))
        xs = np.arange(-self.half_x + step / 2, self.half_x, step)
        ys = np.arange(-self.half_y + step / 2, self.half_y, step)
        x, y = (a.ravel() for a in np.meshgrid(xs, ys))
        free = (np.abs(x) <= self.half_x - clearance) & (np.abs(y) <= self.half_y - clearance)
        count = np.zeros(len(x), np.int64)
        for element in self.obstacles:
            between = gaps(element, x, y)
            count += between <= self.radius
            free &= between >= clearance if element.solid else between > 0
        return float(count[free].mean()) if free.any() else None


class Records:
    """Per-step rows: kept as plain tuples (an append is cheap), packed into one numpy array
    per column every ``PACK`` steps (so memory stays compact)."""

    PACK = 1024

    def __init__(self, dtypes: dict[str, Any]):
        self.dtypes = dtypes
        self.rows: list[tuple] = []
        self.packed: dict[str, list[np.ndarray]] = {name: [] for name in dtypes}

    def append(self, row: tuple) -> None:
        self.rows.append(row)
        if len(self.rows) == self.PACK:
            self._pack()

    def _pack(self) -> None:
        if self.rows:
            for (name, dtype), values in zip(self.dtypes.items(), zip(*self.rows), strict=True):
                self.packed[name].append(np.array(values, dtype))
            self.rows = []

    def arrays(self) -> dict[str, np.ndarray]:
        """The columns of the steps recorded so far (copies)."""
        self._pack()
        out = {}
        for name, chunks in self.packed.items():
            joined = np.concatenate(chunks) if chunks else np.zeros(0, self.dtypes[name])
            self.packed[name] = [joined] if chunks else []
            out[name] = joined.copy()
        return out

    def take(self) -> dict[str, np.ndarray]:
        """``arrays()``, then forget them."""
        out = self.arrays()
        for chunks in self.packed.values():
            chunks.clear()
        return out


class Supervisor:
    """Watches forbidden zones with hysteresis and records ground truth every step.

    The robot is in a zone once its centre is inside it, and leaves only when its centre is
    ``hysteresis`` (m) outside it, so wobbling on an edge counts as one entry. Contacts are
    by element: ``solids`` lists what can be touched, in the order ``contact_element``
    numbers them. ``nearby`` counts the obstacles near the robot (``count_within`` sets its
    radius).
    """

    def __init__(
        self,
        zones: list[Element],
        solids: list[Element],
        size: tuple[float, float] = (1.0, 1.0),
        hysteresis: float = 0.01,
        stuck_ratio: float = 0.1,
    ):
        self.zones = zones
        self.size = size
        self.half_x, self.half_y = size[0] / 2, size[1] / 2
        self.cells_x = math.ceil(size[0] / COVERAGE_CELL)
        self.columns = record_types(zones, solids)
        self.zone_names = list(self.columns[Truth.ZONE.key].labels[1:])
        self.kind_of = [SOLID_KINDS.index(e.kind) for e in solids]  # element -> kind index
        self.nearby = Nearby(solids, zones, size)
        self.hysteresis = hysteresis
        self.stuck_ratio = stuck_ratio
        self.reset(0.0, 0.0)

    def count_within(self, radius: float, clearance: float) -> float | None:
        """Count the obstacles within ``radius`` (m) of the robot from now on; the same
        count over the free floor for a robot of radius ``clearance`` (``Nearby.uniform``)."""
        nearby = self.nearby
        if radius != nearby.radius:  # the cells are made for one radius
            self.nearby = nearby = Nearby(nearby.solids, nearby.zones, self.size, radius)
        return nearby.uniform(clearance)

    def reset(self, x: float, y: float) -> None:
        """Forget the records; start in whatever zone (x, y) is in."""
        self.records = Records({name: t.dtype for name, t in self.columns.items()})
        self.zone = -1
        self.zone = self._zone_at(x, y)
        self.contact = False
        self.theta: float | None = None
        self.last: tuple = ()  # the last step's row

    @property
    def danger(self) -> bool:
        return self.zone >= 0

    def _zone_at(self, x: float, y: float) -> int:
        if self.zone >= 0 and self.zones[self.zone].contains_point(x, y, self.hysteresis):
            return self.zone
        for i, zone in enumerate(self.zones):
            if zone.contains_point(x, y):
                return i
        return -1

    def update(
        self,
        pose: tuple[float, float, float],
        distance: float,
        element: int,
        commanded: float,
        moved: float,
    ) -> None:
        """Record one control step: ``element`` is the touched solid's index (-1 none);
        ``commanded`` and ``moved`` are wheel travels (m)."""
        x, y, theta = pose
        zone = self._zone_at(x, y) if self.zones else -1
        entry = zone >= 0 and zone != self.zone
        contact = element >= 0
        onset = contact and not self.contact
        kind = self.kind_of[element] if contact else -1
        stuck = commanded > 1e-9 and moved < self.stuck_ratio * commanded
        turn = 0.0 if self.theta is None else abs(math.remainder(theta - self.theta, math.tau))
        spinning = turn > SPIN_TURN and distance < SPIN_DISTANCE
        self.zone, self.contact, self.theta = zone, contact, theta
        cell = int((x + self.half_x) // COVERAGE_CELL) + self.cells_x * int(
            (y + self.half_y) // COVERAGE_CELL
        )
        row = (x, y, theta, contact, onset, element, kind, stuck, zone, entry, zone >= 0, distance)
        near = self.nearby.count(x, y)
        self.last = (*row, spinning, max(cell, 0), near)  # this step's ground truth
        self.records.append(self.last)

    def state(self) -> dict[str, np.ndarray]:
        """What carries over from one step to the next (not the records): the zone it is in
        (hysteresis), whether it touched, its last heading (if it has taken a step)."""
        return {
            "zone": np.array(self.zone),
            "contact": np.array(self.contact),
            "stepped": np.array(self.theta is not None),
            "theta": np.array(0.0 if self.theta is None else self.theta),
        }

    def state_types(self) -> dict[str, PortType]:
        """Each state key's type: what ``load_state`` takes, checked by the port types."""
        zone = self.columns[Truth.ZONE.key]
        return {"zone": zone, "contact": Event(), "stepped": Event(), "theta": Scalar()}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what ``state()`` gave (checked against ``state_types`` by the caller)."""
        self.zone, self.contact = int(state["zone"]), bool(state["contact"])
        self.theta = float(state["theta"]) if bool(state["stepped"]) else None

    def ground_truth(self) -> dict[str, np.ndarray]:
        """The records since the reset or the last ``take``."""
        return self.records.arrays()

    def take(self) -> dict[str, np.ndarray]:
        """The records since the reset or the last ``take``, then forget them."""
        return self.records.take()
