"""Laws of the loader and the validator, over generated graphs and generated junk."""

from __future__ import annotations

import string

import yaml
from hypothesis import given
from hypothesis import strategies as st

from appraisal_flow.core.errors import UserError
from appraisal_flow.core.spec import GraphSpec, parse_graph
from appraisal_flow.core.validate import validate

VOCABULARY = [
    "name",
    "blocks",
    "connections",
    "type",
    "params",
    "from",
    "to",
    "delay",
    "extends",
    "include",
    "dt",
    "world",
    "record",
    "inputs",
    "outputs",
    "metrics",
    "constant",
    "gain",
    "sum",
    "k",
    "value",
    "src",
    "src.out",
    "gain.in",
    "a.out -> b.in",
]
scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-5, 5),
    st.floats(allow_nan=True),
    st.sampled_from(VOCABULARY),
    st.text(max_size=8),
)
yaml_values = st.recursive(
    scalars,
    lambda children: st.one_of(
        st.lists(children, max_size=4),
        st.dictionaries(st.sampled_from(VOCABULARY), children, max_size=4),
    ),
    max_leaves=20,
)


def load_and_validate(text: str) -> None:
    try:
        validate(parse_graph(text, "generated.yaml"))
    except UserError:
        pass


@given(st.text(alphabet=string.printable, max_size=200))
def test_loader_on_arbitrary_text_returns_a_graph_or_raises_only_user_error(text):
    load_and_validate(text)


@given(st.dictionaries(st.sampled_from(VOCABULARY), yaml_values, max_size=6))
def test_loader_on_arbitrary_mappings_returns_a_graph_or_raises_only_user_error(data):
    load_and_validate(yaml.safe_dump(data))


@st.composite
def chain_graphs(draw):
    """Valid graphs: a source, a chain of gains and sums, some delayed back edges."""
    n = draw(st.integers(1, 8))
    spec = GraphSpec(name="generated", dt=draw(st.floats(0.001, 1.0)))
    spec.add("src", "constant", value=draw(st.floats(-10, 10)))
    names = ["src"]
    for i in range(n):
        if draw(st.booleans()):
            spec.add(f"b{i}", "gain", k=draw(st.floats(-2, 2)))
            spec.connect(f"{draw(st.sampled_from(names))}.out", f"b{i}.in")
        else:
            spec.add(f"b{i}", "sum", wa=draw(st.floats(-1, 1)))
            spec.connect(f"{draw(st.sampled_from(names))}.out", f"b{i}.a")
            later = draw(st.booleans())
            source = draw(st.sampled_from(names[1:] + [f"b{i}"])) if later else names[-1]
            spec.connect(f"{source}.out", f"b{i}.b", delay=1 if later else 0)
        names.append(f"b{i}")
    return spec


@given(chain_graphs())
def test_a_valid_graph_round_trips_through_yaml_unchanged(spec):
    validate(spec)
    again = parse_graph(spec.to_yaml(), "dumped.yaml")
    assert again.to_dict() == spec.to_dict()


@given(chain_graphs())
def test_topological_order_respects_every_undelayed_edge(spec):
    graph = validate(spec)
    position = {name: i for i, name in enumerate(graph.order)}
    for c in spec.connections:
        if c.delay == 0:
            assert position[c.src] < position[c.dst]


@given(st.integers(2, 7), st.integers(0, 6))
def test_an_undelayed_cycle_is_reported_with_all_its_blocks(length, start):
    spec = GraphSpec(name="ring").add("src", "constant")
    ring = [f"r{i}" for i in range(length)]
    for name in ring:
        spec.add(name, "sum")
    spec.connect("src.out", "r0.a")
    for i, name in enumerate(ring):
        nxt = ring[(i + 1) % length]
        spec.connect(f"{name}.out", f"{nxt}.b" if nxt != "r0" else "r0.b")
        if nxt != "r0":
            spec.connect("src.out", f"{nxt}.a")
    try:
        validate(spec)
    except UserError as exc:
        [problem] = exc.problems
        assert "cycle without a delay" in problem.message
        for name in ring:
            assert name in problem.message
    else:
        raise AssertionError("an undelayed cycle was accepted")
