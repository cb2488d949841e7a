"""A block written outside the package: loaded by import path, validated, run, checked."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from appraisal_flow.core.errors import GraphError
from appraisal_flow.core.ports import Scalar, Vector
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
