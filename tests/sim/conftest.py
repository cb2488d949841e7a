"""Small worlds and environments for the simulator tests."""

from __future__ import annotations

import numpy as np
import pytest

from appraisal_flow.sim.khepera import KheperaEnvironment
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.world import World


def make_world(*elements: dict, x: float = 0.0, y: float = 0.0, theta_deg: float = 0.0) -> World:
    """A 1 m walled square with the given elements and one start pose."""
    return World.model_validate(
        {
            "name": "test",
            "size": [1.0, 1.0],
            "elements": list(elements),
            "starts": [{"x": x, "y": y, "theta_deg": theta_deg}],
        }
    )


@pytest.fixture(scope="session")
def robot():
    return load_robot()


@pytest.fixture
def env_for(robot):
    """Build environments from worlds; close them all after the test."""
    made = []

    def build(world: World, seed: int = 0) -> KheperaEnvironment:
        env = KheperaEnvironment(world, robot)
        env.reset(np.random.default_rng(seed))
        made.append(env)
        return env

    yield build
    for env in made:
        env.close()


def drive(env: KheperaEnvironment, left: int, right: int, steps: int) -> None:
    for _ in range(steps):
        env.sense()
        env.set_motors(left, right)
        env.act()
