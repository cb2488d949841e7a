"""Every way into a run goes through one assembly (``core.assembly.assemble``): a custom
block module beside a graph loads in each of them, and a robot, world or graph file that
is not there is said first and alone, exit 2, where it was named, before any graph is
checked against it."""

from __future__ import annotations

import ast
import json
import shutil
from pathlib import Path

import pytest

from appraisal_flow.cli import main
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.errors import UserError
from tests.support import ROOT, cli

BROKEN = ROOT / "tests" / "graphs" / "invalid" / "many_errors.yaml"  # three problems of its own

EXAMPLE = ROOT / "tests" / "custom_blocks_example" / "my_blocks.py"  # the page's Leaky
GRAPH = """name: beside
dt: 0.032
world: arena
blocks:
  driver: {type: commands, params: {low: -20, high: 20}}
  leaky: {type: "blocks_beside:Leaky", params: {leak: 0.5}}
connections:
  - env.ir -> leaky.in
  - driver.left -> env.left
  - driver.right -> env.right
"""


@pytest.fixture
def beside(tmp_path) -> Path:
    """A graph whose block module sits beside it, in a folder nobody put on the path."""
    folder = tmp_path / "project"
    folder.mkdir()
    shutil.copy(EXAMPLE, folder / "blocks_beside.py")  # a name no test has imported
    graph = folder / "beside.yaml"
    graph.write_text(GRAPH, encoding="utf-8")
    return graph


def succeeds(*args) -> None:
    """``appraisal-flow ARGS`` in a fresh process from the checkout's top: exit 0."""
    done = cli(*args)
    assert done.returncode == 0, done.stderr
    assert "cannot import" not in done.stderr


def test_a_block_module_beside_the_graph_loads_in_validate_run_resume_and_sweep(beside, tmp_path):
    """A resumed run loaded its graph again without the graph's folder on the import
    path: 'cannot import module' in a run that had started."""
    succeeds("validate", beside)
    run = tmp_path / "run"
    succeeds(
        "run", beside, "--steps", "20", "--checkpoint-every", "10", "--out", run, "--no-report"
    )
    succeeds("run", "--resume", run, "--steps", "40", "--no-report", "--quiet")
    assert json.loads((run / "run.json").read_text())["steps_done"] == 40
    sweep = tmp_path / "sweep"
    succeeds("sweep", beside, "--steps", "20", "--workers", "1", "--out", sweep, "--quiet")


def test_a_block_module_beside_the_graph_loads_in_graph_v0(beside):
    gym = pytest.importorskip("gymnasium")
    import appraisal_flow.gym  # noqa: F401  (registers the ids)

    env = gym.make("appraisal_flow/Graph-v0", graph=str(beside), observe=["ir", "leaky.out"])
    try:
        env.reset(seed=0)
        observation, *_ = env.step(env.action_space.high)
        assert observation["leaky_out"].shape == (8,)  # the IR readings, integrated
        assert type(env.unwrapped.runner.blocks["leaky"]).__module__ == "blocks_beside"
    finally:
        env.close()


# -- a file that is not there: said first and alone ------------------------------------------


def errors_of(capsys, *args) -> list[str]:
    """The lines ``appraisal-flow ARGS`` writes to stderr; it must exit 2."""
    assert main([*map(str, args)]) == 2
    return capsys.readouterr().err.splitlines()


def graph_naming(tmp_path, line: str) -> Path:
    """The broken graph with one more line (``world: nowhere.yaml``) and a wire to env, so
    its robot and world matter."""
    graph = tmp_path / "named.yaml"
    text = BROKEN.read_text(encoding="utf-8").replace("name: many", f"name: many\n{line}")
    graph.write_text(text + "  - g.out -> env.left\n", encoding="utf-8")
    return graph


MISSING = "<command line>: file not found: nowhere.yaml"


@pytest.mark.parametrize("option", ["--robot", "--world"])
@pytest.mark.parametrize("command", ["validate", "run", "sweep"])
def test_a_missing_robot_or_world_is_said_alone_by_every_command(command, option, capsys):
    assert errors_of(capsys, command, BROKEN, option, "nowhere.yaml") == [MISSING]


