"""Checkpoints of the Khepera backend: state() and load_state() continue a run bit for bit."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pytest

from appraisal_flow.sim import load_robot, load_world
from appraisal_flow.sim.backend import PyBulletEnvironment
from tests.sim.conftest import Wanderer

ROOT = Path(__file__).resolve().parents[2]


def same(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> list[str]:
    """The keys whose arrays differ in dtype, shape or any bit."""
    assert set(a) == set(b)
    return [k for k in a if a[k].dtype != b[k].dtype or a[k].tobytes() != b[k].tobytes()]


def run_on(env: PyBulletEnvironment, wanderer: Wanderer, steps: int) -> dict[str, np.ndarray]:
    """Drive, then everything the steps gave: the records, the IR of every step, the pose,
    the last encoder counts and the encoders' next noise (their generator went on too)."""
    readings = wanderer.drive(env, steps)
    return env.take_records() | {
        "ir": readings,
        "pose": np.array(env.pose()),
        "encoders": env.encoders(),
        "encoder_noise": env.encoder_rng.standard_normal(4),
    }


def fresh(world: str, seed: int = 99) -> tuple[PyBulletEnvironment, np.random.Generator]:
    env = PyBulletEnvironment(load_world(world), load_robot())
    rng = np.random.default_rng(seed)
    env.reset(rng)
    return env, rng


@pytest.mark.parametrize("world, seed", [("arena", 3), ("city", 5)])
def test_a_restored_environment_continues_bit_for_bit(world, seed):
    first, rng = fresh(world, seed)
    wanderer = Wanderer()
    wanderer.drive(first, 700)
    first.take_records()  # records are not part of the state: the caller takes them first
    state, at_save = first.state(), copy.copy(wanderer)
    expected = run_on(first, wanderer, 1500)
    assert expected["contact_onset"].sum() >= 8 and expected["contact"].sum() > 200  # rich

    second, _ = fresh(world)  # another seed: the state carries the generator
    second.load_state(state)
    got = run_on(second, at_save, 1500)
    assert not same(expected, got)
    for env in (first, second):
        env.close()


def test_the_state_holds_what_changes_and_a_fresh_environment_takes_all_of_it(env_for):
    env, other = env_for(load_world("city"), seed=2), env_for(load_world("city"))
    Wanderer().drive(env, 200)
    with pytest.warns(UserWarning, match="clamped"):
        env.set_motors(30, 0)  # a clamped command: counted, warned once
    env.act()
    state = env.state()
    assert state["bullet"].dtype == np.uint8 and state["bullet"].size > 1000
    assert {"pose", "motors", "motion", "ir", "steps", "clamped_commands", "counts"} <= set(state)
    assert {"supervisor.zone", "supervisor.contact", "supervisor.theta"} <= set(state)
    assert int(state["steps"]) == 201 and tuple(state["pose"]) == env.pose()
    assert int(state["clamped_commands"]) == 1 and bool(state["warned"])
    # every value of its own (the pose must stay: it has to match the blob)
    odd = {
        "motors": np.array([-7, 13]),
        "motion": np.array([1.5, -0.25, 0.125]),
        "ir": np.arange(8.0),
        "steps": np.array(12345),
        "clamped_commands": np.array(3),
        "warned": np.array(False),
        "supervisor.zone": np.array(2),
        "supervisor.contact": np.array(not state["supervisor.contact"]),
        "supervisor.theta": np.array(0.5),
    }
    other.load_state(state | odd)
    # all of it taken; the blob holds memory addresses, so a new one is only as long
    # (that the physics continues bit for bit is the test above)
    assert set(same(state | odd, other.state())) == {"bullet", "bullet_sha256"}
    assert other.state()["bullet"].size == state["bullet"].size
    assert (other.left, other.right, other.steps, other.supervisor.zone) == (-7, 13, 12345, 2)


RESUME = """
import json, sys
import numpy as np
from appraisal_flow.sim import load_robot, load_world
from appraisal_flow.sim.backend import PyBulletEnvironment
from tests.sim.conftest import Wanderer

folder = sys.argv[1]
saved = json.load(open(f"{folder}/saved.json"))
env = PyBulletEnvironment(load_world(saved["world"]), load_robot())
rng = np.random.default_rng(12345)
env.reset(rng)
rng.bit_generator.state = saved["rng"]
with np.load(f"{folder}/state.npz") as data:
    env.load_state({key: data[key] for key in data.files})
wanderer = Wanderer(**saved["wanderer"])
readings = wanderer.drive(env, saved["steps"])
np.savez(
    f"{folder}/resumed.npz", ir=readings, pose=np.array(env.pose()), encoders=env.encoders(),
    encoder_noise=env.encoder_rng.standard_normal(4), **env.take_records(),
)
"""


