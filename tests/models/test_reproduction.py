"""The reproduction page's numbers hold for today's code: a fresh run of the member the page
states (docs/reproduction/exp1.md, written by ``sweep-report --markdown``) gives the same
windows. A change that alters trajectories fails here until the page is made again."""

from __future__ import annotations

import json
import re

import pytest

from appraisal_flow.cli import load
from appraisal_flow.run import RunSettings, run_graph
from tests.support import ROOT

PAGE = ROOT / "docs" / "reproduction" / "exp1.md"


def golden(page):
    """The page's run command and its table of windows: (command, {step_start: row})."""
    text = page.read_text(encoding="utf-8")
    found = re.search(r"<!-- golden (\{.*?\}) -->\s*\n\s*\n(\|.*?)\n\n", text, re.S)
    assert found, f"{page} states no golden member (sweep-report --markdown writes one)"
    command = json.loads(found.group(1))
    header, _, *rows = found.group(2).strip().splitlines()
    names = [c.strip() for c in header.strip("|").split("|")]
    table = {}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        table[int(cells[0])] = dict(zip(names[1:], cells[1:]))
    return command, table


def test_a_fresh_run_gives_the_windows_the_reproduction_page_states(tmp_path):
    command, table = golden(PAGE)
    sets = [f"{key}={json.dumps(value)}" for key, value in command["set"].items()]
    spec, graph = load(command["graph"], sets)
    settings = RunSettings(
        steps=command["steps"],
        seed=command["seed"],
        world=command["world"],
        out=tmp_path / "run",
        progress=False,
        report=False,
    )
    result = run_graph(spec, graph, settings)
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
