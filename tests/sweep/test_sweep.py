"""Sweeps on the local executor: outputs, failure isolation, resume, Ctrl-C, bad input."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from appraisal_flow import rundir
from appraisal_flow.core.errors import UserError
from appraisal_flow.sweep.report import write_markdown
from appraisal_flow.sweep.spec import load_sweep, parse_seeds, parse_set_values
from tests.models.test_reproduction import check_golden, goldens
from tests.support import cli

ROOT = Path(__file__).resolve().parents[2]


def status(out: Path, member: str) -> str:
    return json.loads((out / "runs" / member / "run.json").read_text())["status"]


def test_a_sweep_writes_every_members_run_summary_windows_and_band_plots(tmp_path, sweep):
    out = tmp_path / "sw"
    code = sweep(
        "sweep",
        "demo",
        "--seeds",
        "0-1",
        "--set",
        "leak.k=0.5,0.9",
        "--steps",
        200,
        "--workers",
        2,
        "--out",
        out,
        "--quiet",
    )
    assert code == 0
    summary = pd.read_csv(out / "summary.csv")
    assert sorted(summary["member"]) == [
        "leak.k=0.5-s0",
        "leak.k=0.5-s1",
        "leak.k=0.9-s0",
        "leak.k=0.9-s1",
    ]
    assert (summary["status"] == "completed").all() and (summary["steps_done"] == 200).all()
    assert {"leak.k", "seed", "wall_time_s", "steps_per_s", "final_level"} <= set(summary)
    fast = summary[summary["leak.k"] == 0.9]["final_level"]
    slow = summary[summary["leak.k"] == 0.5]["final_level"]
    assert fast.min() > slow.max()  # the override reached the graph
    windows = pd.read_parquet(out / "windows.parquet")
    assert len(windows) == 4 * 20  # window 10, 200 steps
    assert {"member", "variant", "leak.k", "seed", "window", "level"} <= set(windows)
    for member in summary["member"]:
        run = out / "runs" / member
        assert {"run.json", "graph.yaml", "metrics.csv", "trace.parquet", "state.npz"} <= {
            p.name for p in run.iterdir()
        }
    assert (out / "plots" / "level.png").is_file() and (out / "plots" / "full_share.png").is_file()
    definition = json.loads((out / "sweep.json").read_text())
    assert definition["steps"] == 200 and len(definition["members"]) == 4


def test_the_bundled_demo_sweep_file_runs_and_sweep_report_rebuilds_its_outputs(tmp_path, sweep):
    out = tmp_path / "demo"
    assert sweep("sweep", "sweeps/demo", "--out", out, "--quiet") == 0
    before = pd.read_csv(out / "summary.csv")
    assert len(before) == 6  # 2 variants x 3 seeds
    for name in ("summary.csv", "windows.parquet"):
        (out / name).unlink()
    for plot in (out / "plots").iterdir():
        plot.unlink()
    assert sweep("sweep-report", out) == 0
    pd.testing.assert_frame_equal(pd.read_csv(out / "summary.csv"), before)
    assert len(pd.read_parquet(out / "windows.parquet")) == 6 * 30
    assert (out / "plots" / "level.png").is_file()


def test_a_failing_member_is_marked_failed_and_the_others_complete(tmp_path, sweep, noisy):
    out = tmp_path / "sw"
    code = sweep(
        "sweep",
        noisy,
        "--seeds",
        "0-1",
        "--set",
        "boom.fail_at=-1,120",
        "--steps",
        300,
        "--out",
        out,
        "--quiet",
    )
    assert code == 1
    summary = pd.read_csv(out / "summary.csv").set_index("member")
    failed = summary[summary["boom.fail_at"] == 120]
    assert (failed["status"] == "failed").all()
    assert failed["error"].str.contains("block 'boom' failed at step 120").all()
    assert (failed["steps_done"] == 120).all()  # what ran before the failure is kept
    fine = summary[summary["boom.fail_at"] == -1]
    assert (fine["status"] == "completed").all() and (fine["steps_done"] == 300).all()
    windows = pd.read_parquet(out / "windows.parquet")
    assert set(windows["status"]) == {"completed", "failed"}


def test_resume_skips_completed_members_and_redoes_failed_and_interrupted_ones(
    tmp_path, sweep, noisy
):
    out = tmp_path / "sw"
    args = (
        "sweep",
        noisy,
        "--seeds",
        "0-1",
        "--set",
        "boom.fail_at=-1,50",
        "--steps",
        100,
        "--out",
        out,
        "--quiet",
    )
    assert sweep(*args) == 1
    runs = out / "runs"
    done, interrupted = runs / "boom.fail_at=-1-s0", runs / "boom.fail_at=-1-s1"
    info = json.loads((interrupted / "run.json").read_text())
    (interrupted / "run.json").write_text(json.dumps({**info, "status": "interrupted"}))
    stamps = {p.name: (p / "run.json").stat().st_mtime_ns for p in runs.iterdir()}
    time.sleep(0.05)

    assert sweep(*args) == 1  # the failing members fail again
    after = {p.name: (p / "run.json").stat().st_mtime_ns for p in runs.iterdir()}
    assert after[done.name] == stamps[done.name]  # completed: skipped
    assert after[interrupted.name] > stamps[interrupted.name]  # interrupted: redone
    assert status(out, interrupted.name) == "completed"
    assert all(after[n] > stamps[n] for n in ("boom.fail_at=50-s0", "boom.fail_at=50-s1"))

    assert sweep(*args[:-5], "--steps", 120, "--out", out, "--quiet") == 1  # other settings
    assert all(
        status(out, p.name) != "completed"
        or json.loads((p / "run.json").read_text())["steps"] == 120
        for p in runs.iterdir()
    )


def test_a_member_whose_worker_process_dies_is_retried_without_a_traceback(
    tmp_path, sweep, noisy, capfd
):
    out, flag = tmp_path / "sw", tmp_path / "crashed-once"
    code = sweep(
        "sweep",
        noisy,
        "--seeds",
        "0-1",
        "--set",
        "boom.fail_at=40",
        "--set",
        f"boom.crash_flag={flag}",
        "--steps",
        80,
        "--out",
        out,
        "--quiet",
    )
    assert code == 0 and flag.exists()
    assert (pd.read_csv(out / "summary.csv")["status"] == "completed").all()
    assert "Traceback" not in capfd.readouterr().err  # nor from the pool, nor its helpers


def test_ctrl_c_keeps_finished_members_writes_the_summary_and_the_sweep_resumes(
    tmp_path, sweep, noisy, env
):
    out = tmp_path / "sw"
    args = (
        "sweep",
        noisy,
        "--seeds",
        "0-3",
        "--set",
        "boom.sleep_s=0.002",
        "--steps",
        600,
        "--workers",
        2,
        "--out",
        out,
        "--quiet",
    )
    process = subprocess.Popen(
        [sys.executable, "-m", "appraisal_flow", *map(str, args)],
        cwd=ROOT,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not any(
        '"completed"' in p.read_text() for p in out.glob("runs/*/run.json")
    ):
        time.sleep(0.1)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr  # interrupted, as every command
    assert "Traceback" not in stderr
    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 4
    finished = summary[summary["status"] == "completed"]["member"].tolist()
    assert finished and set(summary["status"]) <= {"completed", "interrupted", "pending"}
    stamps = {m: (out / "runs" / m / "run.json").stat().st_mtime_ns for m in finished}

    assert sweep(*args) == 0
    assert (pd.read_csv(out / "summary.csv")["status"] == "completed").all()
    assert {m: (out / "runs" / m / "run.json").stat().st_mtime_ns for m in finished} == stamps


def test_a_killed_sweep_resumes_its_members_from_their_checkpoints_bit_for_bit(
    tmp_path, sweep, noisy, env
):
    whole, killed = tmp_path / "whole", tmp_path / "killed"
    common = ("--seeds", "0-1", "--set", "boom.sleep_s=0.0004", "--steps", 4000)
    common += ("--checkpoint-every", 500, "--workers", 2, "--quiet")
    assert sweep("sweep", noisy, *common, "--out", whole) == 0
    process = subprocess.Popen(
        [sys.executable, "-m", "appraisal_flow", "sweep", str(noisy), *map(str, common)]
        + ["--out", str(killed)],
        cwd=ROOT,
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while (
        time.monotonic() < deadline
        and not all(
            json.loads(p.read_text()).get("steps_done", 0) >= 1000
            for p in [killed / "runs" / f"boom.sleep_s=0.0004-s{s}" / "run.json" for s in (0, 1)]
            if p.exists()
        )
        or len(list(killed.glob("runs/*/run.json"))) < 2
    ):
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)  # the sweep and its workers die on the spot
    process.wait(timeout=30)
    assert sweep("sweep", noisy, *common, "--out", killed) == 0
    for seed in (0, 1):
        member = f"boom.sleep_s=0.0004-s{seed}"
        a, b = whole / "runs" / member, killed / "runs" / member
        info = json.loads((b / "run.json").read_text())
        assert info["resumed"][0]["from_step"] >= 1000  # not from step 0
        assert pd.read_parquet(a / "trace.parquet").equals(pd.read_parquet(b / "trace.parquet"))
        assert pd.read_csv(a / "metrics.csv").equals(pd.read_csv(b / "metrics.csv"))


# -- bad input -------------------------------------------------------------------------------

BAD_FILES = {
    "unknown_key": ("graph: demo\nsteps: 10\nseeds: 0-1\nsteeps: 3\n", 4, "unknown key 'steeps'"),
    "steps_zero": ("graph: demo\nsteps: 0\nseeds: 0-1\n", 2, "steps"),
    "bad_seeds": ("graph: demo\nsteps: 10\nseeds: a-b\n", 3, "seeds"),
    "grid_not_list": ("graph: demo\nsteps: 10\nseeds: 0\ngrid:\n  leak.k: 0.5\n", 5, "grid.leak.k"),
    "no_graph": ("graph: nowhere\nsteps: 10\nseeds: 0\n", 1, "nowhere"),
    "unknown_block": ("graph: demo\nsteps: 10\nseeds: 0\ngrid:\n  leek.k: [1.0]\n", 5, "leek"),
    "bad_param": (
        "graph: demo\nsteps: 10\nseeds: 0\nvariants:\n  - name: a\n    set: {leak.k: fast}\n",
        6,
        "k",
    ),
    "variant_twice": (
        "graph: demo\nsteps: 10\nseeds: 0\nvariants:\n  - {name: a}\n  - {name: a}\n",
        6,
        "used twice",
    ),
    "unknown_reference": (
        "graph: demo\nsteps: 10\nseeds: 0\nreference: c\nvariants:\n  - {name: a}\n",
        4,
        "reference 'c' is not a variant",
    ),
    "unknown_variant_graph": (
        "graph: demo\nsteps: 10\nseeds: 0\nvariants:\n  - {name: a, graph: nope}\n",
        5,
        "nope",
    ),
    "robot_key_unknown": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set: {ir.rayz: 3}\n",
        5,
        "unknown key 'ir.rayz' (known: ",
    ),
    "robot_key_into_a_value": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set: {ir.range_mm.x: 3}\n",
        5,
        "ir.range_mm is a value",
    ),
    "robot_value_of_the_wrong_type": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set:\n"
        "      ir.height_mm: 5\n      ir.rays_per_sensor: many\n",
        7,
        "ir.rays_per_sensor: Input should be a valid integer",
    ),
    "robot_value_out_of_range": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set: {ir.aperture_deg: 500}\n",
        5,
        "ir.aperture_deg: Input should be less than or equal to 120",
    ),
    "robot_list_index_beyond_it": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set: {ir.sensors.8.x_mm: 1}\n",
        5,
        "ir.sensors is a list of 8",
    ),
    "robot_list_index_int_refuses": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n"
        "    robot_set: {ir.sensors.\u00b2.x_mm: 1}\n",
        5,
        "'\u00b2' is not an index of it",
    ),
    "robot_set_not_a_mapping": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set: [ir.height_mm]\n",
        5,
        "robot_set",
    ),
}


@pytest.mark.parametrize("name", BAD_FILES)
def test_a_bad_sweep_file_is_reported_at_its_line_with_exit_2(tmp_path, sweep, capsys, name):
    text, line, words = BAD_FILES[name]
    path = tmp_path / f"{name}.yaml"
    path.write_text(text)
    assert sweep("sweep", path, "--out", tmp_path / "out", "--quiet") == 2
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith(f"{path}:{line}:"), first
    assert words in first
    assert not (tmp_path / "out").exists()


# a bad value written well right of its key: each error at the key's line and column
KEYED_VALUES = {
    "graph": ("graph:      nowhere.yaml\nsteps: 10\nseeds: 0\n", (1, 1), "file not found"),
    "world": ("graph: demo\nsteps: 10\nseeds: 0\nworld:      nowhere\n", (4, 1), "no world file"),
    "robot": (
        "graph: demo\nsteps: 10\nseeds: 0\nrobot:      nope.yaml\n",
        (4, 1),
        "file not found",
    ),
    "reference": ("graph: demo\nsteps: 10\nseeds: 0\nreference:  zz\n", (4, 1), "is not a variant"),
    "grid": ("graph: demo\nsteps: 10\ngrid:\n  leak.k:     [0.5, abc]\n", (4, 3), "param 'k'"),
    "variant_set": (
        "graph: demo\nsteps: 10\nvariants:\n  - name: a\n    set: {leak.k:   abc}\n",
        (5, 11),
        "param 'k'",
    ),
    "variant_graph": (
        "graph: demo\nsteps: 10\nvariants:\n  - name: a\n    graph:    none.yaml\n",
        (5, 5),
        "file not found",
    ),
    "robot_set": (
        "graph: exp1\nsteps: 10\nvariants:\n  - name: a\n    robot_set:\n"
        "      ir.height_mm:     many\n",
        (6, 7),
        "ir.height_mm: Input should be a valid number",
    ),
}


@pytest.mark.parametrize("key", KEYED_VALUES)
def test_a_bad_value_in_a_sweep_file_is_reported_at_its_keys_line_and_column(
    tmp_path, sweep, capsys, key
):
    """Some said the value's column, others (steps, seeds) the key's."""
    text, (line, col), words = KEYED_VALUES[key]
    path = tmp_path / f"{key}.yaml"
    path.write_text(text)
    assert sweep("sweep", path, "--out", tmp_path / "out", "--quiet") == 2
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith(f"{path}:{line}:{col}: "), first
    assert words in first


@pytest.mark.parametrize(
    "args, words",
    [
        (["--set", "leak.k"], "expected block.param=value"),
        (["--set", "leak.k=0.5,"], "an empty value"),
        (["--set", "nope.k=1"], "no block 'nope'"),
        (["--set", "leak.k=fast,0.5"], "leak"),
        (["--set", "leak.k=[1"], "cannot read"),
        (["--seeds", "x"], "--seeds"),
        (["--steps", "0"], "--steps"),
        (["--workers", "0"], "--workers"),
        (["--address", "auto"], "--executor ray"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(tmp_path, sweep, capsys, args, words):
    assert sweep("sweep", "demo", *args, "--out", tmp_path / "out", "--quiet") == 2
    err = capsys.readouterr().err
    assert err.startswith("<command line>") and words in err
    assert not (tmp_path / "out").exists()


def test_bad_input_through_the_command_line_prints_no_traceback(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("graph: demo\nsteps: ten\nseeds: 0\n")
    result = cli("sweep", path, "--out", tmp_path / "out")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith(f"{path}:2:1: steps")
    result = cli("sweep", "demo", "--set", "leak.k=fast", "--out", tmp_path / "out")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith("<command line>")


# -- values --------------------------------------------------------------------------------


def test_commas_split_set_values_but_a_yaml_list_stays_one_value():
    grid = parse_set_values(["a.k=1,2.5,x", "b.v=[1,2],[3, 4]", "c.m={p: 1, q: 2}"])
    assert grid == {"a.k": [1, 2.5, "x"], "b.v": [[1, 2], [3, 4]], "c.m": [{"p": 1, "q": 2}]}
    with pytest.raises(UserError):
        parse_set_values(["a.k=1", "a.k=2"])


def test_seeds_read_as_ranges_lists_or_one_seed():
    assert parse_seeds("0-9") == list(range(10))
    assert parse_seeds("0-2,7") == [0, 1, 2, 7]
    assert parse_seeds([4, 1]) == [4, 1] and parse_seeds(3) == [3]
    for bad in ("9-", [-1], "1,1", [], True):
        with pytest.raises(ValueError):
            parse_seeds(bad)


def test_grid_and_variants_combine_into_readable_stable_member_ids(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "graph: demo\nsteps: 10\nseeds: [0, 5]\n"
        "variants:\n  - {name: weak, set: {drive.value: 0.5}}\n  - {name: strong}\n"
        "grid:\n  leak.k: [0.5, 0.9]\n  full.level: [0.5]\n"
    )
    members = load_sweep(path).members()
    assert len(members) == 2 * 2 * 2
    assert members[0].id == "weak,leak.k=0.5,full.level=0.5-s0"
    assert members[0].overrides == {"drive.value": 0.5, "leak.k": 0.5, "full.level": 0.5}
    assert [m.id for m in load_sweep(path).members()] == [m.id for m in members]


def test_a_learning_window_longer_than_the_members_is_refused_before_any_runs(
    tmp_path, sweep, capsys
):
    path = tmp_path / "short.yaml"
    path.write_text("graph: exp2\nsteps: 100\nseeds: 0\n")
    assert sweep("sweep", path, "--out", tmp_path / "out", "--quiet") == 2
    first = capsys.readouterr().err.splitlines()[0]
    assert "exp2_schemes.yaml:" in first and "window 150 is not shorter than the run" in first
    assert not (tmp_path / "out").exists()


def test_the_bundled_exp2_sweep_compares_every_variant_with_the_ablation_run_second():
    from appraisal_flow.sweep.spec import resolve_target

    sweep = load_sweep(resolve_target("sweeps/exp2"))
    assert sweep.seeds == list(range(10)) and sweep.reference == "exp2-no-schemes"
    graphs = [sweep.graph_of(v).name for v in sweep.variants]
    assert graphs == [
        "exp2_schemes.yaml",
        "exp2_appraisal.yaml",
        "exp2_tuned.yaml",
    ]
    readings = load_sweep(resolve_target("sweeps/exp2_readings"))
    assert readings.reference == "exp2"
    assert [readings.graph_of(v).name for v in readings.variants] == [
        "exp2_schemes.yaml", "exp2_teaches.yaml", "exp2_kept_on_normal.yaml",
        "exp2_body_while_waiting.yaml", "exp2_no_hold.yaml", "exp2_no_fading.yaml",
        "exp2_no_ground.yaml", "exp2_second_to_focus.yaml",
    ]  # fmt: skip


def test_a_variant_sweep_page_compares_the_variants_with_the_reference(tmp_path, sweep):
    from appraisal_flow.sweep.report import write_markdown

    path = tmp_path / "two.yaml"
    path.write_text(
        "graph: demo\nsteps: 300\nseeds: 0-1\nreference: slow\nvariants:\n"
        "  - {name: slow, set: {leak.k: 0.9}}\n  - {name: fast, set: {leak.k: 0.5}}\n"
    )
    out = tmp_path / "out"
    assert sweep("sweep", path, "--out", out, "--quiet", "--workers", "1") == 0
    part = write_markdown(out, tmp_path / "page.md", golden_steps=100, allow_dirty=True)
    table = part.split("as a share of `slow`'s mean:", 1)[1].split("Per member", 1)[0]
    rows = [r for r in table.splitlines() if r.startswith(("| slow", "| fast"))]
    assert [r.split("|")[1].strip() for r in rows] == ["slow", "fast"]
    assert "%)" in rows[1] and "%)" not in rows[0]  # shares of the reference, not of itself
    [(command, _)] = goldens(tmp_path / "page.md")
    assert command["steps"] == 100
    write_markdown(out, tmp_path / "page.md", golden_steps=100_000, allow_dirty=True)  # > run
    [(command, table)] = goldens(tmp_path / "page.md")
    assert command["steps"] == 300 and max(table) < 300
    assert re.search(r"--window \d+ --set leak.k=0.9`", (tmp_path / "page.md").read_text())


# -- a page's figures: obstacles near, and code from clean commits --------------------------------


@pytest.fixture(scope="module")
def avoiders(tmp_path_factory) -> Path:
    """A finished sweep on the simulator: two variants of the Braitenberg avoider, one seed
    each, ``slow`` the reference. Tests change copies of it."""
    from appraisal_flow.cli import main

    folder = tmp_path_factory.mktemp("avoiders")
    path = folder / "avoiders.yaml"
    path.write_text(
        "graph: braitenberg\nsteps: 200\nseeds: 0\nreference: slow\nvariants:\n"
        "  - {name: slow, set: {vehicle.forward_speed: 5}}\n  - {name: fast}\n"
    )
    out = folder / "out"
    assert main(["sweep", str(path), "--out", str(out), "--quiet", "--workers", "1"]) == 0
    return out


def copy_of(sweep_dir: Path, tmp_path: Path, commits: dict[str, str | None]) -> Path:
    """A copy of the sweep whose members' run.json name these commits (None: none)."""
    import shutil

    out = tmp_path / sweep_dir.name
    shutil.copytree(sweep_dir, out)
    for member, commit in commits.items():
        path = out / "runs" / member / "run.json"
        info = json.loads(path.read_text())
        info["versions"].pop("commit", None)
        if commit is not None:
            info["versions"]["commit"] = commit
        path.write_text(json.dumps(info))
    (out / "summary.csv").unlink()
    return out


