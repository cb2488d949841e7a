"""The one YAML reading path: total (data or located problems) and bounded."""

from __future__ import annotations

import time

import pytest

from appraisal_flow.core.errors import Location, UserError
from appraisal_flow.core.yamlio import (
    MAX_DEPTH,
    MAX_FILE_BYTES,
    checked_file,
    load_yaml,
    parse_yaml,
)


def problems(text: str) -> list[str]:
    with pytest.raises(UserError) as caught:
        parse_yaml(text, "f.yaml")
    return [str(p) for p in caught.value.problems]


def test_plain_values_lists_and_mappings_load_with_their_places():
    data = parse_yaml("a: 1\nb: [x, 2.5, true, null]\nc: {d: e}\n", "f.yaml")
    assert data == {"a": 1, "b": ["x", 2.5, True, None], "c": {"d": "e"}}
    assert data.at("c") == Location("f.yaml", 3, 1)
    assert data["b"].at(1) == Location("f.yaml", 2, 8)


def test_a_date_and_an_equals_sign_stay_text():
    assert parse_yaml("a: 2024-01-01\nb: =\n", "f.yaml") == {"a": "2024-01-01", "b": "="}


@pytest.mark.parametrize(
    "text, words",
    [
        ("a: !!bool maybe\n", "'maybe' is not true or false"),
        ("a: !!int 1.5\n", "'1.5' is not a whole number"),
        ("a: !!float abc\n", "'abc' is not a number"),
        ("a: !!int\n", "'' is not a whole number"),  # found by fuzzing: an IndexError
        ("a: !!float\n", "'' is not a number"),
        ("a: !!timestamp 2024-01-01\n", "tag '!!timestamp' is not allowed"),
        ("a: !!binary aGVsbG8=\n", "tag '!!binary' is not allowed"),
        ("a: !!set {x}\n", "tag '!!set' is not allowed"),
        ("a: !!python/object:os.system x\n", "tag '!!python/object:os.system' is not allowed"),
        ("a: !mine x\n", "tag '!mine' is not allowed"),
        ("a: !!str {b: 1}\n", "tag '!!str' is not allowed"),
    ],
)
def test_every_tag_but_the_plain_ones_is_refused_at_its_place(text, words):
    (problem,) = problems(text)
    assert problem.startswith("f.yaml:1:4: ") and words in problem


def test_whole_numbers_beyond_64_bits_are_refused():
    assert problems("a: 9223372036854775808\n") == [
        "f.yaml:1:4: whole number out of range (at most 64 bits)"
    ]
    assert parse_yaml("a: 9223372036854775807\n", "f.yaml") == {"a": 2**63 - 1}
    assert problems("a: " + "9" * 5000 + "\n")[0].startswith("f.yaml:1:4: ")


def test_merge_keys_and_duplicate_keys_are_refused():
    assert problems("a: &x {b: 1}\nc: {<<: *x}\n") == [
        "f.yaml:2:5: merge keys (<<) are not supported"
    ]
    assert problems("a: 1\na: 2\n") == ["f.yaml:2:1: duplicate key 'a' (first at line 1)"]


def test_nesting_deeper_than_the_bound_is_refused():
    deep = "a: " + "[" * (MAX_DEPTH + 5) + "]" * (MAX_DEPTH + 5) + "\n"
    (problem,) = problems(deep)
    assert f"nested more than {MAX_DEPTH} deep" in problem
    parse_yaml("a: " + "[" * (MAX_DEPTH - 1) + "]" * (MAX_DEPTH - 1) + "\n", "f.yaml")


def test_an_alias_bomb_stops_early_at_an_anchor():
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, 10)]
    start = time.perf_counter()
    (problem,) = problems("\n".join(lines) + "\n")
    assert "once the aliases to this anchor are expanded" in problem
    assert time.perf_counter() - start < 10  # stopped long before 10**10 values


def test_an_alias_inside_what_it_names_is_a_loop_not_a_recursion_error():
    assert problems("a: &a [*a]\n") == [
        "f.yaml:1:4: an alias inside the mapping or list it names (a loop)"
    ]


