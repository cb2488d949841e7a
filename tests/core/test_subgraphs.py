"""Included subgraphs seen from a derived graph: inner params, replacement, removal."""

from __future__ import annotations

import tempfile
from collections import Counter
from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st

from appraisal_flow.core.spec import GraphSpec, load_graph
from appraisal_flow.core.validate import validate

VALID = Path(__file__).parent.parent / "graphs" / "valid"
TWO_STAGES = VALID / "two_stages.yaml"
STAGE = VALID / "parts" / "stage.yaml"


def derived(tmp_path: Path, text: str, base: Path = TWO_STAGES) -> GraphSpec:
    """Load a graph that extends ``base`` with the given YAML below the ``extends`` line."""
    path = tmp_path / "derived.yaml"
    path.write_text(f"extends: {base}\n{text}")
    return load_graph(path)


def wiring(spec: GraphSpec) -> Counter:
    return Counter((c.source, c.target, c.delay) for c in spec.connections)


def test_a_derived_graph_sets_an_inner_param_and_keeps_the_rest(tmp_path):
    spec = derived(tmp_path, "blocks:\n  high: {params: {mix: {wa: 0.3}}}\n")
    assert spec.blocks["high.mix"].params == {"wa": 0.3, "wb": 0.5}
    assert spec.blocks["high.mix"].param_where["wa"].file == str(tmp_path / "derived.yaml")
    assert wiring(spec) == wiring(load_graph(TWO_STAGES))  # nothing added, nothing repeated
    validate(spec)


def test_including_again_replaces_the_subgraph_and_keeps_the_parents_wiring():
    spec = load_graph(VALID / "subgraph_overrides.yaml")
    assert not any(name.startswith("low.") and name != "low.g" for name in spec.blocks)
    assert spec.inputs["low.in"] == ["low.g.in"] and spec.outputs["low.out"] == "low.g.out"
    counts = wiring(spec)
    assert max(counts.values()) == 1
    assert ("drive.out", "low.g.in", 0) in counts  # the base's drive.out -> low.in
    assert ("low.g.out", "high.mix.a", 0) in counts  # the base's low.out -> high.in
    assert spec.subgraphs["low"].endswith("stage_gain.yaml")
    validate(spec)


@given(st.lists(st.sampled_from(["low", "high"]), max_size=4))
def test_including_the_same_file_again_leaves_the_flat_graph_as_it_was(names):
    """The law: replacing subgraphs by the files they came from, in any order, any number of
    times, changes nothing."""
    base = load_graph(TWO_STAGES)
    with tempfile.TemporaryDirectory() as folder:
        previous = TWO_STAGES
        for i, name in enumerate(names):  # each round extends the one before
            params = ", params: {mix: {wa: 0.5, wb: 0.5}}" if name == "high" else ""
            path = Path(folder) / f"round{i}.yaml"
            path.write_text(
                f"extends: {previous}\nblocks:\n  {name}: {{include: {STAGE}{params}}}\n"
            )
            previous = path
        spec = load_graph(previous)
    blocks = {name: b.to_dict() for name, b in spec.blocks.items()}
    assert blocks == {name: b.to_dict() for name, b in base.blocks.items()}
    assert wiring(spec) == wiring(base)
    assert (spec.inputs, spec.outputs) == (base.inputs, base.outputs)
    # the base records an inner port, high.keep.out: that goes with the old inside of high
    assert spec.record == ([] if "high" in names else base.record)


def test_null_removes_a_subgraph_with_its_connections_ports_and_records(tmp_path):
    spec = derived(tmp_path, "blocks:\n  low: null\nconnections:\n  - drive.out -> high.in\n")
    spec_without = derived(tmp_path, "blocks:\n  low: null\n")
    for s in (spec, spec_without):
        assert not any(name.startswith("low.") for name in s.blocks)
        assert not any(c.src.startswith("low.") or c.dst.startswith("low.") for c in s.connections)
        assert not any(p.startswith("low.") for p in (*s.inputs, *s.outputs))
        assert "low" not in s.subgraphs
    assert ("drive.out", "high.mix.a", 0) in wiring(spec)
    validate(spec)


def test_a_record_of_an_exposed_output_survives_a_replacement_but_not_a_removal(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(f"extends: {TWO_STAGES}\nrecord: [low.out, low.keep.out]\n")
    replaced = derived(
        tmp_path, f"blocks:\n  low: {{include: {VALID}/parts/stage_gain.yaml}}\n", base
    )
    assert "low.out" in replaced.record and "low.keep.out" not in replaced.record
    validate(replaced)
    removed = derived(tmp_path, "blocks:\n  low: null\n", base)
    assert not any(e.startswith("low.") for e in removed.record)


def test_a_block_in_place_of_a_subgraph_takes_over_its_connections(tmp_path):
    spec = derived(tmp_path, "blocks:\n  low: {type: gain, params: {k: 2.0}}\n")
    assert "low" in spec.blocks and "low" not in spec.subgraphs
    assert {("drive.out", "low.in", 0), ("low.out", "high.mix.a", 0)} <= set(wiring(spec))
    validate(spec)


def test_a_subgraph_in_place_of_a_block_takes_over_its_connections(tmp_path):
    base = tmp_path / "base.yaml"
    base.write_text(
        "blocks:\n  src: {type: constant}\n  mid: {type: gain}\n  end: {type: gain}\n"
        "connections:\n  - src.out -> mid.in\n  - mid.out -> end.in\n"
    )
    spec = derived(tmp_path, f"blocks:\n  mid: {{include: {VALID}/parts/stage_gain.yaml}}\n", base)
    assert set(wiring(spec)) == {("src.out", "mid.g.in", 0), ("mid.g.out", "end.in", 0)}


def test_nested_subgraphs_are_remembered_and_their_exposed_ports_resolve():
    spec = load_graph(VALID / "subgraph_overrides.yaml")
    assert {"high", "low", "deep", "deep.inner"} == set(spec.subgraphs)
    assert spec.outputs["deep.inner_out"] == "deep.inner.keep.out"
    assert spec.inputs["deep.in"] == ["deep.inner.mix.a"]
    assert spec.blocks["deep.inner.keep"].params == {"k": 0.9}
    graph = validate(spec)
    assert graph.endpoint("deep.inner_out") == ("deep.inner.keep.out", None)
