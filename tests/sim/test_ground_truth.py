"""The ground truth is a declared contract (``Truth``): a run of a backend that offers only
some of it (the numpy point robot: pose and contacts) reports, compares and shows its world,
with what needs the rest left out and said; a PyBullet run, which offers all, is unchanged.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
import pytest

from appraisal_flow.core.environment import Truth, truth_metrics
from appraisal_flow.core.ports import Event
from appraisal_flow.sim.supervisor import DEFAULT_METRICS, record_types
from appraisal_flow.sim.world import SOLID_KINDS
from tests.point_robot import ROBOT as POINT
from tests.point_robot import PointRobot
from tests.support import ROOT, cli

STEPS = 300
PACKAGE = ROOT / "appraisal_flow"


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """braitenberg on the point robot and on the Khepera, in the arena, with their pages."""
    root = tmp_path_factory.mktemp("truth")
    made = {}
    for name, robot in (("point", str(POINT)), ("khepera", "khepera")):
        out = root / name
        result = cli(
            "run", "braitenberg", "--robot", robot, "--world", "arena", "--steps", STEPS,
            "--out", out, "--quiet",
        )  # fmt: skip
        assert result.returncode == 0, result.stderr
        made[name] = out
    return made


def test_the_pybullet_supervisor_offers_all_the_known_ground_truth_and_its_metrics():
    assert list(record_types([], [])) == [t.key for t in Truth]
    assert {"free_cells_visited", "obstacles_near"} <= set(DEFAULT_METRICS)
    assert {f"contacts_{kind}" for kind in SOLID_KINDS} <= set(DEFAULT_METRICS)


def test_a_backend_gets_the_default_metrics_of_the_ground_truth_it_offers():
    offered = truth_metrics(["x", "y", "theta", "contact", "contact_onset"], SOLID_KINDS)
    assert offered == {
        "contacts": {"of": "supervisor.contact_onset", "agg": "sum"},
        "contact_steps": {"of": "supervisor.contact", "agg": "sum"},
    }  # no kinds without contact_kind, no free cells without danger
    assert "free_cells_visited" not in truth_metrics(["cell"])
    assert "free_cells_visited" in truth_metrics(["cell", "danger"])


def test_a_point_robot_run_reports_saying_what_its_backend_does_not_record(runs):
    result = cli("report", runs["point"])
    assert result.returncode == 0, result.stderr
    page = (runs["point"] / "report.html").read_text()
    note = re.search(r"its backend records no ([^:]*): ([^&]*) left out", page)
    assert note, "the page says what it leaves out"
    assert "zone entry" in note[1] and "contact kind" in note[1] and "theta" not in note[1]
    assert "zone entries on the map" in note[2] and "danger_entries" in note[2]


def test_a_pybullet_run_which_offers_all_the_ground_truth_gets_no_such_note(runs):
    page = (runs["khepera"] / "report.html").read_text()
    assert "its backend records no" not in page


def test_a_point_robot_run_compares_beside_a_pybullet_run_its_missing_measures_dashed(runs):
    result = cli("compare", runs["point"], runs["khepera"])
    assert result.returncode == 0, result.stderr
    rows = {line.split("│")[1].strip(): line for line in result.stdout.splitlines() if "│" in line}
    point = [c.strip() for c in rows[str(runs["point"])].split("│")[1:-1]]
    khepera = [c.strip() for c in rows[str(runs["khepera"])].split("│")[1:-1]]
    assert point[5] != "-" and khepera[5] != "-"  # contacts: both record them
    assert point[-1] == "-" and khepera[-1] != "-"  # stuck s/min: the point robot has none
    assert f"{runs['point']}: its backend records no contact kind" in result.stderr
    assert "danger entries /min" in result.stderr and str(runs["khepera"]) not in result.stderr


def test_world_show_draws_the_world_the_robots_backend_builds(tmp_path):
    point, khepera = tmp_path / "point.png", tmp_path / "khepera.png"
    result = cli("world", "show", "arena", "--robot", POINT, "-o", point)
    assert result.returncode == 0, result.stderr
    assert cli("world", "show", "arena", "-o", khepera).returncode == 0
    assert point.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert point.read_bytes() != khepera.read_bytes()  # an empty rectangle: no cylinders


def _literals(path: Path) -> list[tuple[int, str]]:
    """The string constants of a module that are a ground-truth column's whole name,
    outside docstrings."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
        and node.body
        and isinstance(node.body[0], ast.Expr)
    }
    columns = {t.column for t in Truth}
    return [
        (node.lineno, node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Constant) and node.value in columns and id(node) not in docstrings
    ]


def test_no_module_names_a_ground_truth_column_by_a_literal():
    found = [
        f"{path.relative_to(ROOT)}:{line}: {text!r}"
        for path in sorted(PACKAGE.rglob("*.py"))
        for line, text in _literals(path)
    ]
    assert not found, "name them through Truth (Truth.X.column):\n" + "\n".join(found)


def test_a_run_whose_backend_tells_no_kinds_of_solid_gets_no_zero_for_them():
    from appraisal_flow.compare import KINDS_UNTOLD, Row

    row = Row("runs", "model", "-", [{"contacts_wall": 2.0}, {"contacts": 1.0, KINDS_UNTOLD: 1.0}])
    assert row.values("contacts_wall")[0] == 2.0 and np.isnan(row.values("contacts_wall")[1])


class Unseen(PointRobot):
    """A backend that records whether it touches, but not where it is: no pose at all."""

    def records(self):
        return {t.key: Event() for t in (Truth.CONTACT, Truth.CONTACT_ONSET)}

    def step(self, action):
        readings, truth = super().step(action)
        return readings, {key: truth[key] for key in self.records()}


def test_a_run_of_a_backend_without_a_pose_reports_with_its_map_left_out(tmp_path):
    robot = tmp_path / "unseen.yaml"
    robot.write_text(
        POINT.read_text().replace(
            "tests.point_robot:PointRobot", "tests.sim.test_ground_truth:Unseen"
        )
    )
    out = tmp_path / "run"
    result = cli(
        "run", "braitenberg", "--robot", robot, "--world", "arena", "--steps", 200, "--out",
        out, "--quiet",
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert not (out / "plots" / "trajectory.png").exists()
    page = (out / "report.html").read_text()
    assert re.search(r"its backend records no x, y, theta, [^:]*: the path on the map", page)
    assert cli("compare", out).returncode == 0
