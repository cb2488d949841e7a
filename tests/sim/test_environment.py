"""The PyBullet backend behind the Environment contract: found through the robot file's
``backend:`` entry point, and keeping the contract (``check_environment``) for each robot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from appraisal_flow.core.environment import Environment, open_environment, robot_ports
from appraisal_flow.core.errors import UserError
from appraisal_flow.core.files import data_dir
from appraisal_flow.sim.backend import PyBulletEnvironment
from appraisal_flow.testing import check_environment
from tests.sim.conftest import Wanderer

ROBOTS = data_dir("sims") / "robots"
ODD = data_dir("sims").parent / "tests" / "sim" / "robots" / "odd.yaml"


def test_a_robot_file_names_its_backend_and_the_backend_its_ports():
    ports = robot_ports(ROBOTS / "khepera.yaml")
    env = open_environment(ROBOTS / "khepera.yaml", "city", dt=0.032)
    try:
        assert isinstance(env, PyBulletEnvironment) and isinstance(env, Environment)
        assert ports.backend == "pybullet" and env.world.name == "city" and env.dt == 0.032
        assert env.observations() == dict(ports.observations)
        assert env.actions() == dict(ports.actions)
        assert set(ports.observations) == {
            "ir", "camera_row", "motion", "travel", "commanded", "encoders", "danger",
        }  # fmt: skip
    finally:
        env.close()


@pytest.mark.parametrize(
    "backend, message",
    [
        ("webots", "no backend 'webots' \\(known: .*pybullet"),
        ("tests.no_such_module:Robot", "cannot import 'tests.no_such_module'"),
        ("tests.point_robot:Nothing", "tests.point_robot has no 'Nothing'"),
    ],
)
def test_a_backend_that_does_not_load_is_an_error_at_the_robot_files_line(
    tmp_path, backend, message
):
    robot = tmp_path / "robot.yaml"
    text = (ROBOTS / "khepera.yaml").read_text()
    robot.write_text(text.replace("backend: pybullet", f"backend: {backend!r}"))
    line = (
        text.splitlines().index(
            next(row for row in text.splitlines() if row.startswith("backend:"))
        )
        + 1
    )
    with pytest.raises(UserError, match=message) as caught:
        robot_ports(robot)
    assert str(caught.value).startswith(f"{robot}:{line}:10:")


@pytest.mark.parametrize(
    "robot, world",
    [(ROBOTS / "khepera.yaml", "city"), (ROBOTS / "epuck.yaml", "arena"), (ODD, "town")],
)
def test_the_pybullet_backend_keeps_the_environment_contract(robot, world):
    check_environment(open_environment(robot, world, dt=0.032), seed=3, steps=40)


def test_one_step_through_the_contract_gives_records_of_the_declared_types():
    env = open_environment(ROBOTS / "khepera.yaml", "arena", dt=0.032)
    try:
        env.reset(4)
        Wanderer().drive(env, 400)
        records, types = env.take_records(), env.records()
        assert set(records) == set(types) and all(len(v) == 400 for v in records.values())
        x, y, theta = env.pose()
        assert (x, y) == (records["x"][-1], records["y"][-1])
        assert math.remainder(theta - records["theta"][-1], math.tau) == pytest.approx(0)
        for name, values in records.items():
            for value in values[::37].tolist():
                assert types[name].check_value(value) is None, (name, value)
        readings, truth = env.step({"left": 10, "right": 10})
        assert set(truth) == set(types) and set(readings) == set(env.observations())
        assert truth["x"] == env.take_records()["x"][-1]
        assert np.array_equal(readings["ir"], env.ir)
    finally:
        env.close()
