"""A block written outside the package: loaded by import path, validated, run, checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.block import Block, In, Out
from appraisal_flow.core.errors import GraphError
from appraisal_flow.core.ports import Scalar, Signal, Vector
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import load_graph, parse_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.testing import check_block

EXAMPLE = Path(__file__).parent / "custom_blocks_example"


@pytest.fixture
def my_blocks(monkeypatch):
    """The user's module, importable as ``my_blocks`` as it would be from their project."""
    monkeypatch.syspath_prepend(str(EXAMPLE))
    import my_blocks

    return my_blocks


def test_a_graph_runs_a_block_named_by_import_path(my_blocks):
    graph = validate(load_graph(EXAMPLE / "leaky.yaml"))
    assert graph.blocks["leaky"].cls is my_blocks.Leaky
    runner = Runner(graph)
    assert runner.run(100) == 100
    trace = runner.trace()["leaky.out"]
    assert trace.shape == (100,)
    expected = 10.0 * (1.0 - 0.9 ** np.arange(1, 101))  # y_t = 0.9 y_{t-1} + 1
    np.testing.assert_allclose(trace, expected)
    assert np.all(np.diff(trace) > 0)


def test_a_bad_param_of_a_custom_block_is_a_validation_error(my_blocks):
    text = (EXAMPLE / "leaky.yaml").read_text().replace("leak: 0.1", "leak: 1.5")
    with pytest.raises(GraphError, match="leak"):
        validate(parse_graph(text, "leaky.yaml"))


def test_custom_block_keeps_the_contract(my_blocks):
    check_block(my_blocks.Leaky, steps=12, max_examples=15)


@pytest.mark.parametrize("in_type", [Scalar(low=0, high=1), Vector(3)], ids=lambda t: t.describe())
def test_custom_block_keeps_the_contract_for_other_input_types(my_blocks, in_type):
    check_block(my_blocks.Leaky, input_types={"in": in_type}, steps=12, max_examples=10)


@pytest.mark.parametrize("draws", [True, False])
def test_what_a_block_leaves_is_written_and_drawn_by_its_kind(
    my_blocks, tmp_path, monkeypatch, draws
):
    import json

    from appraisal_flow.reports import plots
    from appraisal_flow.run import RunSettings, run_graph

    def draw(run, left, path):
        Path(path).write_bytes(f"{left.data:.3f} with leak {left.params['leak']}".encode())

    monkeypatch.setattr(my_blocks.Leaky, "leaves", {"y": "level"})
    if draws:
        monkeypatch.setitem(plots.LEFT_PICTURES, "level", draw)
    spec = load_graph(EXAMPLE / "leaky.yaml")
    out = tmp_path / "run"
    result = run_graph(assemble(spec), RunSettings(steps=20, out=out, progress=False))
    assert result.status == "completed"
    left = json.loads((out / "leaky.json").read_text())["left"]
    assert left["y"]["kind"] == "level" and left["y"]["data"] == pytest.approx(
        1 / 0.1 * (1 - 0.9**20)
    )
    picture = out / "plots" / "leaky_kept.png"
    if draws:
        assert picture.read_text() == f"{left['y']['data']:.3f} with leak 0.1"
    else:
        assert not picture.exists()  # no report draws a "level"
    assert not (out / "plots.tmp").exists()  # drawn aside, then renamed


def test_a_block_cannot_leave_what_it_does_not_declare():
    from appraisal_flow.core.block import Block

    with pytest.raises(TypeError, match="Forgetful.leaves: memory is neither declared state"):

        class Forgetful(Block):
            leaves = {"memory": "numbers"}


class Forgetful(Block):
    """A pass-through whose output takes its shape from nothing it declares, without the
    ``resolve_outputs`` that would say it is its input's."""

    in_ = In(Signal())
    out = Out(Signal())

    def step(self, in_):
        return in_


FORGETFUL = """
blocks:
  step: {type: constant, params: {value: 1.0}}
  f: {type: "test_custom_block:Forgetful"}
  g: {type: gain}
connections:
  - step.out -> f.in
  - f.out -> g.in
"""


def test_a_block_that_forgets_to_resolve_its_outputs_is_told_so_naming_the_output(
    monkeypatch,
):
    """It was told of a cycle that does not exist ('producers that take theirs from it'),
    and so was the block after it."""
    monkeypatch.syspath_prepend(str(Path(__file__).parent))
    with pytest.raises(GraphError) as caught:
        validate(parse_graph(FORGETFUL, "forgetful.yaml"))
    assert [str(p) for p in caught.value.problems] == [
        "forgetful.yaml:4:3: block 'f' (test_custom_block:Forgetful): output 'out' (float[any]) "
        "is not resolved once its inputs are known: the block forgot to resolve its outputs "
        "(resolve_outputs must give 'out' its shape)"
    ]


def test_blocks_whose_shapes_only_come_from_each_other_are_told_so():
    text = """
blocks:
  a: {type: gain}
  b: {type: gain}
connections:
  - a.out -> b.in
  - {from: b.out, to: a.in, delay: 1}
"""
    with pytest.raises(GraphError) as caught:
        validate(parse_graph(text, "loop.yaml"))
    messages = [p.message for p in caught.value.problems]
    assert messages and all("producers that take theirs from it" in m for m in messages)
