"""The supervisor: ground truth the robot's controller never sees directly.

Each control step it records the pose, whether the robot touches an obstacle, whether it
is stuck, which forbidden zone it is in and the distance it travelled. It also raises the
danger signal while the robot is inside a forbidden zone (the paper's "policeman").
"""

from __future__ import annotations

import math

import numpy as np

from appraisal_flow.sim.world import Element

# Column name -> dtype of each per-step record.
FIELDS = {
    "x": np.float64,  # m
    "y": np.float64,  # m
    "theta": np.float64,  # rad, in (-pi, pi]
    "contact": np.bool_,  # touching an obstacle
    "contact_onset": np.bool_,  # touching now, not on the step before
    "stuck": np.bool_,  # commanded to move but (almost) did not
    "zone": np.int16,  # index into zone_names, -1 outside every forbidden zone
    "zone_entry": np.bool_,  # entered a forbidden zone this step
    "danger": np.bool_,  # the danger signal sent to the robot
    "distance": np.float64,  # m travelled by the centre this step
    "spinning": np.bool_,  # turned in place: more than SPIN_TURN with the centre (almost) still
}
SPIN_TURN = math.radians(2.0)  # rad per step; spinning in place at 10/-10 turns ~5.6 deg a step
SPIN_DISTANCE = 0.0005  # m per step; driving forward at 10 covers 2.6 mm a step


class Records:
    """Per-step rows: kept as plain tuples (an append is cheap), packed into one numpy array
    per column every ``PACK`` steps (so memory stays compact)."""

    PACK = 1024

    def __init__(self):
        self.rows: list[tuple] = []
        self.packed: dict[str, list[np.ndarray]] = {name: [] for name in FIELDS}

    def append(self, row: tuple) -> None:
        self.rows.append(row)
        if len(self.rows) == self.PACK:
            self._pack()

    def _pack(self) -> None:
        if self.rows:
            for (name, dtype), values in zip(FIELDS.items(), zip(*self.rows), strict=True):
                self.packed[name].append(np.array(values, dtype))
            self.rows = []

    def arrays(self) -> dict[str, np.ndarray]:
        """The columns of the steps recorded so far (copies)."""
        self._pack()
        out = {}
        for name, chunks in self.packed.items():
            out[name] = np.concatenate(chunks) if chunks else np.zeros(0, FIELDS[name])
            self.packed[name] = [out[name].copy()] if chunks else []
        return out


class Supervisor:
    """Watches forbidden zones with hysteresis and records ground truth every step.

    The robot is in a zone once its centre is inside it, and leaves only when its centre is
    ``hysteresis`` (m) outside it, so wobbling on an edge counts as one entry.
    """

    def __init__(self, zones: list[Element], hysteresis: float = 0.01, stuck_ratio: float = 0.1):
        self.zones = zones
        self.zone_names = [zone.name or f"{zone.kind} {i}" for i, zone in enumerate(zones)]
        self.hysteresis = hysteresis
        self.stuck_ratio = stuck_ratio
        self.reset(0.0, 0.0)

    def reset(self, x: float, y: float) -> None:
        """Forget the records; start in whatever zone (x, y) is in."""
        self.records = Records()
        self.zone = -1
        self.zone = self._zone_at(x, y)
        self.contact = False
        self.theta: float | None = None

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
        contact: bool,
        commanded: float,
        moved: float,
    ) -> None:
        """Record one control step: ``commanded`` and ``moved`` are wheel travels (m)."""
        x, y, theta = pose
        zone = self._zone_at(x, y) if self.zones else -1
        entry = zone >= 0 and zone != self.zone
        onset = contact and not self.contact
        stuck = commanded > 1e-9 and moved < self.stuck_ratio * commanded
        turn = 0.0 if self.theta is None else abs(math.remainder(theta - self.theta, math.tau))
        spinning = turn > SPIN_TURN and distance < SPIN_DISTANCE
        self.zone, self.contact, self.theta = zone, contact, theta
        row = (x, y, theta, contact, onset, stuck, zone, entry, zone >= 0, distance, spinning)
        self.records.append(row)

    def ground_truth(self) -> dict[str, np.ndarray]:
        return self.records.arrays()
