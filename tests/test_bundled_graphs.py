"""Every bundled graph works, always: each file under graphs/ validates, and each graph runs
300 steps, into a complete run directory, on every bundled world it is run on (its own and
those of the bundled sweeps that run it)."""

import importlib.util
from pathlib import Path

import pytest

from appraisal_flow import run, rundir
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.run import RunSettings, run_graph
from appraisal_flow.sweep import check_variants
from appraisal_flow.sweep.spec import load_sweep

GRAPHS = Path(__file__).resolve().parents[1] / "graphs"
GRAPH_FILES = sorted(GRAPHS.glob("*.yaml"))
SWEEP_FILES = sorted((GRAPHS / "sweeps").glob("*.yaml"))
PART_FILES = sorted((GRAPHS / "parts").glob("*.yaml"))


def _worlds(graph: Path) -> list[str]:
    """The graph's own world and those the bundled sweeps run it on."""
    worlds = [load_graph(graph).world]
    for file in SWEEP_FILES:
        sweep = load_sweep(file)
        if any(sweep.graph_of(v).resolve() == graph.resolve() for v in sweep.variants):
            worlds.append(sweep.world or worlds[0])
    return list(dict.fromkeys(worlds))


NO_RL = importlib.util.find_spec("stable_baselines3") is None


def _needs(file: Path):
    """A graph (or sweep) that drives with a trained policy needs the rl extra to load it."""
    text = file.read_text()
    uses = "type: policy" in text or any(
        f"graph: {load_graph(g).name}" in text
        for g in GRAPH_FILES
        if "type: policy" in g.read_text()
    )
    return pytest.param(
        file,
        marks=pytest.mark.skipif(
            uses and NO_RL, reason="needs the rl extra (stable-baselines3): pip install -e '.[rl]'"
        ),
    )


RUNS = [(g, w) for g in GRAPH_FILES for w in _worlds(g)]


def test_the_bundled_graphs_are_found():
    assert len(GRAPH_FILES) >= 12 and SWEEP_FILES and PART_FILES


@pytest.mark.parametrize("graph", [_needs(g) for g in GRAPH_FILES], ids=lambda p: p.stem)
def test_every_bundled_graph_validates(graph):
    validate(load_graph(graph))


@pytest.mark.parametrize(
    ("graph", "world"),
    [pytest.param(g, w, marks=_needs(g).marks) for g, w in RUNS],
    ids=[f"{g.stem}-{w}" for g, w in RUNS],
)
def test_every_bundled_graph_runs_on_each_world_it_is_run_on(graph, world, tmp_path, monkeypatch):
    spec = load_graph(graph)
    if world != spec.world:  # the plots were drawn on its own world; they cost the most
        monkeypatch.setattr(run, "_plots", lambda *args: None)
    settings = RunSettings(steps=300, out=tmp_path / "run", progress=False, report=False)
    result = run_graph(assemble(spec, world=world), settings)
    assert result.status == "completed", result.summary
    info = rundir.read_run(result.directory)
    assert info.status == "completed" and info.steps_done == 300 and info.world == world


@pytest.mark.parametrize("sweep", [_needs(f) for f in SWEEP_FILES], ids=lambda p: p.stem)
def test_every_bundled_sweep_builds_each_variant(sweep):
    loaded = load_sweep(sweep)
    expected, robots = check_variants(loaded)  # each on its robot (robot_set: its own file)
    assert sorted(expected) == sorted(v.label for v in loaded.variants)
    assert set(robots) == {v.label for v in loaded.variants if v.robot_set}


@pytest.mark.parametrize("part", PART_FILES, ids=lambda p: p.stem)
def test_every_bundled_part_is_included_by_a_bundled_graph(part):
    including = [g for g in GRAPH_FILES if f"parts/{part.name}" in g.read_text()]
    assert including, f"no bundled graph includes {part.name}"
    for graph in including:
        validate(load_graph(graph))