@pytest.mark.parametrize(
    "text",
    ["a: [1\n", "a: b: c\n", "a: *nope\n", "a: 1\n---\nb: 2\n", "a: \x00\n", "\ta: 1\n"],
)
def test_malformed_text_is_a_located_syntax_error(text):
    for problem in problems(text):
        file, line, col, _ = problem.split(":", 3)
        assert file == "f.yaml" and int(line) >= 1 and int(col) >= 1


def test_a_file_is_checked_before_it_is_read(tmp_path):
    where = Location("g.yaml", 3, 7)

    def refused(name) -> str:
        with pytest.raises(UserError) as caught:
            checked_file(name, where, "graph file")
        (problem,) = caught.value.problems
        assert problem.location == where
        return problem.message

    (tmp_path / "notes.txt").write_text("x")
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    assert "NUL" in refused("a\0b.yaml")
    assert "not a valid file name" in refused("\ud800.yaml")
    assert "too long" in refused("a" * 300 + ".yaml")
    assert "must end in .yaml or .yml" in refused(str(tmp_path / "notes.txt"))
    assert "must end in .yaml or .yml" in refused("/etc/passwd")
    assert "file not found" in refused(str(tmp_path / "none.yaml"))
    (tmp_path / "dir.yaml").mkdir()
    assert "is a folder" in refused(str(tmp_path / "dir.yaml"))
    with pytest.raises(UserError) as caught:
        checked_file(str(big), where, "graph file")
    assert [str(p) for p in caught.value.problems] == [
        f"{big}:1:1: larger than a graph file may be (1 MiB)"  # at the file: its content
    ]
    assert "expected the name of a graph file" in refused(3)


def test_text_that_is_not_utf8_is_refused_at_its_line_and_column(tmp_path):
    path = tmp_path / "latin.yaml"
    path.write_bytes(b"a: 1\nb: caf\xe9\n")
    with pytest.raises(UserError) as caught:
        load_yaml(path)
    assert [str(p) for p in caught.value.problems] == [f"{path}:2:7: not UTF-8 text"]


# -- graphs: what extends and include may read ------------------------------------------------


def graph_problems(path) -> list[str]:
    from appraisal_flow.core.spec import load_graph

    with pytest.raises(UserError) as caught:
        load_graph(path)
    return [str(p) for p in caught.value.problems]


def test_a_long_extends_chain_stops_at_the_depth_bound(tmp_path):
    from appraisal_flow.core.spec import MAX_DEPTH as MAX_FILES

    for i in range(200):
        (tmp_path / f"g{i}.yaml").write_text(f"extends: g{i + 1}.yaml\n")
    (tmp_path / "g200.yaml").write_text("blocks: {a: {type: constant}}\n")
    (problem,) = graph_problems(tmp_path / "g0.yaml")
    assert problem.startswith(f"{tmp_path / f'g{MAX_FILES - 1}.yaml'}:1:10: ")
    assert f"more than {MAX_FILES} deep" in problem


def test_includes_that_fan_out_stop_at_the_read_bound(tmp_path):
    fan = "".join(f"  s{k}: {{include: g{{next}}.yaml}}\n" for k in range(10))
    for i in range(6):
        (tmp_path / f"g{i}.yaml").write_text("blocks:\n" + fan.replace("{next}", str(i + 1)))
    (tmp_path / "g6.yaml").write_text("blocks: {a: {type: constant}}\n")
    start = time.perf_counter()
    problems = graph_problems(tmp_path / "g0.yaml")  # 10**6 reads if nothing stopped it
    assert any("more than 1,000 files" in p for p in problems)
    assert time.perf_counter() - start < 20


def test_a_file_that_is_not_a_graph_is_refused_without_repeating_it(tmp_path):
    secret = tmp_path / "secret.yaml"
    secret.write_text("password: hunter2\ntoken: abc\n")
    graph = tmp_path / "g.yaml"
    graph.write_text("extends: secret.yaml\n")
    problems = graph_problems(graph)
    assert problems == [
        f"{secret}:1:1: not a graph file: expected a mapping with 'blocks' and 'connections'"
    ]
    assert not any("hunter2" in p or "password" in p for p in problems)
    graph.write_text("extends: /etc/passwd\n")
    assert graph_problems(graph) == [
        f"{graph}:1:10: graph file '/etc/passwd' must end in .yaml or .yml"
    ]
