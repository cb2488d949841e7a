"""The simulator from the command line: world maps, bad worlds, runs on a world."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pandas as pd

from tests.support import cli

ROOT = Path(__file__).resolve().parents[2]


def test_world_show_draws_a_bundled_world(tmp_path):
    target = tmp_path / "city.png"
    result = cli("world", "show", "city", "-o", target)
    assert result.returncode == 0, result.stderr
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_bad_world_file_exits_2_with_file_line_and_no_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nsize: [1.0, -1.0]\nelements:\n  - {kind: volcano, center: [0, 0]}\n")
    for args in (("world", "show", bad), ("run", "braitenberg", "--world", bad, "--steps", "5")):
        result = cli(*args)
        assert result.returncode == 2, result.stderr
        assert "Traceback" not in result.stderr
        assert result.stderr.startswith(f"{bad}:"), result.stderr


def test_an_unknown_world_name_exits_2_listing_the_bundled_worlds():
    result = cli("run", "braitenberg", "--world", "atlantis", "--steps", "5")
    assert result.returncode == 2
    assert "arena" in result.stderr and "city" in result.stderr


def test_gui_without_a_display_is_a_clear_error():
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    result = cli("run", "braitenberg", "--gui", "--steps", "5", env=env)
    assert result.returncode == 2
    assert "display" in result.stderr and "Traceback" not in result.stderr


def test_braitenberg_runs_in_the_city_and_writes_the_simulator_run_directory(tmp_path):
    out = tmp_path / "run"
    result = cli(
        "run",
        "braitenberg",
        "--world",
        "city",
        "--steps",
        "400",
        "--seed",
        "3",
        "--out",
        out,
        "--quiet",
    )
    assert result.returncode == 0, result.stderr
    info = json.loads((out / "run.json").read_text())
    assert info["world"] == "city" and info["status"] == "completed"
    trace = pd.read_parquet(out / "trace.parquet")
    for column in ("supervisor.x", "supervisor.y", "supervisor.contact", "supervisor.danger"):
        assert column in trace
    metrics = pd.read_csv(out / "metrics.csv")
    assert {"contacts", "stuck_steps", "danger_entries", "distance_m"} <= set(metrics)
    assert (out / "plots" / "trajectory.png").is_file()
