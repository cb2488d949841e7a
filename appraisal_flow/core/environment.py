"""The hook a simulator plugs into the runner: sense before the plan, act after it.

The core knows nothing of PyBullet. A backend implements this protocol; blocks that
talk to it (sensor sources, motor sinks) declare ``environment = "<kind>"`` and are
handed the environment with ``bind(env)`` before the first step.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class Environment(Protocol):
    kind: str  # what blocks ask for, e.g. "khepera"

    def reset(self, rng: np.random.Generator) -> None:
        """Put the world back to its start state, drawing every random choice from rng."""

    def sense(self) -> None:
        """Read the sensors for this control step (before the graph runs)."""

    def act(self) -> None:
        """Apply the motor commands the graph wrote and advance one control period."""

    def ground_truth(self) -> dict[str, np.ndarray]:
        """Per-step supervisor records so far (pose, contacts, ...), one array each."""

    def close(self) -> None:
        """Release the simulator."""