def head() -> str:
    commit = rundir.provenance._git("rev-parse", "--short=12", "HEAD")
    if commit is None:
        pytest.skip("the package does not run from a git checkout")
    return commit


def test_a_page_reads_obstacles_near_against_the_free_floor_for_each_variant(avoiders, tmp_path):
    out = copy_of(avoiders, tmp_path, {"slow-s0": head(), "fast-s0": head()})
    part = write_markdown(out, tmp_path / "page.md", golden_steps=50)
    table = part.split("as a share of `slow`'s mean:", 1)[1].split("*obstacles near*", 1)[0]
    header, _, slow, fast = [r for r in table.splitlines() if r.startswith("|")]
    assert header.endswith("| obstacles near |")
    means = {}
    for variant, row in (("slow", slow), ("fast", fast)):
        info = json.loads((out / "runs" / f"{variant}-s0" / "run.json").read_text())
        windows = pd.read_csv(out / "runs" / f"{variant}-s0" / "metrics.csv")
        last_quarter = windows[windows["step_start"] >= 150]  # of 200 steps
        means[variant] = last_quarter["obstacles_near"].mean()
        assert row.split("|")[-2].strip().startswith(f"{means[variant]:.2f} ± 0.00")
    uniform = info["metrics"]["obstacles_uniform"]
    assert info["metrics"]["obstacle_radius"] == 0.15
    note = part.split("*obstacles near*", 1)[1].split("\n", 1)[0]
    assert "within 0.15 m of the robot's centre" in note
    assert f"has {uniform:.2f} on `arena`" in note
    assert f"`slow` {means['slow']:.2f} ({means['slow'] / uniform:.0%})" in note
    assert f"`fast` {means['fast']:.2f} ({means['fast'] / uniform:.0%})" in note
    assert "obstacles_near" in part.split("<!-- golden", 1)[1]  # the golden run states it too
    assert "Not from clean commits" not in part


