"""The first model on the real simulator: it runs, it escapes, its run directory is whole."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from appraisal_flow.cli import graph_path
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.run import RunSettings, run_graph
from appraisal_flow.sim.backend import PyBulletEnvironment
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.world import World, load_world

FREE_WITHIN_STEPS = 94  # 3 s of simulated time at 32 ms


def square(x: float, y: float, theta_deg: float) -> World:
    return World.model_validate(
        {
            "name": "square",
            "size": [1.0, 1.0],
            "elements": [],
            "starts": [{"x": x, "y": y, "theta_deg": theta_deg}],
        }
    )


# robot placed nose-in at each corner of the 1 m square, head-on and at angles to a wall
PLACEMENTS = {
    "corner NE": (0.44, 0.44, 45),
    "corner NW": (-0.44, 0.44, 135),
    "corner SW": (-0.44, -0.44, -135),
    "corner SE": (0.44, -0.44, -45),
    "corner NE off-axis": (0.44, 0.42, 30),
    "corner SW off-axis": (-0.42, -0.44, -120),
    "wall head-on": (0.45, 0.0, 0),
    "wall at 30 deg": (0.45, 0.0, 30),
    "wall at 60 deg": (0.0, 0.45, 150),
    "wall at 80 deg": (0.0, -0.45, -10),
}


@pytest.mark.parametrize("place", PLACEMENTS, ids=list(PLACEMENTS))
def test_reflex_frees_the_robot_from_every_corner_and_wall(place):
    x, y, theta = PLACEMENTS[place]
    spec = load_graph(graph_path("exp1"))
    env = PyBulletEnvironment(square(x, y, theta), load_robot(), dt=spec.dt)
    try:
        runner = Runner(validate(spec), env, record=["hits.hit"])
        runner.reset(0)
        runner.run(300)
        hit = runner.trace()["hits.hit"]
        truth = env.ground_truth()
    finally:
        env.close()
    assert hit.any(), f"{place}: the robot never touched the wall it was put against"
    longest = max(len(run) for run in "".join("1" if h else "0" for h in hit).split("0"))
    assert longest < FREE_WITHIN_STEPS, f"{place}: a hit lasted {longest} steps"
    moved = math.hypot(truth["x"][-1] - x, truth["y"][-1] - y)
    assert moved > 0.1, f"{place}: still within {moved:.3f} m of where it started"


def test_exp1_short_run_leaves_a_complete_run_directory(tmp_path):
    spec = load_graph(graph_path("exp1"))
    spec.metrics["window"] = 100
    result = run_graph(assemble(spec), RunSettings(steps=600, seed=2, out=tmp_path, progress=False))
    assert result.status == "completed"
    metrics = pd.read_csv(tmp_path / "metrics.csv")
    assert len(metrics) == 12  # 600 steps are too few for 10 windows of 100: windows of 50
    for column in (
        "hit_onsets",
        "hit_steps",
        "hits_left",
        "hits_front",
        "hits_right",
        "reflex_share",
        "learned_share",
        "default_share",
        "associations",
        "contacts",
        "stuck_steps",
        "distance_m",
    ):
        assert column in metrics and metrics[column].notna().all(), column
    shares = metrics[["reflex_share", "learned_share", "default_share"]].sum(axis=1)
    assert np.allclose(shares, 1.0)
    sides = metrics[["hits_left", "hits_front", "hits_right"]].sum(axis=1)
    assert (sides == metrics["hit_onsets"]).all()
    assert metrics["distance_m"].sum() > 0.5  # 600 steps at 80 mm/s is ~1.5 m of driving
    for plot in ("hits", "behaviour", "trajectory"):
        assert (tmp_path / "plots" / f"{plot}.png").is_file()
    state = np.load(tmp_path / "state.npz")
    assert state["matrix.weights"].shape == (15625, 25)
    assert state["matrix.weights"].dtype == np.uint16


def test_exp1_same_seed_gives_the_same_trajectory_bit_for_bit():
    def pose(seed):
        spec = load_graph(graph_path("exp1"))
        env = PyBulletEnvironment(load_world("arena"), load_robot(), dt=spec.dt)
        try:
            runner = Runner(validate(spec), env, record=[])
            runner.reset(seed)
            runner.run(300)
            truth = env.ground_truth()
            return np.stack([truth["x"], truth["y"], truth["theta"]])
        finally:
            env.close()

    assert np.array_equal(pose(5), pose(5))
    assert not np.array_equal(pose(5), pose(6))


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_exp1_learning_makes_hits_fall(seed, tmp_path):
    """Hits in the last 50k-step window are clearly below the first (about 2.5 min of CPU
    for the three seeds; opt in with ``-m slow``). In the arena: in exp1's city one IR ray
    per sensor leaves building corners unseen, and a robot pinned on one hits less too,
    without having learned anything."""
    spec = load_graph(graph_path("exp1"))
    spec.metrics["window"] = 50_000
    settings = RunSettings(steps=400_000, seed=seed, out=tmp_path, progress=False, report=False)
    result = run_graph(assemble(spec, world="arena"), settings)
    hits = result.metrics["hit_onsets"]
    assert hits.iloc[-1] < 0.75 * hits.iloc[0], hits.tolist()


def test_a_run_continues_from_the_learned_state_of_an_earlier_run(tmp_path):
    first, second = tmp_path / "first", tmp_path / "second"
    spec = load_graph(graph_path("exp1"))
    run_graph(assemble(spec), RunSettings(steps=3000, out=first, progress=False))
    learned = np.load(first / "state.npz")["matrix.weights"]
    assert learned.sum() > 0
    spec = load_graph(graph_path("exp1"))
    settings = RunSettings(steps=1, out=second, progress=False, initial_state=first / "state.npz")
    run_graph(assemble(spec), settings)
    assert (np.load(second / "state.npz")["matrix.weights"] >= learned).all()


def test_a_state_file_of_another_graph_is_a_user_error(tmp_path):
    from appraisal_flow.core.errors import UserError

    np.savez(tmp_path / "other.npz", **{"matrix.weights": np.zeros((3, 3), np.uint16)})
    spec = load_graph(graph_path("exp1"))
    settings = RunSettings(
        steps=1, out=tmp_path / "r", progress=False, initial_state=tmp_path / "other.npz"
    )
    with pytest.raises(UserError, match="shape"):
        run_graph(assemble(spec), settings)
