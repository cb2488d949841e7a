"""``appraisal-flow compare``: a person's drive, model runs and a sweep in one table of the
same measures per simulated minute, counted from the supervisor's columns; bad input is a
refusal naming the folder, never a traceback."""

from __future__ import annotations

import json
import os
import shutil
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, note, settings
from hypothesis import strategies as st

from appraisal_flow import rundir
from appraisal_flow.cli import main
from appraisal_flow.compare import compare
from tests.drives import make_drive
from tests.fuzz import rundirs as rd

STEPS = 300


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    """A person's drive, the model alone, two drives straight ahead (two lengths), a sweep
    of the model (two variants, two seeds each) and a run of a graph without a simulator."""
    root = tmp_path_factory.mktemp("compare")
    made = {"drive": make_drive(root / "alice", STEPS)}
    made["model"] = rd.make_run(root / "model", STEPS, 0, graph="braitenberg")
    for name, steps in (("ahead", 100), ("short", 50)):  # straight ahead all along
        made[name] = make_drive(root / name, steps, shadow=False, report=name == "ahead")
    code, err = rd.command(
        "sweep", "braitenberg", "--seeds", "0-1", "--steps", 200, "--workers", 1,
        "--set", "vehicle.forward_speed=5,10", "--out", root / "sweep", "--quiet",
        limit=rd.SETUP_S,
    )  # fmt: skip
    assert code == 0, err
    made["sweep"] = root / "sweep"
    made["no_sim"] = rd.make_run(root / "no_sim", 200)
    return made


def table_of(*paths: Path) -> list[dict[str, str]]:
    headings, rows = compare(list(paths))
    return [dict(zip(headings, row, strict=True)) for row in rows]


def per_minute(run: Path, column: str) -> float:
    """A supervisor column's sum over the run, per minute of simulated time."""
    values = rundir.Trace(run).read([column])[column]
    return float(np.sum(values)) / (len(values) * rundir.read_run(run).dt / 60)


def test_a_drive_a_model_run_and_a_sweep_give_one_row_each_and_one_per_variant(runs):
    rows = table_of(runs["drive"], runs["model"], runs["sweep"])
    drive, model, *variants = rows
    assert (drive["driver"], drive["view"], drive["runs"]) == ("person", "robot", "1")
    assert (model["driver"], model["view"]) == ("braitenberg", "-")
    assert [v["run"] for v in variants] == [
        f"{runs['sweep']}: vehicle.forward_speed=5",
        f"{runs['sweep']}: vehicle.forward_speed=10",
    ]
    assert all(v["runs"] == "2" and "±" in v["distance m/min"] for v in variants)
    slow, fast = (float(v["distance m/min"].split(" ± ")[0]) for v in variants)
    assert fast > 1.5 * slow  # the faster vehicle covers more ground per minute


def test_the_measures_are_the_supervisors_counts_per_simulated_minute(runs):
    drive = runs["drive"]
    (row,) = table_of(drive)
    assert float(row["minutes"]) == pytest.approx(STEPS * 0.032 / 60, abs=0.005)
    contacts = per_minute(drive, "supervisor.contact_onset")
    assert contacts > 0  # the drive runs into the arena's wall
    assert float(row["contacts /min"]) == pytest.approx(contacts, abs=0.005)
    assert float(row["wall contacts /min"]) == pytest.approx(contacts, abs=0.005)
    distance = per_minute(drive, "supervisor.distance")
    assert float(row["distance m/min"]) == pytest.approx(distance, abs=0.005)
    stuck_s = per_minute(drive, "supervisor.stuck") * 0.032
    assert stuck_s > 0 and float(row["stuck s/min"]) == pytest.approx(stuck_s, abs=0.005)


def test_runs_of_different_lengths_compare_per_minute(runs):
    long, short = table_of(runs["ahead"], runs["short"])
    assert float(long["minutes"]) == pytest.approx(2 * float(short["minutes"]), abs=0.01)
    # both go ahead at one speed all along: the same distance per minute
    assert float(long["distance m/min"]) == pytest.approx(float(short["distance m/min"]), 0.01)
    assert float(long["distance m/min"]) > 4


