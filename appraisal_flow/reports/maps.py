"""Kept for ``run.py`` only, until it saves the trajectory through its environment
(``env.save_trajectory(records, path)``): then delete this module. The maps themselves
are the simulator's (``appraisal_flow.sim.maps``), so the reports know no world."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def save_trajectory(world: Any, ground_truth: dict[str, np.ndarray], path: Path | str) -> None:
    """The robot's path over the map of ``world`` (drawn by the simulator)."""
    from appraisal_flow.sim.maps import save_trajectory as save

    save(world, ground_truth, path)
