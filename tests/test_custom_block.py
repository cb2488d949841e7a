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


@pytest.mark.parametrize("draws", [True, False])
def test_what_a_block_exports_is_written_and_drawn_by_the_block(
    my_blocks, tmp_path, monkeypatch, draws
):
    import json

    from appraisal_flow.run import RunSettings, run_graph

    def export(self):
        return [{"y": float(np.sum(self.y))}]

    def draw(self, records, path, blocks):
        Path(path).write_bytes(f"{records[0]['y']:.3f} of {len(blocks)}".encode())
        return True

    monkeypatch.setattr(my_blocks.Leaky, "export", export)
    if draws:
        monkeypatch.setattr(my_blocks.Leaky, "draw", draw)
    spec = load_graph(EXAMPLE / "leaky.yaml")
    out = tmp_path / "run"
    result = run_graph(spec, validate(spec), RunSettings(steps=20, out=out, progress=False))
    assert result.status == "completed"
    (record,) = json.loads((out / "leaky.json").read_text())["records"]
    picture = out / "plots" / "leaky_kept.png"
    if draws:
        assert picture.read_text() == f"{record['y']:.3f} of {len(spec.blocks)}"
    else:
        assert not picture.exists()
    assert not list((out / "plots").glob("*.tmp.png"))  # drawn aside, then renamed
