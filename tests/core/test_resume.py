"""Checkpoints and ``run --resume`` through the command line, with real signals: a resumed
run equals the uninterrupted one bit for bit, and every bad resume is refused untouched."""

from __future__ import annotations

import hashlib
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from support import ROOT, cli

from appraisal_flow import rundir

STATEFUL = ROOT / "tests" / "graphs" / "valid" / "stateful.yaml"


@pytest.fixture
def graph(tmp_path) -> Path:
    """The stateful graph, copied so a test may change it."""
    path = tmp_path / "stateful.yaml"
    shutil.copy(STATEFUL, path)
    return path


def run(*args) -> subprocess.CompletedProcess:
    return cli("run", *args, "--quiet", "--no-report")


def same_run(a: Path, b: Path) -> None:
    """Two run directories hold the same trace, metrics and final state."""
    assert pd.read_parquet(a / "trace.parquet").equals(pd.read_parquet(b / "trace.parquet"))
    assert pd.read_csv(a / "metrics.csv").equals(pd.read_csv(b / "metrics.csv"))
    state_a, _ = rundir.read_arrays(a / "state.npz")
    state_b, _ = rundir.read_arrays(b / "state.npz")
    assert state_a.keys() == state_b.keys()
    for key in state_a:
        assert np.array_equal(state_a[key], state_b[key]), key


