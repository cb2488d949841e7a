"""A robot or world file that is not there is said first and alone, exit 2: not after the
problems its absence causes in a graph checked against it (a typo for a robot file made
exp2 report 'process ir_front: connect ir' in a bundled graph, then 'file not found')."""

from __future__ import annotations

import pytest

from appraisal_flow.cli import main
from tests.support import ROOT

TYPO = "sims/robots/epuk.yaml"  # for epuck.yaml
INVALID = ROOT / "tests" / "graphs" / "invalid" / "many_errors.yaml"


def errors_of(capsys, *args) -> list[str]:
    """The lines ``appraisal-flow ARGS`` writes to stderr; it must exit 2."""
    assert main([*map(str, args)]) == 2
    return capsys.readouterr().err.splitlines()


@pytest.mark.parametrize("graph", ["exp1", "exp2"])
def test_run_on_a_robot_file_that_is_not_there_says_only_that(graph, capsys, tmp_path):
    lines = errors_of(capsys, "run", graph, "--robot", TYPO, "--out", tmp_path / "run")
    assert lines == [f"<command line>: file not found: {TYPO}"]


@pytest.mark.parametrize("option", ["--robot", "--world"])
def test_validate_on_a_robot_or_world_not_there_says_only_that_once(option, capsys):
    lines = errors_of(capsys, "validate", "exp1", "exp2", INVALID, option, "nowhere.yaml")
    assert lines == ["<command line>: file not found: nowhere.yaml"]


def test_run_of_a_broken_graph_in_a_world_not_there_says_the_world_first(capsys, tmp_path):
    lines = errors_of(capsys, "run", INVALID, "--world", "nowhere.yaml", "--out", tmp_path)
    assert lines == ["<command line>: file not found: nowhere.yaml"]


@pytest.mark.parametrize("option", ["--robot", "--world"])
def test_sweep_on_a_robot_or_world_not_there_says_only_that(option, capsys, tmp_path):
    lines = errors_of(capsys, "sweep", INVALID, option, "nowhere.yaml", "--out", tmp_path / "s")
    assert lines == ["<command line>: file not found: nowhere.yaml"]


def test_a_robot_file_a_graph_names_that_is_not_there_is_said_alone_at_its_line(capsys, tmp_path):
    graph = tmp_path / "g.yaml"
    graph.write_text(
        (ROOT / "graphs" / "exp1_reflex_association.yaml")
        .read_text(encoding="utf-8")
        .replace("world: ", f"robot: {TYPO}\nworld: ", 1),
        encoding="utf-8",
    )
    lines = errors_of(capsys, "validate", graph)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"{graph}:") and "epuk.yaml" in lines[0]