def test_the_markdown_file_holds_the_table_printed(runs, tmp_path, capsys):
    page = tmp_path / "study.md"
    assert main(["compare", str(runs["drive"]), str(runs["model"]), "--markdown", str(page)]) == 0
    printed = capsys.readouterr().out
    lines = page.read_text().splitlines()
    assert lines[0].startswith("| run | driver | view | runs | minutes | contacts /min |")
    assert lines[1].startswith("|---|")
    assert lines[2].startswith(f"| {runs['drive']} | person | robot | 1 |")
    assert "person" in printed and "braitenberg" in printed and "stuck s/min" in printed


def test_the_explorer_of_a_drive_shows_the_shadow_and_a_models_does_not(runs, tmp_path):
    from appraisal_flow.reports.explorer import write_run_report

    drive = (runs["drive"] / "report.html").read_text()
    assert "a person, seeing what the robot senses" in drive
    assert "shadow_left" in drive and "shadow_right" in drive
    model = write_run_report(runs["model"], out=tmp_path / "model.html").read_text()
    assert "own blocks drove the motors" in model
    assert "shadow_left" not in model
    plain = (runs["ahead"] / "report.html").read_text()  # a drive without a shadow
    assert "a person" in plain and "shadow_left" not in plain


def test_a_shadow_whose_commands_were_not_recorded_gets_no_figures(runs, tmp_path):
    from appraisal_flow.reports.explorer import write_run_report

    directory = tmp_path / "run"
    shutil.copytree(runs["drive"], directory)
    info = json.loads((directory / "run.json").read_text())
    info["driver"]["shadow"]["left"] = "decision.left"  # a port the trace does not hold
    (directory / "run.json").write_text(json.dumps(info))
    page = write_run_report(directory, out=tmp_path / "page.html").read_text()
    assert "in the shadow on the same readings" in page and "shadow_left" not in page


def running(directory: Path, outside: Path) -> None:
    """run.json says running, with this live process's pid and a fresh heartbeat."""
    info = json.loads((directory / "run.json").read_text())
    info.update(status="running", pid=os.getpid(), heartbeat=time.time())
    (directory / "run.json").write_text(json.dumps(info))


@pytest.mark.parametrize(
    "damage, words",
    [
        (running, "still running"),
        (rd.write("run.json", "{not json"), "run.json"),
        (rd.set_key("run.json", "dt", "fast"), "run.json"),
        (rd.remove("run.json"), "holds no run"),
        (rd.remove("trace.parquet"), "no trace"),
        (rd.cut("trace.parquet", 0.5), "trace"),
        (rd.fifo("trace.parquet"), "trace.parquet"),
        (rd.link("run.json", "outside/victim.txt"), "link"),
        (rd.trace_rows(10), "truncated"),
        (rd.edit_json("run.json", lambda info: info["labels"].clear()), "contact kinds"),
        (rd.set_key("run.json", "driver", {"kind": "robot"}), "run.json"),
    ],
)
def test_a_damaged_run_is_refused_naming_it(runs, tmp_path, damage, words):
    directory = tmp_path / "run"
    shutil.copytree(runs["drive"], directory, symlinks=True)
    outside = rd.make_outside(tmp_path)
    damage(directory, outside)
    code, err = rd.check(["compare", directory, runs["model"]], directory, outside)
    assert code == 2 and words in err, err


def test_a_folder_that_holds_no_run_and_a_run_without_a_simulator_are_refused_at_once(
    runs, tmp_path
):
    empty = tmp_path / "empty"
    empty.mkdir()
    code, err = rd.command("compare", empty, runs["no_sim"], tmp_path / "absent", runs["model"])
    assert code == 2 and "Traceback" not in err
    assert f"{empty}: holds no run" in err
    assert f"{runs['no_sim']}: the trace has no column supervisor." in err
    assert f"{tmp_path / 'absent'}: no such folder" in err


