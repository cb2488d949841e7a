"""``check_environment`` passes a backend that keeps the environment contract (the numpy
point robot of tests/point_robot.py) and names the check each broken variant fails."""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np
import pytest

from appraisal_flow.core.ports import Event, Integer, Scalar
from appraisal_flow.testing import check_environment
from tests.point_robot import ROBOT, PointRobot
from tests.support import ROOT

ARENA = ROOT / "sims" / "worlds" / "arena.yaml"


def build(backend: type[PointRobot]) -> PointRobot:
    return backend(ROBOT, ARENA, dt=0.032)


class Refusing(PointRobot):
    """Refuses a command beyond its range instead of clipping it: also the contract."""

    out_of_range = "refuse"

    def step(self, action):
        low, high = self.spec["command_min"], self.spec["command_max"]
        beyond = [wheel for wheel, value in action.items() if not low <= value <= high]
        if beyond:
            raise ValueError(f"commands {beyond} beyond [{low}, {high}]")
        return super().step(action)


class ReadsAboveTop(PointRobot):
    """An IR reading above the declared top."""

    def _readings(self):
        return {"ir": self.ir + self.spec["ir"]["top"], "danger": False}


class StateWithoutRng(PointRobot):
    """Leaves the noise generator out of its state: a restored run draws other noise."""

    def state(self):
        return {"pose": self.pose.copy(), "ir": self.ir.copy()}

    def load_state(self, state):
        self.pose, self.ir = state["pose"].copy(), state["ir"].copy()
        return self._readings()


class ResetIgnoresSeed(PointRobot):
    """Starts from fresh entropy whatever the seed."""

    def reset(self, seed):
        return super().reset(np.random.SeedSequence())


class ClaimsToRefuse(PointRobot):
    """Declares that it refuses commands beyond their range, but clips them."""

    out_of_range = "refuse"


class ClipsNothing(PointRobot):
    """Declares that it clips commands beyond their range, but obeys them."""

    def step(self, action):
        self.spec = {**self.spec, "command_min": -1e9, "command_max": 1e9}
        return super().step(action)


class ReusesReadings(PointRobot):
    """Hands out its own IR array and writes the next readings into it."""

    def _sense(self):
        self.ir[:] = super()._sense()
        return self.ir

    def _readings(self):
        return {"ir": self.ir, "danger": False}


class TruthWithoutCopy(PointRobot):
    """Gives its ground truth as a read-only view that cannot be copied to keep."""

    def step(self, action):
        readings, truth = super().step(action)
        return readings, _View(truth)


class _View(Mapping):
    def __init__(self, row):
        self._row = row

    def __getitem__(self, key):
        return self._row[key]

    def __iter__(self):
        return iter(self._row)

    def __len__(self):
        return len(self._row)


class ClosesOnce(PointRobot):
    """Fails when closed a second time."""

    def close(self):
        if getattr(self, "closed", False):
            raise RuntimeError("already closed")
        self.closed = True


class DeclaresUnrecorded(PointRobot):
    """Declares zone entries among its records but never records one."""

    def records(self):
        return super().records() | {"zone_entry": Event()}


class RecordsUndeclared(PointRobot):
    """Records the distance travelled in its truth rows without declaring it."""

    def step(self, action):
        readings, truth = super().step(action)
        return readings, {**truth, "distance": 0.0}


class ContactOnsetAsFloat(PointRobot):
    """Declares a known ground-truth column with another kind than the contract's."""

    def records(self):
        return super().records() | {"contact_onset": Scalar()}


class KindsUnnamed(PointRobot):
    """Declares the kind of what it touches without naming the kinds (no labels)."""

    def records(self):
        return super().records() | {"contact_kind": Integer(-1, 0)}


class MetricsOfUnrecorded(PointRobot):
    """Gives a default metric over a column it does not record."""

    def default_metrics(self):
        return super().default_metrics() | {
            "danger_entries": {"of": "supervisor.zone_entry", "agg": "sum"}
        }


class MapWithoutSize(PointRobot):
    """Gives a world map the reports cannot draw."""

    def world_map(self):
        return {k: v for k, v in super().world_map().items() if k != "size"}


class CountsNothingUseful(PointRobot):
    """Offers to count the obstacles near it, but gives no radius."""

    def count_obstacles(self, radius):
        return {"obstacle_radius": None, "obstacles_uniform": 0.0}


@pytest.mark.parametrize("backend", [PointRobot, Refusing])
def test_check_environment_passes_the_point_robot_clipping_or_refusing(backend):
    check_environment(build(backend), steps=30)


@pytest.mark.parametrize(
    "backend, check",
    [
        (ReadsAboveTop, "reset readings fit"),
        (StateWithoutRng, "load_state continues bit for bit"),
        (ResetIgnoresSeed, "reset with the same seed replays the run"),
        (ClaimsToRefuse, "an action out of range is refused"),
        (ClipsNothing, "an action out of range acts as the clipped one"),
        (ReusesReadings, "earlier readings are not modified"),
        (TruthWithoutCopy, "truth rows copy to a dict"),
        (ClosesOnce, "close runs"),
        (DeclaresUnrecorded, "truth rows fit records()"),
        (RecordsUndeclared, "truth rows fit records()"),
        (ContactOnsetAsFloat, "known ground truth has its kind"),
        (KindsUnnamed, "known ground truth has its kind"),
        (MetricsOfUnrecorded, "default metrics read recorded columns"),
        (MapWithoutSize, "world_map gives a map the reports draw"),
        (CountsNothingUseful, "count_obstacles gives a radius and a count"),
    ],
)
def test_check_environment_fails_a_broken_backend_naming_the_check(backend, check):
    failed = re.escape(f"{backend.__name__}: check '{check}' failed")
    with pytest.raises(AssertionError, match=failed):
        check_environment(build(backend), steps=30)


def test_the_point_robot_refuses_a_state_of_another_shape():
    env = build(PointRobot)
    env.reset(0)
    state = env.state()
    with pytest.raises(ValueError, match="pose"):
        env.load_state({**state, "pose": state["pose"][:2]})
