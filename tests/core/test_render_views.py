"""A large graph drawn at reading size: an overview of its parts, and one part at a time."""

from __future__ import annotations

from appraisal_flow.core.assembly import assemble
from appraisal_flow.render import parts, render
from tests.support import cli


def test_the_second_model_reads_as_the_paper_draws_it():
    graph = assemble("exp2").graph
    found = parts(graph)
    assert {"appraisal", "conceptual", "stores", "schemes", "goals"} <= set(found)
    assert found["appraisal"][:5] == [
        "processes", "appraisal.novelty", "appraisal.pleasantness", "appraisal.significance",
        "appraisal.coping",
    ]  # fmt: skip
    assert sorted(b for bs in found.values() for b in bs) == sorted(graph.spec.blocks)


def test_the_overview_has_one_node_per_part_and_a_part_its_own_blocks():
    graph = assemble("exp2").graph
    overview = render(graph, "mermaid", overview=True)
    assert "part__goals" in overview and "focus[" not in overview
    goals = render(graph, "mermaid", part="goals")
    assert 'focus["focus<br/>(goal_focus)"]' in goals
    assert "part__stores" in goals and "novelty" not in goals  # other parts as one node
    assert "env" in goals  # decision drives the motors
    dot = render(graph, "dot", part="goals")
    assert dot.startswith('digraph "exp2: goals"')


def test_render_draws_a_part_or_the_overview_from_the_command_line():
    result = cli("render", "exp2", "--part", "schemes")
    assert result.returncode == 0 and "schemes[" in result.stdout
    result = cli("render", "exp2", "--overview", "--format", "dot")
    assert result.returncode == 0 and "part__appraisal" in result.stdout
    result = cli("render", "exp2", "--part", "nope")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "<command line>: --part nope: no such part of exp2 (parts: " in result.stderr
