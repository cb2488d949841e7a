"""The Gymnasium environments: checked by Gymnasium, deterministic, vectorized as one, the
task as data, and bad input refused with Gymnasium's error types and a clear message."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the rl extra (gymnasium) is not installed")

from gymnasium.error import ClosedEnvironmentError, InvalidAction  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

from appraisal_flow.core.errors import UserError  # noqa: E402
from appraisal_flow.gym import IDS, BadInput  # noqa: E402

ACTIONS = np.random.default_rng(7).uniform(-1, 1, (100, 2)).astype(np.float32)


def make(env_id="appraisal_flow/Khepera-v0", **kwargs):
    return gym.make(env_id, **{"world": "arena", "max_episode_steps": 1000, **kwargs})


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_each_registered_environment_passes_gymnasiums_checker_without_a_warning(env_id):
    env = make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any warning of the checker fails the test
        check_env(env.unwrapped, skip_render_check=False)
    env.close()


def test_the_spaces_are_the_robots_ports_with_their_bounds():
    env = make(robot="epuck")
    space = env.observation_space
    assert set(space.spaces) == {
        "ir", "camera_row", "motion", "travel", "commanded", "encoders", "danger",
    }  # fmt: skip
    assert space["ir"].shape == (8,) and space["ir"].high.max() == 4095
    assert space["camera_row"].dtype == np.uint8 and space["camera_row"].high.max() == 255
    assert env.action_space.shape == (2,)  # left, right in -1..1: the motors' -20..20
    env.close()


def run(env, seed, actions):
    observation, _ = env.reset(seed=seed)
    rows = [observation]
    for action in actions:
        observation, reward, terminated, truncated, info = env.step(action)
        rows.append((observation, reward, info))
    return rows


def same(a, b):
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, tuple):
        return all(same(x, y) for x, y in zip(a, b))
    return np.array_equal(a, b)


@pytest.mark.parametrize("env_id", ["appraisal_flow/Khepera-v0", "appraisal_flow/Graph-v0"])
def test_two_resets_with_one_seed_give_the_same_first_100_steps(env_id):
    env = make(env_id, world="city")
    first, second = run(env, 5, ACTIONS), run(env, 5, ACTIONS)
    assert same(first[0], second[0]) and all(same(a, b) for a, b in zip(first, second))
    assert first[0]["camera_row"].dtype == np.uint8
    other = run(env, 6, ACTIONS[:1])
    assert other[1][2]["x"] != first[1][2]["x"]  # city starts each seed at its own random pose
    env.close()


@pytest.mark.parametrize("vector", ["SyncVectorEnv", "AsyncVectorEnv"])
def test_a_vector_of_environments_gives_what_each_alone_gives(vector):
    steps, seeds = 30, [3, 4]
    envs = getattr(gym.vector, vector)([lambda: make(world="city") for _ in seeds])
    observations, _ = envs.reset(seed=seeds)
    batched = [observations]
    for action in ACTIONS[:steps]:
        observations, rewards, *_ = envs.step(np.stack([action, -action]))
        batched.append((observations, rewards))
    envs.close()
    for k, seed in enumerate(seeds):
        sign = 1 if k == 0 else -1
        alone = run(make(world="city"), seed, sign * ACTIONS[:steps])
        assert same(alone[0], {key: v[k] for key, v in batched[0].items()})
        for (obs, reward, _), (vobs, vrewards) in zip(alone[1:], batched[1:]):
            assert same(obs, {key: v[k] for key, v in vobs.items()})
            assert reward == vrewards[k]


def test_info_is_the_steps_ground_truth_and_the_default_task_rewards_driving_forward():
    env = make()
    env.reset(seed=0)
    _, ahead, _, _, info = env.step(np.array([1.0, 1.0], np.float32))
    _, back, _, _, _ = env.step(np.array([-1.0, -1.0], np.float32))
    assert {"x", "y", "contact", "zone_entry", "cell"} <= set(info)
    assert ahead > 0 > back
    env.close()


def test_a_task_file_declares_the_reward_and_the_end(tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("reward: {env.motion.forward: 1}\nterminate: [supervisor.distance]\n")
    env = make(task=str(task))
    env.reset(seed=0)
    _, reward, terminated, _, info = env.step(np.array([1.0, 1.0], np.float32))
    assert reward == pytest.approx(info["distance"] * 1000, rel=0.05) and terminated
    env.close()


def test_render_shows_the_world_from_above_with_the_robot():
    env = make(render_mode="rgb_array")
    env.reset(seed=0)
    picture = env.render()
    env.step(np.array([1.0, 1.0], np.float32))
    assert picture.ndim == 3 and picture.shape[2] == 3 and picture.dtype == np.uint8
    assert (picture == (38, 38, 38)).all(axis=2).sum() > 10  # the robot's body
    env.close()


# -- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, says",
    [
        ({"world": "atlantis"}, "no world file or bundled world 'atlantis'"),
        ({"robot": "r2d2"}, "no robot file or bundled robot 'r2d2'"),
        ({"observe": ["sonar"]}, "observe: no port 'env.sonar'"),
        ({"observe": [1]}, "<make>: observe: a port is named by text, got 1 (known: env.camera"),
        ({"observe": [None]}, "observe: a port is named by text, got None (known: env.camera_row"),
        ({"observe": "ir"}, "observe: expected a list of port names, got 'ir' (known: env."),
        ({"observe": 5}, "observe: expected a list of port names, got 5 (known: env."),
        ({"task": {"reward": {"env.ir.\u00b2": 1}}}, "has no entry '\u00b2'"),  # int() refuses
        ({"task": {"reward": {"supervisor.happiness": 1}}}, "no column 'supervisor.happiness'"),
        ({"task": {"reward": {"env.motion": 1}}}, "name one entry (forward, lateral, rotation)"),
        ({"task": {"reward": {"env.ir.l15": "much"}}}, "expected a finite number"),
        ({"task": {"rewards": {}}}, "unknown key 'rewards'"),
        ({"render_mode": "ascii"}, "only 'rgb_array'"),
        ({"dt": 1e9}, "khepera.yaml:86:3: a control step of 1e+09 s takes"),
        *(
            ({"dt": dt}, f"<make>: dt: {dt!r} is not a positive finite number of seconds")
            for dt in (-0.032, True, 0, 0.0, float("inf"), float("nan"), "0.032", [0.032])
        ),
        ({"dt": 10**400}, "<make>: dt: 1000"),
    ],
)
def test_bad_arguments_to_make_are_a_gymnasium_error_naming_what_is_wrong(kwargs, says):
    with pytest.raises(BadInput) as caught:
        make(**kwargs)
    assert isinstance(caught.value, gym.error.Error) and isinstance(caught.value, UserError)
    assert says in str(caught.value)


def test_a_task_file_naming_a_missing_column_is_refused_at_its_line(tmp_path):
    task = tmp_path / "task.yaml"
    task.write_text("reward:\n  env.motion.forward: 1\n  supervisor.joy: 2\n")
    with pytest.raises(BadInput, match=rf"{task}:3:3: no column 'supervisor.joy' \(known: .*"):
        make(task=str(task))


@pytest.mark.parametrize(
    "action, says",
    [
        (np.zeros(3, np.float32), r"shape \(3,\), expected \(2,\)"),
        (np.zeros((1, 2), np.float32), "shape"),
        (np.array([1.5, 0], np.float32), r"outside \[-1, 1\]"),
        (np.array([np.nan, 0], np.float32), "outside"),
        ("ahead", "not numbers"),
        ([10**400, 0], r"action \[1000.*\.\.\. is outside \[-1, 1\]"),  # beyond float64
        (np.array([10**400, 0], dtype=object), "outside"),
        ([1e308, 0], "outside"),
        (["x", 10**5000], "not numbers"),  # too long to print: not printed
    ],
)
def test_an_action_of_the_wrong_shape_or_outside_the_space_is_an_invalid_action(action, says):
    env = make()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=says):
        env.step(action)
    env.close()


@pytest.mark.parametrize("env_id", sorted(IDS))
def test_step_reset_and_render_after_close_say_the_environment_is_closed(env_id):
    env = make(env_id, render_mode="rgb_array")
    env.reset(seed=0)
    env.close()
    env.close()  # twice is once
    calls = {
        "step": lambda: env.step(env.action_space.sample()),
        "reset": lambda: env.reset(seed=0),
        "render": env.render,
    }
    for name, call in calls.items():
        with pytest.raises(ClosedEnvironmentError, match=rf"{name}\(\) after close\(\)"):
            call()


def test_the_default_task_on_a_backend_without_zones_leaves_their_terms_out_saying_so():
    """The point robot offers the pose and contacts: the default task trains on it with
    the contact term alone and warns of the terms it cannot have (no error)."""
    from tests.point_robot import ROBOT as POINT

    with pytest.warns(UserWarning, match="leaves out .*supervisor.zone_entry"):
        env = make("appraisal_flow/Khepera-v0", robot=str(POINT))
    task = env.unwrapped.task
    assert [t.column for t in task.reward] == ["supervisor.contact"]
    assert "supervisor.danger" in task.left_out and "env.motion.forward" in task.left_out
    env.reset(seed=0)
    rewards = [env.step(np.array([1.0, 1.0], np.float32))[1] for _ in range(400)]
    assert set(rewards) <= {0.0, -1.0} and -1.0 in rewards  # driven into a wall: -1 a step
    env.close()
