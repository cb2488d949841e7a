"""Param overrides from ``--set`` and sweeps: nested paths, defaults, errors at their source."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from hypothesis import given
from hypothesis import strategies as st
from pydantic import BaseModel, ConfigDict, Field

from appraisal_flow.cli import main
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.block import Block, BlockParams, Out
from appraisal_flow.core.errors import Location, UserError
from appraisal_flow.core.overrides import parse_set
from appraisal_flow.core.ports import Scalar
from appraisal_flow.core.spec import GraphSpec, load_graph, parse_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.sweep.spec import load_sweep, parse_set_values
from tests.support import cli

ROOT = Path(__file__).resolve().parents[2]
TWO_STAGES = ROOT / "tests" / "graphs" / "valid" / "two_stages.yaml"
HERE = Location("<command line>")


class Goal(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str
    gain: float = Field(1.0, ge=0, le=10)
    pattern: list[float] = Field(default_factory=lambda: [0.0, 0.0])


class Focus(Block):
    """Params nested every way a param can be: models in a list, a dict, a list of ints."""

    class Params(BlockParams):
        goals: list[Goal] = Field(
            default_factory=lambda: [Goal(name="forward"), Goal(name="left"), Goal(name="right")]
        )
        weights: dict[str, float] = Field(default_factory=lambda: {"front": 1.0, "side": 0.5})
        depth: int = Field(2, ge=1)
        order: list[int] = Field(default_factory=lambda: [0, 1, 2])

    out = Out(Scalar())

    def step(self):
        return 0.0


FOCUS = f"{__name__}:Focus"


def focus_graph(params: str = "{}") -> GraphSpec:
    return parse_graph(f'blocks:\n  focus: {{type: "{FOCUS}", params: {params}}}\n')


def overridden(spec: GraphSpec, *sets: str):
    """The validated params of ``focus`` after ``--set`` of each item."""
    spec.set_params((key, value, HERE) for key, value in parse_set(list(sets)))
    return validate(spec).blocks["focus"].params


def problems(spec: GraphSpec, *sets: str) -> list[str]:
    with pytest.raises(UserError) as caught:
        overridden(spec, *sets)
    return [str(p) for p in caught.value.problems]


# -- applying -------------------------------------------------------------------------------


@pytest.mark.parametrize("written", ["{}", "{goals: [{name: a}, {name: b}, {name: c, gain: 3}]}"])
def test_a_nested_override_works_whether_or_not_the_graph_sets_the_param(written):
    params = overridden(focus_graph(written), "focus.goals.2.gain=0.5")
    assert params.goals[2].gain == 0.5
    assert [g.gain for g in params.goals[:2]] == [1.0, 1.0]
    assert len(params.goals) == 3


def test_overrides_reach_dict_entries_list_items_and_whole_params():
    params = overridden(
        focus_graph("{weights: {front: 2.0, side: 0.1}}"),
        "focus.weights.side=0.7",
        "focus.order.0=5",
        "focus.goals.1.pattern=[1, 2]",
        "focus.depth=4",
    )
    assert params.weights == {"front": 2.0, "side": 0.7}
    assert params.order == [5, 1, 2]
    assert params.goals[1].pattern == [1.0, 2.0] and params.depth == 4


def test_later_overrides_build_on_earlier_ones_of_the_same_param():
    params = overridden(focus_graph(), "focus.order=[7, 8]", "focus.order.1=9")
    assert params.order == [7, 9]


def test_an_override_reaches_a_block_inside_a_subgraph():
    graph = assemble(str(TWO_STAGES), overrides={"high.mix.wa": 0.2}).graph
    assert graph.blocks["high.mix"].params.wa == 0.2
    assert graph.blocks["low.mix"].params.wa == 0.2  # stage.yaml's own value, untouched
    assert graph.blocks["high.mix"].params.wb == 0.5  # the include's value, kept


def test_the_longest_run_of_parts_that_names_a_block_is_the_block():
    spec = parse_graph(
        "blocks:\n  a: {type: constant}\n  a.b: {type: gain}\nconnections:\n  - a.out -> a.b.in\n"
    )
    spec.set_param("a.b.k", 3.0, HERE)
    assert validate(spec).blocks["a.b"].params.k == 3.0
    assert spec.blocks["a"].overrides == []


def test_a_nested_override_is_dumped_applied_and_loads_back_the_same(tmp_path):
    spec = focus_graph()
    spec.set_param("focus.goals.0.gain", 4.0, HERE)
    first = validate(spec).blocks["focus"].params
    dumped = tmp_path / "dumped.yaml"
    spec.dump(dumped)
    assert yaml.safe_load(dumped.read_text())["blocks"]["focus"]["params"]["goals"][0] == {
        "name": "forward",
        "gain": 4.0,
        "pattern": [0.0, 0.0],
    }
    assert validate(load_graph(dumped)).blocks["focus"].params == first


def leaves(value, path=()):
    """Every (path, leaf) of a plain param value."""
    if isinstance(value, dict):
        return [leaf for k, v in value.items() for leaf in leaves(v, (*path, k))]
    if isinstance(value, list):
        return [leaf for i, v in enumerate(value) for leaf in leaves(v, (*path, str(i)))]
    return [(path, value)]


def read(value, path):
    for part in path:
        value = value[int(part)] if isinstance(value, list) else value[part]
    return value


DEFAULTS = Focus.Params().model_dump()
NEW_LEAF = {
    float: st.floats(0, 10),
    int: st.integers(1, 100),
    str: st.text("abcxyz", min_size=1, max_size=4),
}


@given(st.data())
def test_setting_any_entry_then_reading_it_back_gives_the_value_and_changes_nothing_else(data):
    """The law, over every leaf of every nested param left at its default."""
    path, old = data.draw(st.sampled_from(leaves(DEFAULTS)))
    new = data.draw(NEW_LEAF[type(old)])
    spec = focus_graph()
    spec.set_param(".".join(("focus", *path)), new, HERE)
    after = validate(spec).blocks["focus"].params.model_dump()
    assert read(after, path) == new
    assert [leaf for leaf in leaves(after) if leaf[0] != path] == [
        leaf for leaf in leaves(DEFAULTS) if leaf[0] != path
    ]


# -- errors -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "item, message",
    [
        ("fokus.depth=3", "fokus.depth: no block 'fokus' (did you mean focus?)"),
        ("focus.dpth=3", "focus.dpth: no param 'dpth' (params of "),
        ("focus.depth.x=3", "focus.depth.x: depth is 2: it has no entries, so no 'x'"),
        ("focus.goals.7.gain=1", "focus.goals.7.gain: goals has 3 entries: no index 7 (0..2)"),
        ("focus.goals.x.gain=1", "focus.goals.x.gain: goals is a list: 'x' is not an index"),
        (
            "focus.weights.back=1",
            "focus.weights.back: weights has no key 'back' (keys: front, side)",
        ),
        ("focus.goals.0.gian=1", "block 'focus': param 'goals[0].gian': unknown key 'gian'"),
        (
            "focus.goals.0.gain=11",
            "param 'goals[0].gain': Input should be less than or equal to 10",
        ),
        ("focus.goals.0.gian.x=1", "focus.goals.0.gian.x: goals.0 has no key 'gian' (keys: name,"),
    ],
)
def test_a_bad_override_is_reported_at_the_command_line_with_what_is_wrong(item, message):
    [problem] = problems(focus_graph(), item)
    assert problem.startswith("<command line>: ") and message in problem


def test_every_bad_override_of_a_graph_is_reported_at_once():
    found = problems(focus_graph(), "focus.goals.9.gain=1", "focus.dpth=1", "focus.depth=0")
    assert len(found) == 3


def test_a_subgraph_named_without_an_inner_block_lists_its_blocks():
    with pytest.raises(UserError, match=r"'high' is a subgraph: name one of its blocks \(high.mix"):
        assemble(str(TWO_STAGES), overrides={"high.wa": 0.2})


def test_a_nested_override_into_an_invalid_value_asks_to_fix_the_graph_first():
    found = problems(focus_graph("{goals: [{name: a, gain: -1}]}"), "focus.goals.0.name=b")
    assert len(found) == 2
    assert "<command line>: focus.goals.0.name: param 'goals' is not valid in the graph" in found[0]
    assert "<string>:2:" in found[1] and "param 'goals[0].gain'" in found[1]  # the graph's own


@pytest.mark.parametrize("item", ["noequals", "focus=1", "focus..depth=1", ".depth=1", "=1"])
def test_run_and_sweep_read_set_keys_with_one_syntax(item):
    with pytest.raises(UserError) as run_error:
        parse_set([item])
    with pytest.raises(UserError) as sweep_error:
        parse_set_values([item])
    assert str(run_error.value) == str(sweep_error.value)
    assert "expected block.param=value" in str(run_error.value)


def test_cli_run_reports_a_bad_nested_override_with_exit_2_and_no_traceback(tmp_path):
    result = cli("run", "exp1", "--steps", "1", "--set", "reflex.motor_table.left.5=10")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr == (
        "<command line>: reflex.motor_table.left.5: motor_table.left has 2 entries: "
        "no index 5 (0..1)\n"
    )


def test_cli_run_applies_a_nested_override_to_a_param_the_graph_leaves_at_its_default(tmp_path):
    out = tmp_path / "run"
    result = cli(
        "run", "exp1", "--steps", "2", "--quiet", "--out", out,
        "--set", "reflex.motor_table.left=[20,-20]",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    table = yaml.safe_load((out / "graph.yaml").read_text())["blocks"]["reflex"]["params"]
    assert table["motor_table"] == {"left": [20, -20], "front": [10, -10], "right": [-10, 10]}


# -- sweeps -----------------------------------------------------------------------------------


def test_sweep_file_keys_reach_nested_params_and_report_errors_at_their_lines(tmp_path):
    path = tmp_path / "nested.yaml"
    path.write_text(
        "graph: exp1\nsteps: 10\nseeds: 0\n"
        "grid:\n  reflex.motor_table.left: [[10, -10], [20, -20]]\n"
        "variants:\n  - {name: a, set: {quantizer.sensors.0: l45}}\n"
        "  - {name: b, set: {quantizer.sensors.1: 4}}\n"
    )
    sweep = load_sweep(path)
    tables, errors = [], []
    for variant in sweep.variants:
        try:
            graph = assemble(
                sweep.graph, overrides=variant.overrides, overrides_where=variant.where
            ).graph
        except UserError as exc:
            errors += [str(p) for p in exc.problems]
            continue
        tables.append(graph.blocks["reflex"].params.motor_table.left)
        assert graph.blocks["quantizer"].params.sensors == ["l45"]
    assert tables == [(10, -10), (20, -20)]
    assert set(errors) == {
        f"{path}:8:21: quantizer.sensors.1: sensors has 1 entries: no index 1 (0..0)"
    }


def test_a_malformed_sweep_file_key_is_reported_at_its_line(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text("graph: demo\nsteps: 10\nseeds: 0\ngrid:\n  leak..k: [1]\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"{path}:5:3: grid 'leak..k': expected block.param")


def test_sweep_set_reaches_a_nested_param():
    grid = parse_set_values(["reflex.motor_table.left=[10,-10],[20,-20]"])
    assert grid == {"reflex.motor_table.left": [[10, -10], [20, -20]]}