def fingerprint(directory: Path) -> dict[str, str]:
    return {
        str(p.relative_to(directory)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(directory.rglob("*"))
        if p.is_file()
    }


def test_a_shorter_run_resumed_to_more_steps_equals_one_long_run(graph, tmp_path):
    whole, short = tmp_path / "whole", tmp_path / "short"
    assert run(graph, "--steps", 3000, "--seed", 4, "--out", whole).returncode == 0
    assert run(graph, "--steps", 1234, "--seed", 4, "--out", short).returncode == 0
    resumed = run("--resume", short, "--steps", 3000)
    assert resumed.returncode == 0, resumed.stderr
    same_run(whole, short)
    info = json.loads((short / "run.json").read_text())
    assert info["status"] == "completed" and info["steps_done"] == 3000
    assert info["resumed"][0]["from_step"] == 1234


def start(graph: Path | str, out: Path, steps: int, every: int) -> subprocess.Popen:
    command = [sys.executable, "-m", "appraisal_flow", "run", str(graph), "--quiet", "--no-report"]
    command += ["--steps", str(steps), "--checkpoint-every", str(every), "--out", str(out)]
    command += ["--seed", "2"]
    return subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def wait_running(out: Path, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and process.poll() is None:
        if ((rundir.maybe_run(out) or rundir.RunInfo()).steps_done or 0) > 0:
            return
        time.sleep(0.02)


@pytest.mark.parametrize("kill", [signal.SIGTERM, signal.SIGKILL], ids=["sigterm", "sigkill"])
def test_a_run_killed_at_a_random_step_resumes_to_the_uninterrupted_result(graph, tmp_path, kill):
    steps, every = 200_000, 30_000
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    assert run(graph, "--steps", steps, "--seed", 2, "--out", whole).returncode == 0
    process = start(graph, killed, steps, every)
    wait_running(killed, process)
    time.sleep(random.uniform(0.0, 0.4))
    process.send_signal(kill)
    code = process.wait(timeout=60)
    info = rundir.read_run(killed).plain()
    if code == 0:
        pytest.skip("the run ended before the signal came: nothing was interrupted")
    if kill == signal.SIGTERM:
        assert code == 130 and info["status"] == "interrupted"
        assert (killed / "trace.parquet").is_file()  # a whole directory, as far as it ran
    else:
        assert info["status"] == "running"  # killed: the reader tells it by its dead pid
    resumed = run("--resume", killed)
    assert resumed.returncode == 0, resumed.stderr
    same_run(whole, killed)


def test_exp1_killed_at_a_random_step_resumes_to_the_uninterrupted_run(tmp_path):
    """The first model on PyBullet: the robot's pose, contacts, the association matrix and
    the reflex's turn all continue from the checkpoint as if nothing had happened."""
    steps, every = 12_000, 2_500
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    assert run("exp1", "--steps", steps, "--seed", 2, "--out", whole).returncode == 0
    process = start("exp1", killed, steps, every)
    wait_running(killed, process)
    # its first checkpoint is written; the rest takes about half a second on an idle core
    time.sleep(random.uniform(0.0, 0.3))
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=60)
    done = rundir.read_run(killed).plain().get("steps_done", steps)
    if done >= steps:
        pytest.skip("the run ended before the signal came: nothing was interrupted")
    resumed = run("--resume", killed)
    assert resumed.returncode == 0, resumed.stderr
    same_run(whole, killed)


def test_a_run_of_a_whole_number_of_trace_pieces_ends_cleanly(graph, tmp_path):
    from appraisal_flow.run import FLUSH_EVERY

    out = tmp_path / "run"
    result = run(graph, "--steps", 2 * FLUSH_EVERY, "--out", out)
    assert result.returncode == 0, result.stderr
    assert len(pd.read_parquet(out / "trace.parquet")) == 2 * FLUSH_EVERY


def test_checkpoints_land_on_multiples_of_checkpoint_every(graph, tmp_path):
    out = tmp_path / "run"
    assert run(graph, "--steps", 2500, "--checkpoint-every", 1000, "--out", out).returncode == 0
    _, meta = rundir.read_arrays(out / "checkpoint.npz")
    assert meta["step"] == 2500  # the last one is written at the end


def test_resume_of_a_folder_with_no_run_is_refused(tmp_path):
    result = run("--resume", tmp_path)
    assert result.returncode == 2
    assert "holds no run" in result.stderr and "Traceback" not in result.stderr


def test_resume_of_a_completed_run_asked_for_no_more_steps_is_refused(graph, tmp_path):
    out = tmp_path / "run"
    assert run(graph, "--steps", 500, "--out", out).returncode == 0
    before = fingerprint(out)
    result = run("--resume", out, "--steps", 400)
    assert result.returncode == 2 and "already has 500 steps" in result.stderr
    assert fingerprint(out) == before


def test_resume_after_the_graph_file_changed_is_refused(graph, tmp_path):
    out = tmp_path / "run"
    assert run(graph, "--steps", 500, "--out", out).returncode == 0
    graph.write_text(graph.read_text().replace("k: 2.0", "k: 3.0"))
    before = fingerprint(out)
    result = run("--resume", out, "--steps", 900)
    assert result.returncode == 2, result.stderr
    assert f"{graph}: changed since the run" in result.stderr
    assert fingerprint(out) == before


@pytest.mark.parametrize(
    "damage",
    [
        lambda b: b"",
        lambda b: b[: len(b) // 2],
        lambda b: b[:100] + bytes(200) + b[300:],
        lambda b: b"PK\x03\x04 not a zip at all",
    ],
    ids=["empty", "truncated", "corrupted", "garbage"],
)
def test_a_damaged_checkpoint_is_refused_and_nothing_changes(graph, tmp_path, damage):
    out = tmp_path / "run"
    assert run(graph, "--steps", 500, "--out", out).returncode == 0
    path = out / "checkpoint.npz"
    path.write_bytes(damage(path.read_bytes()))
    before = fingerprint(out)
    result = run("--resume", out, "--steps", 900)
    assert result.returncode == 2, result.stderr
    assert str(path) in result.stderr and "Traceback" not in result.stderr
    assert fingerprint(out) == before


def test_a_checkpoint_from_another_graph_is_refused(graph, tmp_path):
    out, other = tmp_path / "run", tmp_path / "other"
    assert run(graph, "--steps", 500, "--out", out).returncode == 0
    assert run("demo", "--steps", 500, "--out", other).returncode == 0
    shutil.copy(other / "checkpoint.npz", out / "checkpoint.npz")
    result = run("--resume", out, "--steps", 900)
    assert result.returncode == 2 and "made with another graph" in result.stderr


def test_resume_of_a_live_run_is_refused(graph, tmp_path):
    out = tmp_path / "run"
    assert run(graph, "--steps", 500, "--out", out).returncode == 0
    info = json.loads((out / "run.json").read_text())
    info.update(status="running", pid=os.getpid(), heartbeat=time.time())
    (out / "run.json").write_text(json.dumps(info))
    result = run("--resume", out, "--steps", 900)
    assert result.returncode == 2 and "still running" in result.stderr


def test_resume_takes_no_graph_or_settings_of_its_own(graph, tmp_path):
    result = run(graph, "--resume", tmp_path, "--seed", 3)
    assert result.returncode == 2 and "drop GRAPH" in result.stderr


def test_a_trace_begun_with_int32_supervisor_columns_merges_with_int64_pieces(tmp_path):
    """Runs begun before the supervisor stored ints as int64 still resume to one trace."""
    trace = rundir.Trace(tmp_path)
    trace.append({"supervisor.zone": np.array([-1, 0], np.int32)}, 0)
    trace.finish()
    trace.append({"supervisor.zone": np.array([1, 2], np.int64)}, 2)
    trace.finish()
    assert trace.read()["supervisor.zone"].tolist() == [-1, 0, 1, 2]
