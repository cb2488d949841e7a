"""The PyBullet simulation: robot and world files, the Khepera backend and its supervisor.

PyBullet is imported only when an environment is made, so loading the simulator
blocks (``appraisal-flow blocks``, ``validate``) stays quick and quiet.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from appraisal_flow.sim.khepera import KheperaEnvironment


def make_environment(world: str | Path, dt: float, gui: bool = False) -> KheperaEnvironment:
    """A Khepera in ``world`` (a bundled name such as ``city``, or a file path)."""
    import os

    from appraisal_flow.core.errors import UserError

    if gui and not os.environ.get("DISPLAY"):
        raise UserError(
            "--gui needs a display and DISPLAY is not set: run without --gui, "
            "or under a virtual screen (xvfb-run appraisal-flow run ... --gui)"
        )
    from appraisal_flow.sim.khepera import KheperaEnvironment
    from appraisal_flow.sim.robot import load_robot
    from appraisal_flow.sim.world import load_world

    return KheperaEnvironment(load_world(world), load_robot(), dt=dt, gui=gui)


_LAZY = {
    "KheperaEnvironment": "appraisal_flow.sim.khepera",
    "RobotSpec": "appraisal_flow.sim.robot",
    "load_robot": "appraisal_flow.sim.robot",
    "World": "appraisal_flow.sim.world",
    "bundled_worlds": "appraisal_flow.sim.world",
    "load_world": "appraisal_flow.sim.world",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'appraisal_flow.sim' has no attribute {name!r}")