def not_an_ancestor() -> str:
    """A commit of the repository that is not in HEAD's history (another branch's)."""
    found = rundir.provenance._git("rev-list", "--all", "--not", "HEAD", "--max-count=1")
    if not found:
        pytest.skip("every commit of this repository is in HEAD's history")
    return found[:12]


@pytest.mark.parametrize(
    ("commit", "why"),
    [
        (lambda: f"{head()}+dirty", "with uncommitted changes"),
        (lambda: None, "names no commit"),
        (lambda: "0123456789ab", "which is not a commit of the repository at"),
        (lambda: "--output=x", "which is not a commit id"),
        (not_an_ancestor, "which is not in the history of"),
    ],
    ids=["dirty", "missing", "unknown", "not-an-id", "not-in-history"],
)
def test_sweep_report_refuses_a_page_from_uncommitted_or_unknown_code_writing_nothing(
    avoiders, tmp_path, capsys, commit, why
):
    from appraisal_flow.cli import main

    out = copy_of(avoiders, tmp_path, {"slow-s0": head(), "fast-s0": commit()})
    page = tmp_path / "page.md"
    assert main(["sweep-report", str(out), "--markdown", str(page)]) == 2
    [line] = capsys.readouterr().err.splitlines()
    assert line.startswith(f"{out / 'runs' / 'fast-s0' / 'run.json'}: versions.commit: ")
    assert why in line and "--allow-dirty" in line and "Traceback" not in line
    assert not page.exists() and not (out / "summary.csv").exists()  # nothing written


