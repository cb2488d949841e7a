"""The second model on the real simulator: it runs, it uses its goals, its run directory is
whole, and placed facing a river it learns a scheme of the river's colour after entering."""

from __future__ import annotations

import colorsys
import json

import numpy as np
import pandas as pd
import pytest

from appraisal_flow.blocks.colour import default_classes
from appraisal_flow.cli import graph_path
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.run import RunSettings, run_graph
from appraisal_flow.sim.backend import PyBulletEnvironment
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.world import World

RIVER = "#1f4fd1"


def colour_class(hex_colour: str) -> str:
    rgb = [int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)]
    h, s, v = colorsys.rgb_to_hsv(*rgb)
    return next(c.name for c in default_classes() if c.contains(h * 360, s, v))


def test_exp2_no_schemes_leaves_a_whole_run_directory(tmp_path):
    out = tmp_path / "run"
    spec = load_graph(graph_path("exp2-no-schemes"))
    result = run_graph(assemble(spec), RunSettings(steps=600, out=out, progress=False))
    assert result.status == "completed"
    for name in ("run.json", "graph.yaml", "metrics.csv", "trace.parquet", "checkpoint.npz"):
        assert (out / name).is_file(), name
    trace = pd.read_parquet(out / "trace.parquet")
    assert {"state.state.pleasantness", "body.pattern.front", "focus.goal"} <= set(trace)
    metrics = pd.read_csv(out / "metrics.csv")
    shares = [c for c in metrics if c.endswith("_share")]
    # one goal at a time, in each of the windows a 600-step run is counted in (12 of 50)
    assert metrics[shares].sum(axis=1).round(6).tolist() == [1.0] * 12
    assert trace["focus.goal"].nunique() >= 2  # goals are used
    assert trace["supervisor.cell"].nunique() > 20  # it moves


def facing_a_river(width: float = 0.1) -> World:
    """A river across the whole floor 0.25 m ahead: the robot cannot help entering it."""
    return World.model_validate(
        {
            "name": "river ahead",
            "size": [1.0, 1.0],
            "floor_color": "#808080",
            "elements": [
                {
                    "kind": "river",
                    "center": [0.25 + width / 2, 0.0],
                    "size": [width, 1.0],
                    "color": RIVER,
                }
            ],
            "starts": [{"x": 0.0, "y": 0.0, "theta_deg": 0}],
        }
    )


def learn_facing_a_river(
    name: str, width: float = 0.1
) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list]:
    """600 steps of graph ``name`` facing a river: (zone entries, scheme creations, the
    sensory patterns held, tentative first, and the colour classes they are over)."""
    spec = load_graph(graph_path(name))
    graph = validate(spec)
    env = PyBulletEnvironment(facing_a_river(width), load_robot(), dt=spec.dt)
    try:
        runner = Runner(graph, env, record=["schemes.created", "schemes.kept"])
        runner.reset(0)
        runner.run(600)
        trace, truth = runner.trace(), env.ground_truth()
        learner = runner.blocks["schemes"]
    finally:
        env.close()
    patterns = [learner.tentative_pattern, *learner.store["pattern"]]
    fields = list(graph.blocks["schemes"].inputs["features"].fields)
    return (
        np.flatnonzero(truth["zone_entry"]),
        np.flatnonzero(trace["schemes.created"]),
        patterns,
        fields,
    )


def test_facing_a_river_the_robot_learns_a_scheme_of_its_colour_after_entering():
    entries, created, patterns, fields = learn_facing_a_river("exp2")
    assert len(entries) and len(created), (entries, created)
    assert entries[0] <= created[0] <= entries[0] + 150  # displeasure after the first entry
    river, floor = fields.index(colour_class(RIVER)), fields.index(colour_class("#808080"))
    assert any(int(np.argmax(p)) == river for p in patterns)  # the river's colour
    assert all(p[floor] == 0 for p in patterns)  # and not the floor's, which did not change


def test_crossing_a_narrow_river_raw_schemes_learn_the_floor_colour():
    # 3 cm of river: at the displeasure the camera already looks past it, at the floor
    entries, created, patterns, fields = learn_facing_a_river("exp2-raw-schemes", width=0.03)
    assert len(entries) and len(created), (entries, created)
    floor = fields.index(colour_class("#808080"))
    # the row as seen, mostly floor: the first trap's start
    assert int(np.argmax(patterns[0])) == floor and patterns[0][floor] > 0.75


@pytest.mark.parametrize(
    "name",
    [
        "exp2", "exp2-tuned", "exp2-teaches", "exp2-kept-on-normal", "exp2-body-while-waiting",
        "exp2-no-hold", "exp2-no-ground", "exp2-second-to-focus", "exp2-control-schemes",
        "exp2-no-fading", "exp2-raw-schemes",
    ],
)  # fmt: skip
def test_each_scheme_variant_runs_on_the_city(tmp_path, name):
    out = tmp_path / name
    spec = load_graph(graph_path(name))
    result = run_graph(assemble(spec), RunSettings(steps=300, out=out, progress=False))
    assert result.status == "completed"
    left = json.loads((out / "schemes.json").read_text())
    assert left["block"] == "schemes" and left["left"]["store"]["kind"] == "colour_patterns"
    assert isinstance(left["left"]["store"]["data"], list)
    assert (out / "plots" / "schemes_kept.png").stat().st_size > 0  # the store, drawn