@pytest.mark.parametrize("world, seed", [("arena", 1), ("city", 5)])
def test_a_state_saved_to_disk_resumes_bit_for_bit_in_a_fresh_process(tmp_path, world, seed):
    env, rng = fresh(world, seed)
    wanderer = Wanderer()
    wanderer.drive(env, 500)
    env.take_records()
    np.savez(tmp_path / "state.npz", **env.state())
    saved = {"world": world, "rng": rng.bit_generator.state, "steps": 2500}
    (tmp_path / "saved.json").write_text(json.dumps(saved | {"wanderer": asdict(wanderer)}))
    expected = run_on(env, wanderer, 2500)
    kinds = set(expected["contact_kind"][expected["contact_onset"]])
    env.close()
    assert expected["contact_onset"].sum() >= 15 and expected["contact"].sum() > 400
    assert len(kinds) >= 3  # walls and cylinders in the arena, walls, plates, buildings in the city

    result = subprocess.run(
        [sys.executable, "-c", RESUME, str(tmp_path)], cwd=ROOT, capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    with np.load(tmp_path / "resumed.npz") as data:
        got = {key: data[key] for key in data.files}
    assert not same(expected, got)


def corrupt(state: dict[str, np.ndarray], how: str) -> dict[str, np.ndarray]:
    state = dict(state)
    blob = state["bullet"].copy()
    if how == "missing":
        del state["supervisor.theta"]
    elif how == "unknown":
        state["velocity"] = np.zeros(3)
    elif how == "shape":
        state["pose"] = np.zeros(2)
    elif how == "not bytes":
        state["bullet"] = blob.astype(np.float64)
    elif how == "bit flip":
        blob[len(blob) // 2] ^= 0xFF
        state["bullet"] = blob
    elif how == "garbage, own checksum":
        state["bullet"] = np.random.default_rng(0).integers(0, 256, blob.size, dtype=np.uint8)
        state["bullet_sha256"] = _sha(state["bullet"])
    elif how == "truncated, own checksum":
        state["bullet"] = blob[: blob.size // 2].copy()
        state["bullet_sha256"] = _sha(state["bullet"])
    elif how == "zone":
        state["supervisor.zone"] = np.array(7)
    elif how == "motors":
        state["motors"] = np.array([25, 0])
    elif how == "kind":
        state["warned"] = np.array(0.5)
    return state


def _sha(blob: np.ndarray) -> np.ndarray:
    import hashlib

    return np.frombuffer(hashlib.sha256(blob.tobytes()).digest(), np.uint8).copy()


@pytest.mark.parametrize(
    "how, message",
    [
        ("missing", "missing supervisor.theta"),
        ("unknown", "unknown velocity"),
        ("shape", "'pose': shape (2,), expected (3,)"),
        ("not bytes", "'bullet': float64["),
        ("bit flip", "'bullet' is corrupt: its sha256 does not match"),
        ("garbage, own checksum", "PyBullet cannot restore it"),
        ("truncated, own checksum", "PyBullet cannot restore it"),
        ("zone", "'supervisor.zone': value 7 above the declared high bound 2"),
        ("motors", "'motors': value 25 above the declared high bound 20"),
        ("kind", "'warned': float64 values cannot be stored as bool"),
    ],
)
def test_a_state_that_does_not_fit_is_refused_and_changes_nothing(env_for, how, message):
    donor, env, twin = (env_for(load_world("city"), seed=4) for _ in range(3))
    Wanderer().drive(donor, 300)
    bad = corrupt(donor.state(), how)
    for other in (env, twin):
        Wanderer().drive(other, 100)
    before = env.state()
    with pytest.raises(ValueError) as caught:
        env.load_state(bad)
    assert message in str(caught.value)
    assert not same(before, env.state())
    env.take_records(), twin.take_records()
    assert not same(run_on(env, Wanderer(step=100), 300), run_on(twin, Wanderer(step=100), 300))


def test_a_blob_from_another_moment_or_world_is_refused(env_for):
    env = env_for(load_world("arena"), seed=1)
    Wanderer().drive(env, 50)
    early = env.state()
    Wanderer(step=50).drive(env, 50)
    late = env.state()
    mixed = dict(late, bullet=early["bullet"], bullet_sha256=early["bullet_sha256"])
    with pytest.raises(ValueError, match="belongs to another state"):
        env.load_state(mixed)
    city = env_for(load_world("city"))
    with pytest.raises(ValueError, match="does not fit this world"):
        env.load_state(city.state())
    assert not same(late, env.state())


def test_identity_hashes_the_world_and_robot_files(env_for, robot):
    arena, again, city = (env_for(load_world(name)) for name in ("arena", "arena", "city"))
    assert arena.identity() == again.identity()
    assert arena.identity()["world"] != city.identity()["world"]
    assert arena.identity()["robot"] == city.identity()["robot"]
    heavier = robot.model_copy(update={"body": robot.body.model_copy(update={"mass_kg": 0.09})})
    other = PyBulletEnvironment(load_world("arena"), heavier)
    try:
        assert other.identity()["robot"] != arena.identity()["robot"]
        assert other.identity()["world"] == arena.identity()["world"]
    finally:
        other.close()
    assert all(isinstance(h, str) and int(h, 16) >= 0 for h in arena.identity().values())


@pytest.mark.parametrize("graph, world", [("exp1", "arena"), ("braitenberg", "city")])
def test_a_runner_checkpoint_with_the_environment_resumes_a_graph_bit_for_bit(graph, world):
    from appraisal_flow.cli import graph_path
    from appraisal_flow.core.runner import Runner
    from appraisal_flow.core.spec import load_graph
    from appraisal_flow.core.validate import validate

    spec = load_graph(graph_path(graph))
    validated = validate(spec)
    record = ["env.ir"]

    def runner_on() -> Runner:
        env = PyBulletEnvironment(load_world(world), load_robot(), dt=spec.dt)
        runner = Runner(validated, env, record=record)
        runner.reset(7)
        return runner

    first = runner_on()
    first.run(1000)
    first.take_trace(), first.env.take_records()
    arrays, meta = first.checkpoint()
    first.run(2000)
    expected = first.take_trace() | first.env.take_records()
    second = runner_on()
    second.restore(arrays, meta)
    second.run(2000)
    got = second.take_trace() | second.env.take_records()
    for runner in (first, second):
        runner.env.close()
    assert not same(expected, got)