def test_allow_dirty_writes_the_page_saying_which_members_and_commits(avoiders, tmp_path):
    from appraisal_flow.cli import main

    dirty = f"{head()}+dirty"
    out = copy_of(avoiders, tmp_path, {"slow-s0": head(), "fast-s0": dirty})
    page = tmp_path / "page.md"
    args = ["sweep-report", str(out), "--markdown", str(page), "--allow-dirty"]
    assert main(args) == 0
    [note] = [line for line in page.read_text().splitlines() if "Not from clean" in line]
    assert note == (
        "**Not from clean commits on main** (written with `--allow-dirty`): 1 member(s) ran "
        f"on commit {head()} with uncommitted changes (fast-s0)."
    )


def test_allow_dirty_goes_with_a_page_and_with_sweep_report_only(avoiders, tmp_path, capsys):
    from appraisal_flow.cli import main

    out = copy_of(avoiders, tmp_path, {})
    assert main(["sweep-report", str(out), "--allow-dirty"]) == 2
    err = capsys.readouterr().err
    assert "--allow-dirty goes with --markdown PAGE" in err
    assert not (out / "summary.csv").exists()
    for command in (["run", "demo", "--steps", "5"], ["sweep", "demo"], ["report", str(out)]):
        result = cli(*command, "--allow-dirty", "--out", tmp_path / "x")
        assert result.returncode == 2 and "Traceback" not in result.stderr
        assert "unrecognized arguments: --allow-dirty" in result.stderr
        assert not (tmp_path / "x").exists()


