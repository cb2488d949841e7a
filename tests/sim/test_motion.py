"""Kinematics, contacts and determinism of the Khepera backend."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from appraisal_flow.core.errors import UserError
from appraisal_flow.core.files import data_dir
from appraisal_flow.sim.backend import PyBulletEnvironment
from appraisal_flow.sim.robot import load_robot
from tests.sim.conftest import drive, khepera_in, make_world

ROBOT_FILE = data_dir("sims") / "robots" / "khepera.yaml"


def test_straight_drive_covers_the_commanded_distance(env_for, robot):
    env = env_for(make_world(x=-0.3))
    drive(env, 10, 10, 100)
    expected = 10 * robot.speed_per_unit * 100 * env.dt
    assert env.pose()[0] + 0.3 == pytest.approx(expected, rel=0.05)
    assert abs(env.pose()[1]) < 1e-6 and abs(env.pose()[2]) < 1e-6
    assert env.ground_truth()["distance"].sum() == pytest.approx(expected, rel=0.05)


def test_turning_in_place_matches_the_wheel_base(env_for, robot):
    env = env_for(make_world())
    turned = 0.0
    for _ in range(30):
        env.sense()
        env.set_motors(10, -10)
        env.act()
        turned += env.motion[2]
    expected = -2 * 10 * robot.speed_per_unit / robot.wheel_base * 30 * env.dt
    assert turned == pytest.approx(expected, rel=0.02)
    assert math.hypot(env.pose()[0], env.pose()[1]) < 1e-4


@pytest.mark.parametrize("theta_deg", [0, 30, 60])
@pytest.mark.parametrize(
    "element",
    [
        {"kind": "wall", "center": [0.2, 0.0], "size": [0.01, 1.0], "color": "#808080"},
        {"kind": "plate", "center": [0.2, 0.0], "size": [0.01, 1.0], "color": "#ffffff"},
    ],
)
def test_full_speed_never_passes_through(env_for, robot, element, theta_deg):
    env = env_for(make_world(element, theta_deg=theta_deg))
    drive(env, 20, 20, 150)
    truth = env.ground_truth()
    touching = 0.195 - robot.radius
    assert truth["x"].max() < touching + 0.002  # at most a transient dent at impact
    assert truth["x"][-1] < touching + 0.0002  # pushed back out while pushing on
    assert np.isfinite(truth["x"]).all() and truth["contact"][-1]


def test_full_speed_into_a_corner_holds(env_for, robot):
    corner = [
        {"kind": "wall", "center": [0.2, 0.0], "size": [0.02, 0.4], "color": "#808080"},
        {"kind": "wall", "center": [0.1, 0.2], "size": [0.2, 0.02], "color": "#808080"},
    ]
    env = env_for(make_world(*corner, theta_deg=45))
    drive(env, 20, 20, 200)
    x, y, _ = env.pose()
    assert x < 0.19 - robot.radius + 1e-3 and y < 0.19 - robot.radius + 1e-3


def test_city_wander_stays_inside_and_finite():
    from appraisal_flow.sim.backend import PyBulletEnvironment
    from appraisal_flow.sim.world import load_world

    city = load_world("city").model_copy(update={"start": 0})  # the start facing plate north
    env = PyBulletEnvironment(city, dt=0.032)
    env.reset(np.random.default_rng(5))
    turn = 1
    for step in range(6000):
        env.sense()
        blocked = env.ir[:6].max() > 200 or (env.left > 0 and env.motion[0] < 0.5)
        if blocked or env.danger:
            env.set_motors(-8 * turn, 8 * turn)
        else:
            turn = 1 if step % 400 < 200 else -1
            env.set_motors(20, 20)
        env.act()
    truth = env.ground_truth()
    env.close()
    assert np.isfinite(truth["x"]).all()
    assert np.abs(truth["x"]).max() < 0.75 and np.abs(truth["y"]).max() < 0.75
    assert truth["contact_onset"].sum() > 0  # it found a plate or a building


def _run(env, seed: int, steps: int = 300) -> tuple[dict, np.ndarray]:
    env.reset(np.random.default_rng(seed))
    readings = []
    for _ in range(steps):
        env.sense()
        readings.append(env.ir.copy())
        env.set_motors(*((-10, 10) if env.ir[:4].max() > 100 else (20, 18)))
        env.act()
    return env.ground_truth(), np.array(readings)


def test_same_seed_same_trajectory_other_seed_other_noise():
    one, two = khepera_in("arena"), khepera_in("arena")
    truth_a, ir_a = _run(one, 7)
    truth_b, ir_b = _run(two, 7)
    truth_c, ir_c = _run(one, 7)  # the same environment, reset
    for name in truth_a:
        assert np.array_equal(truth_a[name], truth_b[name]), name
        assert np.array_equal(truth_a[name], truth_c[name]), name
    assert np.array_equal(ir_a, ir_b) and np.array_equal(ir_a, ir_c)
    _, ir_d = _run(two, 8)
    seen = ir_a > 0
    assert seen.any() and not np.array_equal(ir_a, ir_d)
    one.close()
    two.close()


def test_out_of_range_commands_are_clamped_counted_and_warned_once(env_for, robot):
    env = env_for(make_world())
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env.set_motors(30, -25)
        env.set_motors(25, 0)
    assert (env.left, env.right) == (20, 0)
    assert env.clamped_commands == 3
    assert len(caught) == 1


def test_random_start_is_free_and_drawn_from_the_rng(robot):
    from appraisal_flow.sim import PyBulletEnvironment, load_world

    world = load_world("city").model_copy(update={"start": "random"})
    env = PyBulletEnvironment(world, robot)
    poses = []
    for seed in (1, 1, 2):
        env.reset(np.random.default_rng(seed))
        poses.append(env.pose())
        assert world.free(env.pose()[0], env.pose()[1], robot.radius)
    env.close()
    assert poses[0] == poses[1] != poses[2]


def test_supervisor_marks_turning_in_place_as_spinning_and_driving_as_not(env_for, robot):
    env = env_for(make_world())
    drive(env, 10, -10, 20)
    drive(env, 10, 10, 20)
    spinning = env.ground_truth()["spinning"]
    assert spinning[1:20].all()
    assert not spinning[21:].any()


def test_the_encoders_count_the_commanded_travel_when_free_and_less_against_a_wall(env_for):
    env = env_for(make_world(x=-0.3))
    drive(env, 10, 10, 20)
    free = env.encoders()
    commanded = env.commanded()
    assert free == pytest.approx(commanded, rel=0.1) and free.tolist() != commanded.tolist()
    wall = {"kind": "wall", "center": [0.2, 0.0], "size": [0.01, 1.0], "color": "#808080"}
    env = env_for(make_world(wall, x=0.15))
    drive(env, 10, 10, 60)  # pushing on the wall
    assert np.abs(env.encoders()).max() < 0.2 * env.commanded().min()


def test_the_encoders_noise_follows_the_seed_and_leaves_the_ir_noise_as_it_was(robot):
    def counts_and_ir(seed, spec):
        env = PyBulletEnvironment(make_world(x=-0.3), spec)
        env.reset(seed)
        counts, ir = [], []
        for _ in range(10):
            env.step({"left": 10, "right": 9})
            counts.append(env.encoders().tolist())
            ir.append(env.ir.tolist())
        env.close()
        return counts, ir

    counts, ir = counts_and_ir(3, robot)
    assert counts == counts_and_ir(3, robot)[0] and counts != counts_and_ir(4, robot)[0]
    assert ir == counts_and_ir(3, robot.model_copy(update={"encoders": None}))[1]


def test_an_encoder_noise_out_of_range_is_an_error_at_its_line(tmp_path):
    source = ROBOT_FILE.read_text()
    bad = tmp_path / "robot.yaml"
    bad.write_text(source.replace("relative_sd: 0.02", "relative_sd: 3"))
    line = source.splitlines().index("  relative_sd: 0.02") + 1
    with pytest.raises(UserError, match=f"{bad}:{line}:.*encoders.relative_sd"):
        load_robot(bad)
