"""The reproduction pages' numbers hold for today's code: a fresh run of the member each page
states (docs/reproduction/exp1.md and exp2.md, written by ``sweep-report --markdown``) gives
the same windows. A change that alters trajectories fails here until the page is made again."""

from __future__ import annotations

import json
import re

import pytest

from appraisal_flow.cli import graph_path
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.defaults import find_robot
from appraisal_flow.core.environment import robot_with
from appraisal_flow.core.spec import load_graph
from appraisal_flow.run import RunSettings, run_graph
from tests.support import ROOT

PAGES = [ROOT / "docs" / "reproduction" / name for name in ("exp1.md", "exp2.md")]


def goldens(page):
    """Each golden member the page states, one per sweep-report part: (command, {step_start:
    row}), the command as the ``<!-- golden {...} -->`` marker gives it."""
    text = page.read_text(encoding="utf-8")
    found = re.findall(r"<!-- golden (\{.*?\}) -->\s*\n\s*\n(\|.*?)\n\n", text, re.S)
    assert found, f"{page} states no golden member (sweep-report --markdown writes one)"
    stated = []
    for command, rows in found:
        header, _, *lines = rows.strip().splitlines()
        names = [c.strip() for c in header.strip("|").split("|")]
        table = {}
        for row in lines:
            cells = [c.strip() for c in row.strip("|").split("|")]
            table[int(cells[0])] = dict(zip(names[1:], cells[1:]))
        stated.append((json.loads(command), table))
    return stated


GOLDENS = [
    pytest.param(
        page,
        command,
        table,
        id=f"{page.stem}-{command['graph']}-{command['world']}-{command['steps']}",
    )
    for page in PAGES
    for command, table in goldens(page)
]


def window_of(command, table) -> int:
    """The windows the page counts in: its command's, else its table's spacing (pages made
    before the command named it)."""
    if "window" in command:
        return command["window"]
    starts = sorted(table)
    return starts[1] - starts[0] if len(starts) > 1 else command["steps"]


def check_golden(command, table, tmp_path) -> None:
    """A fresh run of the golden command gives the table's windows, to the digits shown."""
    robot = None
    if command.get("robot_set"):  # the member ran on the graph's robot with these keys set
        base = find_robot(None, load_graph(graph_path(command["graph"])))
        robot = tmp_path / "robot.yaml"
        robot.write_text(robot_with(base, command["robot_set"], {}), encoding="utf-8")
    run = assemble(command["graph"], robot, command["world"], command["set"])
    settings = RunSettings(
        steps=command["steps"],
        seed=command["seed"],
        out=tmp_path / "run",
        progress=False,
        report=False,
        window=window_of(command, table),
    )
    result = run_graph(run, settings)
    assert result.status == "completed"
    metrics = result.metrics.set_index("step_start")
    assert sorted(table) == sorted(metrics.index)
    for start, row in table.items():
        for name, stated in row.items():
            got = metrics.loc[start, name]
            decimals = len(stated.partition(".")[2])
            assert round(float(got), decimals) == pytest.approx(float(stated)), (
                f"window at step {start}: {name} is {got}, the page says {stated}: "
                "the trajectories changed: make the page again (sweep-report DIR --markdown PAGE)"
            )


@pytest.mark.parametrize(("page", "command", "table"), GOLDENS)
def test_a_fresh_run_gives_the_windows_the_reproduction_page_states(tmp_path, page, command, table):
    check_golden(command, table, tmp_path)
