"""The boundary between a graph and a simulator (or a real robot): what a backend provides.

The core knows nothing of PyBullet. A backend implements ``Environment``; blocks that talk
to it (sensor sources, motor sinks) declare ``environment = "<kind>"`` and are handed the
environment with ``bind(env)`` before the first step. A backend registers a factory under
its kind in the entry-point group ``appraisal_flow.environments``
(``khepera = "appraisal_flow.sim:make_environment"``), so ``run`` and the reports never name
a particular robot: adding a backend is one new module and one entry point.

One control step is ``sense()`` (read the sensors), the graph's step, then ``act()``
(apply the motor commands, advance one control period, let the supervisor record).
"""

from __future__ import annotations

from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.ports import PortType

ENTRY_POINT_GROUP = "appraisal_flow.environments"


@runtime_checkable
class Environment(Protocol):
    kind: str  # what blocks ask for, e.g. "khepera"

    def reset(self, rng: np.random.Generator) -> None:
        """Put the world back to its start state, drawing every random choice from rng
        (kept as it is: the runner saves and restores its state)."""

    def sense(self) -> None:
        """Read the sensors for this control step (before the graph runs)."""

    def act(self) -> None:
        """Apply the motor commands the graph wrote and advance one control period."""

    # -- what the backend offers, by name -------------------------------------------------
    def sensors(self) -> dict[str, PortType]:
        """Each sensor the robot has, with its type (named entries: the IR sensors)."""

    def motors(self) -> dict[str, PortType]:
        """Each motor command with its range (``left``/``right`` in -20..20)."""

    def records(self) -> dict[str, PortType]:
        """The supervisor's per-step ground-truth columns (pose, contacts by element kind,
        zones, ...), with their types; int columns name their values (``labels``)."""

    def take_records(self) -> dict[str, np.ndarray]:
        """The records of the steps since the last call, one array per column, then forget
        them (a long run writes them out piece by piece)."""

    def default_metrics(self) -> dict[str, dict[str, Any]]:
        """Metric columns every run on this backend gets (``contacts``, ``stuck_steps``,
        ...), in the graph's metrics format over ``supervisor.<column>``."""

    def pose(self) -> tuple[float, float, float]:
        """The robot's pose now: x m, y m, heading rad."""

    def place(self, x: float, y: float, theta: float) -> dict[str, Any]:
        """Ground truth about a pose, for reports: the zone it is in and the nearest thing
        straight ahead within reach (``inside``, ``inside_kind``, ``ahead``, ``ahead_kind``,
        ``ahead_m``; None where there is nothing)."""

    # -- checkpoints -------------------------------------------------------------------
    def state(self) -> dict[str, np.ndarray]:
        """Everything that changes while running (physics, pose, velocities, supervisor
        counters), as named arrays; with ``load_state`` it continues bit for bit."""

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what ``state()`` gave, into an environment built from the same files and
        reset; a state that does not fit is a ``ValueError`` naming what is wrong."""

    def identity(self) -> dict[str, str]:
        """What the environment was built from, as content hashes (``world``, ``robot``):
        a checkpoint from other files is refused."""

    # -- pictures ------------------------------------------------------------------------
    def draw_map(self, ax: Any) -> None:
        """Draw the world from above on a matplotlib axes, with a legend per element kind."""

    def close(self) -> None:
        """Release the simulator."""


def make_environment(kind: str, world: str | Path, dt: float, gui: bool = False) -> Environment:
    """The backend registered for ``kind``, built on ``world`` with control period ``dt``."""
    factories = {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}
    if kind not in factories:
        known = ", ".join(sorted(factories)) or "none"
        raise UserError(
            Problem(
                Location("<environment>"), f"no simulator backend for {kind!r} (known: {known})"
            )
        )
    return factories[kind].load()(world, dt=dt, gui=gui)