def test_the_bundled_fig3_sweep_is_the_first_model_at_threshold_50_over_10_seeds():
    from appraisal_flow.sweep.spec import resolve_target

    sweep = load_sweep(resolve_target("sweeps/fig3"))
    assert sweep.graph.name == "exp1_reflex_association.yaml"
    assert sweep.steps == 1_000_000 and sweep.seeds == list(range(10))
    assert [v.overrides["matrix.threshold"] for v in sweep.variants] == [50]


# -- the pool: no stray output, no orphaned workers ---------------------------------------------


def children_of(pid: int) -> list[int]:
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rpartition(")")[2].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0]
    except OSError:
        return True
    return state == "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_workers_leave_when_the_sweep_is_killed_and_their_members_resume(tmp_path, noisy, env):
    out = tmp_path / "sw"
    args = ["sweep", str(noisy), "--seeds", "0-1", "--set", "boom.sleep_s=0.005",
            "--steps", "800", "--checkpoint-every", "100", "--workers", "2",
            "--out", str(out), "--quiet"]  # fmt: skip
    process = subprocess.Popen(
        [sys.executable, "-m", "appraisal_flow", *args], cwd=ROOT, env=env,
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    member = out / "runs" / "boom.sleep_s=0.005-s{}"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not all(
        ((rundir.maybe_run(Path(str(member).format(s))) or rundir.RunInfo()).steps_done or 0) >= 100
        for s in (0, 1)
    ):
        time.sleep(0.1)
    workers = children_of(process.pid)
    assert workers, "no worker processes"
    process.kill()  # SIGKILL: the sweep cannot tell its workers anything
    process.wait()
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not all(gone(pid) for pid in workers):
        time.sleep(0.2)
    assert all(gone(pid) for pid in workers), "workers outlived the sweep"
    for seed in (0, 1):
        info = rundir.read_run(Path(str(member).format(seed))).plain()
        assert info["status"] == "interrupted", info  # told, not left running
    resumed = subprocess.run(
        [sys.executable, "-m", "appraisal_flow", *args], cwd=ROOT, env=env,
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert resumed.returncode == 0, resumed.stderr
    assert "from their checkpoints" in resumed.stdout


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_killing_a_worker_and_the_pools_helper_prints_no_traceback(tmp_path, noisy, env):
    out = tmp_path / "sw"
    process = subprocess.Popen(
        [sys.executable, "-m", "appraisal_flow", "sweep", str(noisy), "--seeds", "0-2",
         "--set", "boom.sleep_s=0.005", "--steps", "600", "--workers", "2",
         "--out", str(out), "--quiet"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not list(out.glob("runs/*/checkpoint.npz")):
        time.sleep(0.1)
    time.sleep(0.5)
    helpers = children_of(process.pid)
    tracker = [p for p in helpers if b"resource_tracker" in Path(f"/proc/{p}/cmdline").read_bytes()]
    worker = [p for p in helpers if p not in tracker]
    assert tracker and worker
    for pid in (tracker[0], worker[0]):
        os.kill(pid, signal.SIGKILL)
        time.sleep(0.5)
    _, stderr = process.communicate(timeout=300)
    assert process.returncode == 0, stderr
    assert "Traceback" not in stderr and "Warning" not in stderr, stderr


def test_the_member_table_says_from_when_a_member_stayed_trapped():
    from appraisal_flow.sweep.report import _member_table, _trapped

    metrics = {
        "columns": {
            "hits": {"of": "hits.onset", "agg": "sum"},
            "stuck_steps": {"of": "supervisor.stuck", "agg": "sum", "trapped": True},
        }
    }
    windows = pd.DataFrame(
        {
            "member": "m0",
            "window": range(4),
            "step_start": [0, 100, 200, 300],
            "hits": [5, 4, 3, 2],
            "stuck_steps": [0, 50, 95, 100],  # trapped (90 % of a window) from step 200 on
        }
    )
    summary = pd.DataFrame({"member": ["m0"], "status": ["completed"]})
    members = [{"id": "m0", "seed": 0}]
    table = _member_table(summary, windows, members, "hits", 2, 100, _trapped(metrics))
    head, _, row = table.splitlines()
    assert head.endswith("| ratio | stuck steps for good from |")
    assert row == "| m0 | 0 | completed | 4.5 | 2.5 | 0.56 | 200 |"


def test_a_variants_robot_set_makes_each_member_run_on_its_own_robot_file(tmp_path, sweep):
    path = tmp_path / "beams.yaml"
    path.write_text(
        "graph: exp1-no-signal\nsteps: 100\nseeds: 0\nvariants:\n"
        "  - name: wide\n    robot_set: {ir.rays_per_sensor: 5, ir.aperture_deg: 60}\n"
        "  - name: one\n"
    )
    out = tmp_path / "out"
    assert sweep("sweep", path, "--out", out, "--quiet", "--workers", 1) == 0
    wide, one = out / "runs" / "wide-s0", out / "runs" / "one-s0"
    info = rundir.read_run(wide)
    assert info.robot == str((wide / "robot.yaml").resolve())
    assert info.robot_set == {"ir.rays_per_sensor": 5, "ir.aperture_deg": 60}
    assert rundir.read_member(wide).robot_set == info.robot_set
    assert "rays_per_sensor: 5" in (wide / "robot.yaml").read_text()
    assert not (one / "robot.yaml").exists() and rundir.read_run(one).robot_set == {}
    # the page's golden member (the first: wide) runs again on the robot file it states
    write_markdown(out, tmp_path / "page.md", golden_steps=50, allow_dirty=True)
    [(command, table)] = goldens(tmp_path / "page.md")
    assert command["robot_set"] == info.robot_set and len(table) == 5
    check_golden(command, table, tmp_path)
    # run again: completed members are kept; a changed robot_set runs its members again
    written = {run: (run / "run.json").stat().st_mtime_ns for run in (wide, one)}
    assert sweep("sweep", path, "--out", out, "--quiet", "--workers", 1) == 0
    assert {run: (run / "run.json").stat().st_mtime_ns for run in (wide, one)} == written
    path.write_text(path.read_text().replace("rays_per_sensor: 5", "rays_per_sensor: 3"))
    assert sweep("sweep", path, "--out", out, "--quiet", "--workers", 1) == 0
    assert rundir.read_run(wide).robot_set["ir.rays_per_sensor"] == 3
    assert "rays_per_sensor: 3" in (wide / "robot.yaml").read_text()
    assert (one / "run.json").stat().st_mtime_ns == written[one]


def test_a_sweep_says_the_steps_it_will_run_before_it_starts(tmp_path, sweep, capsys):
    code = sweep("sweep", "demo", "--seeds", "0-1", "--steps", 20, "--out", tmp_path, "--quiet")
    assert code == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert "2 members (1 variant(s) x 2 seed(s)) x 20 steps = 40 steps," in first


def test_the_progress_counts_each_members_own_steps_per_second_and_members_per_minute():
    """The bar read 667 steps/s while each member stepped 5-7k: it divided the ended
    members' steps by the sweep's time, start-ups, writing and running members included."""
    from appraisal_flow.sweep.execute import Tally

    tally = Tally(total=4, start=time.perf_counter() - 120)
    tally.finished({"member": "a", "status": "completed", "steps_per_s": 5000.0})
    tally.finished({"member": "b", "status": "failed", "steps_per_s": 7000.0})
    tally.finished({"member": "c", "status": "cancelled", "steps_per_s": None})  # never ran
    tally.finished({"member": "d", "status": "failed", "steps_per_s": None})  # never stepped
    assert (tally.done, tally.failed) == (3, 2)
    assert tally.member_rate == 6000.0
    assert 1.49 < tally.per_minute <= 1.5  # 3 members in two minutes


def test_a_member_tells_the_sweep_its_steps_per_second_as_its_run_json_has_them(tmp_path):
    from appraisal_flow.core.files import resolve
    from appraisal_flow.sweep.execute import Task, run_member

    task = Task("m-s0", str(resolve("demo", "graph")), {}, 0, 50, None, str(tmp_path / "m"))
    result = run_member(task)
    assert result["status"] == "completed"
    info = json.loads((tmp_path / "m" / "run.json").read_text())
    assert result["steps_per_s"] == info["steps_per_s"] > 0