def test_a_file_given_for_a_run_is_said_to_be_a_file(runs, tmp_path):
    """A file where a folder was expected said 'no such folder'."""
    given = runs["model"] / "run.json"
    code, err = rd.command("compare", given)
    assert code == 2 and "Traceback" not in err
    assert err.strip() == f"{given}: is a file, not a folder: expected a run's or a sweep's folder"
    code, err = rd.command("report", given)  # report takes a run's folder too
    assert code == 2 and err.strip() == f"{given}: is a file, not a folder: expected a run's folder"


def test_a_folder_of_runs_is_refused_saying_to_give_each_run(runs, tmp_path):
    """docs/compare.md's study/*: the shell names each run; the folder itself is no run."""
    study = tmp_path / "study"
    for name in ("alice", "bob"):
        shutil.copytree(runs["ahead"], study / name, symlinks=True)
    code, err = rd.command("compare", study)
    assert code == 2 and "Traceback" not in err
    assert f"{study}: holds no run but a folder of 2 runs: give each of them" in err
    assert f"({study / '*'}, which the shell spells out as {study / 'alice'} ...)" in err
    code, err = rd.command("compare", study / "alice", study / "bob")
    assert code == 0, err


def test_compare_help_says_what_to_give_for_a_folder_of_runs(capsys):
    assert main(["compare", "--help"]) == 0
    shown = " ".join(capsys.readouterr().out.split())
    assert "A folder of runs (a study: study/alice, study/bob" in shown
    assert "give each run, as the shell does for study/*" in shown


def test_a_sweep_with_a_damaged_member_is_refused_naming_the_member(runs, tmp_path):
    sweep = tmp_path / "sweep"
    shutil.copytree(runs["sweep"], sweep, symlinks=True)
    member = next(p for p in (sweep / "runs").iterdir())
    (member / "trace.parquet").write_bytes(b"PAR1 garbage")
    code, err = rd.check(["compare", sweep], sweep, rd.make_outside(tmp_path))
    assert code == 2 and str(member) in err


def test_damaged_run_and_sweep_directories_are_compared_or_refused_cleanly(runs, tmp_path):
    """Drives, runs and sweeps damaged in one to three ways as the run-directory fuzzer
    damages them: each compared, or refused naming a file of it, nothing changed."""
    from tests.fuzz.test_rundir_fuzz import damage_of

    others = {
        "other_seed": runs["short"],
        "other_params": runs["model"],
        "completed": runs["drive"],
    }
    seen = Counter()
    count = iter(range(10**9))

    @settings(
        max_examples=25,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(st.data())
    def one(data):
        template = data.draw(st.sampled_from(["drive", "model", "sweep"]))
        case = tmp_path / f"case{next(count)}"
        directory = case / template
        shutil.copytree(runs[template], directory, symlinks=True)
        outside = rd.make_outside(case)
        for _ in range(data.draw(st.integers(1, 3))):
            what, damage = data.draw(damage_of(directory, others))
            note(what)
            damage(directory, outside)
        code, _ = rd.check(["compare", directory], directory, outside)
        seen[code] += 1
        shutil.rmtree(case, ignore_errors=True)

    one()
    assert seen[0] and seen[2], seen


def test_bad_arguments_through_the_command_line_exit_2_without_a_traceback(runs, tmp_path):
    from tests.support import cli

    done = cli("compare", tmp_path / "absent", runs["model"], "--markdown", tmp_path)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "--markdown" in done.stderr and "is a folder" in done.stderr
    done = cli("compare", tmp_path / "absent")
    assert done.returncode == 2 and f"{tmp_path / 'absent'}: no such folder" in done.stderr
    assert cli("compare").returncode == 2


def test_a_member_that_never_touched_a_kind_counts_zero_of_it_in_its_variants_mean():
    from appraisal_flow.compare import Row

    row = Row("sweep: base", "exp2", "-", [{"contacts_wall": 3.0}, {"contacts": 0.0}])
    assert row.values("contacts_wall") == [3.0, 0.0]