def test_scheme_truth_sets_each_kept_scheme_against_the_floor_and_its_place(tmp_path):
    import math

    from appraisal_flow.reports.schemes import scheme_truth
    from appraisal_flow.rundir import Trace, write_json
    from appraisal_flow.sim.maps import world_map
    from appraisal_flow.sim.world import load_world

    city = load_world("city")
    floor = "#" + "".join(f"{round(255 * c):02x}" for c in city.floor_color)
    run = tmp_path / "run"
    run.mkdir()
    write_json(run / "map.json", world_map(city))
    # the robot on the street, facing plate north from 5 cm, inside the river
    x, y, theta = np.array([(0.15, -0.05, math.pi), (0.09, 0.25, 0.0), (-0.35, 0.05, 0.0)]).T
    Trace(run).append({"supervisor.x": x, "supervisor.y": y, "supervisor.theta": theta}, 0)
    Trace(run).finish()
    classes = [c.model_dump(mode="json") for c in default_classes()]
    colour = {"kind": "colour_classes", "data": classes}
    write_json(run / "colour.json", {"block": "colour", "params": {}, "left": {"classes": colour}})
    scheme = {"body": {"front": 1.0}, "goal": "turn_left", "matches": 0}
    grey, river = colour_class(floor), colour_class(RIVER)
    records = [
        {**scheme, "pattern": {grey: 0.8}, "created": 0},
        {**scheme, "pattern": {river: 0.3, grey: 0.2}, "created": 1},
        {**scheme, "pattern": {river: 0.3}, "created": 2},
    ]
    store = {"kind": "colour_patterns", "data": records}
    left = {"block": "schemes", "params": {"match": 0.6}, "left": {"store": store}}
    write_json(run / "schemes.json", left)
    truth = scheme_truth(run)
    assert [t["kind"] for t in truth] == ["street", "plate", "river"]
    assert [t["on_floor"] for t in truth] == [True, False, False]  # 0.2 of 0.5 is under 0.6
    assert truth[1]["floor_cover"] == pytest.approx(0.4)
    assert truth[1]["created_place"]["ahead"] == "plate north"


def test_bad_tables_are_reported_at_their_entries(tmp_path):
    from tests.support import ROOT, cli

    path = tmp_path / "bad.yaml"
    path.write_text(
        f"extends: {ROOT / 'graphs' / 'exp2_appraisal.yaml'}\n"
        "blocks:\n"
        "  focus:\n"
        "    params:\n"
        "      goals:\n"
        "        - {name: forward, expected: [0, 0, 0], speed: [10, 10]}\n"
        "  processes:\n"
        "    params:\n"
        "      processes:\n"
        "        - {name: ir_front, source: ir, sensors: [l15], side: above}\n"
        "        - {name: danger, source: danger, tendency: 3}\n"
    )
    result = cli("validate", path)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert any(line.startswith(f"{path}:6:") and "expected" in line for line in lines), lines
    assert any(line.startswith(f"{path}:10:") and "side" in line for line in lines), lines
    assert any(line.startswith(f"{path}:11:") and "tendency" in line for line in lines), lines


# exp2 is the paper's system: each of the paper's sentences below is one connection of the
# graph (or its absence), and exp2-tuned keeps the readings the project had before
PAPERS_WIRING = {
    # "learn to avoid obstacles from their position": an illusion is placed where its
    # colours are seen
    "schemes.position": "colour.position",
    # "do second appraisal sequence ... change goal focus, change state"
    "focus.conceptual": "conceptual.coping",
    "state.second_coping": "conceptual.coping",
    # "The state systems can influence directly upon these two processes (goal focus and
    # goal decision box)"
    "focus.body": "body.pattern",
    "focus.state": "state.state",
    "decision.body": "body.pattern",
    "decision.state": "state.state",
}


def fed_by(name: str) -> dict[str, str]:
    """What feeds each input of graph ``name``, as the files write the ends."""
    graph = validate(load_graph(graph_path(name)))
    return {c.written_ends[1]: c.written_ends[0] for c in graph.feeds.values()}


@pytest.mark.parametrize("target, source", PAPERS_WIRING.items())
def test_exp2_wires_what_the_paper_states(target, source):
    assert fed_by("exp2").get(target) == source


def test_in_exp2_any_strong_displeasure_starts_a_scheme():
    # "learning occurs each time the mean state contains a strong displeasure value": no
    # process is singled out as teaching (schemes.teaches unfed: none marked, all teach)
    feeds = fed_by("exp2")
    assert feeds["schemes.displeasure"] == "state.strong_displeasure"
    assert "schemes.teaches" not in feeds
    graph = validate(load_graph(graph_path("exp2")))
    assert graph.blocks["decision"].params.urgency > 0  # the state urges the goal on


def test_exp2_tuned_keeps_the_readings_exp2_had_before():
    feeds = fed_by("exp2-tuned")
    assert feeds["schemes.teaches"] == "processes.teaches"
    assert feeds["state.second_coping"] == "silent_second.out"
    graph = validate(load_graph(graph_path("exp2-tuned")))
    assert graph.blocks["decision"].params.urgency == 0
    schemes = graph.blocks["schemes"].params
    assert schemes.front == 1  # every illusion as it was learned
    assert (schemes.kept_when, schemes.body_of, schemes.hold) == ("normal", "waiting", 15)