@pytest.mark.parametrize("option", ["--robot", "--world", "--graph"])
def test_a_missing_robot_world_or_model_is_said_alone_by_drive(option, capsys):
    given = [option, "nowhere.yaml"] + (["--graph", BROKEN] if option != "--graph" else [])
    lines = errors_of(capsys, "drive", *given)
    assert lines == [MISSING]


@pytest.mark.parametrize("command", ["validate", "run", "sweep", "render"])
def test_a_missing_graph_is_said_alone(command, capsys):
    assert errors_of(capsys, command, "nowhere.yaml") == [MISSING]


@pytest.mark.parametrize("key", ["robot", "world"])
@pytest.mark.parametrize("command", ["validate", "run", "sweep"])
def test_a_missing_file_the_graph_names_is_said_alone_at_its_line(command, key, capsys, tmp_path):
    graph = graph_naming(tmp_path, f"{key}: nowhere.yaml")
    out = [] if command == "validate" else ["--out", tmp_path / "out"]
    lines = errors_of(capsys, command, graph, *out)
    assert lines == [f"{graph}:5:1: file not found: nowhere.yaml"]


@pytest.mark.parametrize("key", ["robot", "world"])
def test_a_missing_file_a_sweep_file_names_is_said_alone_at_its_line(key, capsys, tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"graph: {BROKEN}\nsteps: 10\nseeds: 0\n{key}: nowhere.yaml\n")
    lines = errors_of(capsys, "sweep", sweep, "--out", tmp_path / "out")
    assert lines == [f"{sweep}:4:1: file not found: nowhere.yaml"]


def test_a_resumed_run_whose_robot_file_is_gone_says_so_alone_at_its_run_json(capsys, tmp_path):
    robot = tmp_path / "robot.yaml"
    robot.write_text((ROOT / "sims" / "robots" / "khepera.yaml").read_text(encoding="utf-8"))
    out = tmp_path / "run"
    args = ["run", "braitenberg", "--robot", robot, "--steps", "20", "--out", out, "--quiet"]
    assert main([*map(str, args), "--no-report"]) == 0
    capsys.readouterr()
    robot.unlink()
    lines = errors_of(capsys, "run", "--resume", out, "--steps", "40")
    assert lines == [f"{out / 'run.json'}: file not found: {robot}"]


@pytest.mark.parametrize("kwarg", ["robot", "world", "graph"])
def test_graph_v0_says_a_missing_file_alone_at_make(kwarg):
    gym = pytest.importorskip("gymnasium")
    import appraisal_flow.gym  # noqa: F401

    with pytest.raises(UserError) as caught:
        gym.make("appraisal_flow/Graph-v0", **{kwarg: "nowhere.yaml"})
    assert [str(p) for p in caught.value.problems] == ["<make>: file not found: nowhere.yaml"]


def test_the_assembly_finds_the_files_before_it_reads_the_graph_against_them(tmp_path):
    with pytest.raises(UserError) as caught:
        assemble(BROKEN, robot="nowhere.yaml", overrides={"ghost.k": 1})
    assert [str(p) for p in caught.value.problems] == [MISSING]


def test_no_edge_puts_a_run_together_but_the_assembly():
    """Outside core/, no module validates a graph, puts its folder on the import path or
    opens a simulator itself (the Gymnasium robot without a graph and `world show` open a
    backend: there is no graph to assemble)."""
    package = ROOT / "appraisal_flow"
    own = {"validate", "find_blocks_beside", "open_environment"}
    calls: dict[str, list[str]] = {}
    for path in sorted(package.rglob("*.py")):
        if path.relative_to(package).parts[0] == "core":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call):
                name = getattr(node.func, "id", None) or getattr(node.func, "attr", None)
                if name in own:
                    calls.setdefault(name, []).append(path.relative_to(ROOT).as_posix())
    assert calls == {"open_environment": ["appraisal_flow/cli.py", "appraisal_flow/gym/env.py"]}
