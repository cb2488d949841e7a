"""What a run takes when the user says nothing, and the bounds of what they may say: each
defined once, here, for every command, the Gymnasium environments and the run directory.

``find_robot`` and ``find_world`` are the one place a default is put in for a robot or a
world a user did not give: the file given (found or not where it was given), else the one
the graph names (at its line), else the default.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from appraisal_flow.core.errors import COMMAND_LINE, Location
from appraisal_flow.core.files import resolve

if TYPE_CHECKING:
    from appraisal_flow.core.spec import GraphSpec

DEFAULT_ROBOT = "khepera"  # a graph that names no robot runs on the Khepera
DEFAULT_WORLD = "city"  # a drive's and a Gymnasium robot's without a graph: the paper's town
DEFAULT_DT = 0.032  # s: a control period where neither a graph nor the robot file names one
DEFAULT_STEPS = 1000  # control steps of a run (and of each sweep member) without --steps
MAX_STEPS = 10**12  # control steps of one run (a million simulated years at 32 ms)
MAX_SEED = 2**63 - 1  # seeds are whole numbers that fit in 64 bits
SEED_RANGE = "0..2**63-1"  # the seeds, as messages say them
MAX_WORKERS = 256  # members of a sweep run at once on one machine


def find_robot(
    given: str | Path | None, spec: GraphSpec | None = None, where: Location = COMMAND_LINE
) -> Path:
    """The robot file: ``given`` (found at ``where``), else the graph's ``robot:`` (at its
    line), else ``DEFAULT_ROBOT``."""
    if given is not None:
        return resolve(str(given), "robot", where)
    if spec is not None and spec.robot is not None:
        return resolve(spec.robot, "robot", _line(spec, "robot"))
    return resolve(DEFAULT_ROBOT, "robot")


def find_world(
    given: str | Path | None,
    spec: GraphSpec | None = None,
    where: Location = COMMAND_LINE,
    default: str | None = None,
) -> Path | None:
    """The world file: ``given`` (found at ``where``), else the graph's ``world:`` (at its
    line), else ``default`` (None: no world)."""
    if given is not None:
        return resolve(str(given), "world", where)
    if spec is not None and spec.world is not None:
        return resolve(spec.world, "world", _line(spec, "world"))
    return None if default is None else resolve(default, "world")


def _line(spec: GraphSpec, key: str) -> Location:
    return spec.where.get(key, Location(spec.source, 1, 1))
