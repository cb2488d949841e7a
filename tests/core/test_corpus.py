"""The golden corpus: every invalid graph gives exactly the errors its header names."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from appraisal_flow.core.errors import GraphError, UserError
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate

CORPUS = Path(__file__).parent.parent / "graphs"
INVALID = sorted((CORPUS / "invalid").glob("*.yaml"))
VALID = sorted((CORPUS / "valid").glob("*.yaml"))
EXPECT = re.compile(
    r"^# expect: (?:(?P<file>[\w/.]+\.yaml):)?(?P<line>\d+):(?P<col>\d+): (?P<msg>.*)$"
)


def expectations(path: Path) -> list[tuple[str, int, int, str]]:
    found = []
    for text in path.read_text().splitlines():
        match = EXPECT.match(text)
        if match:
            file = str(path.parent / match["file"]) if match["file"] else str(path)
            found.append((file, int(match["line"]), int(match["col"]), match["msg"]))
    return found


def problems_of(path: Path):
    with pytest.raises(UserError) as caught:
        validate(load_graph(path))
    return caught.value.problems


@pytest.mark.parametrize("path", INVALID, ids=[p.stem for p in INVALID])
def test_invalid_graph_reports_each_expected_error_at_its_line(path):
    expected = expectations(path)
    assert expected, f"{path.name} has no '# expect:' header"
    problems = problems_of(path)
    for file, line, col, message in expected:
        hits = [
            p
            for p in problems
            if Path(p.location.file).resolve() == Path(file).resolve()
            and (p.location.line, p.location.col) == (line, col)
            and message in p.message
        ]
        got = "\n".join(map(str, problems))
        assert hits, f"expected {file}:{line}:{col}: {message}\ngot:\n{got}"


@pytest.mark.parametrize("path", INVALID, ids=[p.stem for p in INVALID])
def test_invalid_graph_raises_the_project_error_type_only(path):
    with pytest.raises(UserError):
        validate(load_graph(path))


@pytest.mark.parametrize("path", VALID, ids=[p.stem for p in VALID])
def test_valid_graph_validates_and_round_trips(path, tmp_path):
    spec = load_graph(path)
    validate(spec)
    dumped = tmp_path / "dumped.yaml"
    spec.dump(dumped)
    again = load_graph(dumped)
    assert again.to_dict() == spec.to_dict()
    validate(again)


def test_errors_of_a_stage_are_all_reported_not_only_the_first():
    problems = problems_of(CORPUS / "invalid" / "many_errors.yaml")
    assert len(problems) == 3


def test_graph_error_is_a_user_error():
    assert issubclass(GraphError, UserError)
