"""A run directory is never left lying: signals at every point of a run (start-up, stepping,
each write, the last writes, twice in a row) and a disk that fills up at any write always
leave a directory a reader can trust, and a stopped run continues with ``--resume``."""

from __future__ import annotations

import errno
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from support import ROOT, cli

import appraisal_flow.run as run_module
from appraisal_flow import exits, rundir
from appraisal_flow.cli import main
from appraisal_flow.core.assembly import Assembly, assemble
from appraisal_flow.core.files import data_dir
from appraisal_flow.run import RunSettings, resume_run, run_graph

STATEFUL = ROOT / "tests" / "graphs" / "valid" / "stateful.yaml"
STEPS, EVERY, PIECE = 1200, 500, 400  # steps, checkpoint_every, trace piece (FLUSH_EVERY)


@pytest.fixture
def graph(tmp_path, monkeypatch) -> Path:
    """The stateful graph with a plot, so every kind of file a run writes is written; the
    trace in pieces of 400 steps, so stepping writes pieces, checkpoints and heartbeats."""
    path = tmp_path / "graph.yaml"
    text = STATEFUL.read_text().replace(
        "  summary: [walk_mean]",
        "  plots:\n    walk: {columns: [walk_mean, held_max]}\n  summary: [walk_mean]",
    )
    path.write_text(text)
    monkeypatch.setattr(run_module, "FLUSH_EVERY", PIECE)
    return path


def settings(out: Path, steps: int = STEPS, report: bool = False) -> RunSettings:
    """report.html only where a test is about it (it is the slowest write, and optional)."""
    return RunSettings(
        steps=steps, seed=3, out=out, progress=False, checkpoint_every=EVERY, report=report
    )


def writes(monkeypatch, on_write) -> list[str]:
    """Call ``on_write(n, path)`` before each file a run writes (every write goes through
    ``rundir.files.atomic``, the plots through ``run._plots``); returns the names written."""
    names: list[str] = []
    atomic, plots = rundir.files.atomic, run_module._plots

    def counted(path, write):
        names.append(Path(path).name)
        on_write(len(names) - 1, path)
        return atomic(path, write)

    def counted_plots(out, *args):
        names.append("plots")
        on_write(len(names) - 1, out / "plots")
        return plots(out, *args)

    for name, module in list(sys.modules.items()):  # every module of the package that writes
        if name.startswith("appraisal_flow.") and vars(module).get("atomic") is atomic:
            monkeypatch.setattr(module, "atomic", counted)
    monkeypatch.setattr(run_module, "_plots", counted_plots)
    return names


def assert_valid(out: Path) -> dict:
    """What a reader may rely on in any run directory, however the run ended."""
    info = json.loads((out / "run.json").read_text())
    assert info["status"] in ("completed", "interrupted", "failed"), info["status"]
    assert isinstance(info["pid"], int) and isinstance(info["heartbeat"], float)
    assert not list(out.rglob("*.tmp")), "a temporary file left behind"
    if info["status"] == "failed":
        assert info.get("error"), "failed without a reason"
    done = info["steps_done"]
    if info["status"] != "failed":
        trace = pd.read_parquet(out / "trace.parquet") if done else None
        assert done == 0 or (len(trace) == done and trace["step"].tolist() == list(range(done)))
        metrics = pd.read_csv(out / "metrics.csv")
        assert metrics["step_end"].max() == done if done else len(metrics) == 0
        rundir.read_arrays(out / "state.npz")
    _, meta = rundir.read_arrays(out / "checkpoint.npz")
    assert meta["step"] <= done
    return info


def same_trace(a: Path, b: Path) -> None:
    assert pd.read_parquet(a / "trace.parquet").equals(pd.read_parquet(b / "trace.parquet"))
    assert pd.read_csv(a / "metrics.csv").equals(pd.read_csv(b / "metrics.csv"))


@pytest.fixture
def whole(graph, tmp_path) -> Path:
    """The run as it goes uninterrupted."""
    out = tmp_path / "whole"
    assert run_graph(assemble(str(graph)), settings(out)).status == "completed"
    return out


@pytest.mark.parametrize("signals", [1, 2], ids=["one signal", "two signals"])
def test_a_signal_at_every_write_leaves_a_valid_directory_that_resumes(
    graph, whole, tmp_path, monkeypatch, signals
):
    names = writes(monkeypatch, lambda n, path: None)
    run_graph(assemble(str(graph)), settings(tmp_path / "counting"))
    total = len(names)
    assert total >= 12  # start, pieces, checkpoints, heartbeats, the last writes
    for at in range(total):
        out = tmp_path / f"at{at}"

        def on_write(n, path, at=at):
            if n == at:
                for _ in range(signals):
                    os.kill(os.getpid(), signal.SIGINT)

        writes(monkeypatch, on_write)
        result = run_graph(assemble(str(graph)), settings(out))
        info = assert_valid(out)
        assert result.status == info["status"] != "failed"
        assert result.signalled
        if info["status"] == "interrupted":
            monkeypatch.undo()
            monkeypatch.setattr(run_module, "FLUSH_EVERY", PIECE)
            assert resume_run(out, settings(out, 0)).status == "completed"
            assert_valid(out)
            same_trace(whole, out)


def test_a_signal_while_report_html_is_written_stops_the_page_not_the_run(
    graph, tmp_path, monkeypatch, capsys
):
    """The page comes after the final run.json: a signal then leaves no page and no
    temporary file, the run as it ended, and a line saying how to write the page later."""
    out = tmp_path / "run"

    def on_write(n, path):
        if Path(path).name == "report.html":
            os.kill(os.getpid(), signal.SIGINT)

    writes(monkeypatch, on_write)
    result = run_graph(assemble(str(graph)), settings(out, report=True))
    assert result.status == "completed" and result.signalled
    assert assert_valid(out)["status"] == "completed"
    assert not (out / "report.html").exists()
    assert f"'appraisal-flow report {out}' writes it" in capsys.readouterr().err


def test_a_signal_during_start_up_stops_before_any_file_is_written(graph, tmp_path, monkeypatch):
    out = tmp_path / "run"
    opened = Assembly.open

    def interrupted(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)  # as building the simulator takes its time
        return opened(self, *args, **kwargs)

    monkeypatch.setattr(Assembly, "open", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_graph(assemble(str(graph)), settings(out))
    assert not (out / "run.json").exists()


def test_a_signal_during_an_import_exits_130_however_python_wraps_it(capsys):
    """Python 3.11 wraps a Ctrl-C that hits a class being made in a RuntimeError."""
    from appraisal_flow import exits

    def importing():
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as exc:
            raise RuntimeError("Error calling __set_name__ on 'Field' instance") from exc

    assert exits.command(importing) == 130
    assert capsys.readouterr().err == "interrupted\n"


def test_an_interrupt_a_callback_swallows_is_raised_again_not_printed(capfd):
    """Found under load: a second Ctrl-C that lands in a weakref callback while the garbage
    collector runs was printed as "Exception ignored ... Traceback" and lost."""

    class Dying:
        def __del__(self):
            raise KeyboardInterrupt  # what the handler raises when a signal lands here

    hook = sys.unraisablehook
    with pytest.raises(KeyboardInterrupt), exits.Signals() as signals:
        signals.count = 2  # the first signal came already: later ones interrupt
        Dying()
        deadline = time.monotonic() + 5
        while time.monotonic() < deadline:  # the interrupt comes back a moment later
            pass
    assert signals.count == 2 and signals.again == 0
    assert "Exception ignored" not in capfd.readouterr().err
    assert sys.unraisablehook is hook


def test_an_interrupt_raised_again_too_soon_waits_for_the_hook_to_end():
    """Found in CI: the interrupt raised again landed while the hook still ran (starting
    its timer thread) and was lost the same way."""
    with exits.Signals() as signals:
        signals.count, signals.again, signals.in_hook = 2, 1, True
        try:
            signals._handle(signal.SIGINT, None)  # still in the hook: not now, later
        except KeyboardInterrupt:
            pytest.fail("raised while the hook still ran")
        signals.in_hook = False
        with pytest.raises(KeyboardInterrupt):
            deadline = time.monotonic() + 5
            while time.monotonic() < deadline:
                pass
    assert signals.count == 2 and signals.again == 0


def test_the_process_exits_130_after_a_ctrl_c_was_caught_in_exec_d_text(tmp_path):
    """CPython 3.11 remembers a KeyboardInterrupt that left exec'd text (a dataclass made
    during an import) and, run with -m, kills itself with SIGINT at exit unless the entry
    clears that."""
    (tmp_path / "entry.py").write_text(
        "import appraisal_flow.cli as cli\n"
        "def interrupted(argv=None):\n"
        "    try:\n"
        "        exec('raise KeyboardInterrupt')\n"
        "    except KeyboardInterrupt:\n"
        "        return 130\n"
        "cli.main = interrupted\n"
        "from appraisal_flow.__main__ import run\n"
        "run()\n"
    )
    command = [sys.executable, "-m", "entry"]
    done = subprocess.run(command, cwd=tmp_path, capture_output=True, timeout=60)
    assert done.returncode == 130, done.stderr


@pytest.mark.parametrize("signals", [1, 2])
def test_signals_at_random_times_leave_a_valid_directory_and_exit_130(graph, tmp_path, signals):
    """Real processes, signals at random moments from start-up to the last writes."""
    rng = random.Random(11 + signals)
    for attempt in range(3):
        out = tmp_path / f"run{attempt}"
        process = subprocess.Popen(
            [sys.executable, "-m", "appraisal_flow", "run", str(graph), "--steps", "60000",
             "--checkpoint-every", "20000", "--out", str(out), "--quiet"],
            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        time.sleep(rng.uniform(0.3, 4.0))  # the interpreter's own start is not ours
        for _ in range(signals):
            process.send_signal(signal.SIGINT)
            time.sleep(rng.uniform(0.0, 0.3))
        _, stderr = process.communicate(timeout=120)
        assert "Traceback" not in stderr, stderr
        assert process.returncode in (0, 130), stderr
        if (out / "run.json").exists():
            info = assert_valid(out)
            assert info["status"] != "failed"
            if process.returncode == 0:  # 130 with "completed": the signal came at the end
                assert info["status"] == "completed"


# -- a full disk -------------------------------------------------------------------------------


def test_a_disk_that_fills_up_at_any_write_leaves_a_failed_run_and_one_clear_line(
    graph, tmp_path, monkeypatch, capsys
):
    names = writes(monkeypatch, lambda n, path: None)
    assert main(["run", str(graph), "--steps", str(STEPS), "--out", str(tmp_path / "c"),
                 "--checkpoint-every", str(EVERY), "--quiet"]) == 0  # fmt: skip
    total = len(names)
    capsys.readouterr()
    for at in range(total):
        out = tmp_path / f"full{at}"

        def on_write(n, path, at=at):
            if n >= at:  # from this write on the disk is full
                raise OSError(errno.ENOSPC, "No space left on device", str(path))

        writes(monkeypatch, on_write)
        code = main(["run", str(graph), "--steps", str(STEPS), "--out", str(out),
                     "--checkpoint-every", str(EVERY), "--quiet"])  # fmt: skip
        said = capsys.readouterr()
        assert code == 1, said
        assert "Traceback" not in said.err and "No space left on device" in said.out + said.err
        if (out / "run.json").exists():
            info = assert_valid(out)
            assert info["status"] == "failed" and "No space left on device" in info["error"]
        else:  # the run could not start: one line says why
            assert said.err.strip().count("\n") == 0 and not said.out


@pytest.fixture
def small_disk(tmp_path):
    """A 300 KiB file system, if this machine lets a test mount one."""
    where = tmp_path / "disk"
    where.mkdir()
    made = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=300k", "tmpfs", str(where)], capture_output=True
    )
    if made.returncode != 0:
        pytest.skip("cannot mount a small file system here")
    yield where
    subprocess.run(["umount", str(where)], check=False)


def test_a_real_full_disk_ends_the_run_failed_with_a_clear_line(small_disk):
    out = small_disk / "run"
    result = cli("run", "demo", "--steps", "2000000", "--out", out, "--quiet")
    said = result.stdout + result.stderr
    assert result.returncode == 1, said
    assert "Traceback" not in said and "No space left on device" in said
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and "No space left on device" in info["error"]
    assert not list(out.rglob("*.tmp"))
    rundir.read_arrays(out / "checkpoint.npz")  # what was written before stays readable


def test_a_read_only_or_file_output_is_refused_before_the_run(small_disk, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    result = cli("run", "demo", "--steps", "10", "--out", target, "--quiet")
    assert result.returncode == 2 and "is a file, not a folder" in result.stderr
    subprocess.run(["mount", "-o", "remount,ro", str(small_disk)], check=True)
    result = cli("run", "demo", "--steps", "10", "--out", small_disk / "run", "--quiet")
    assert result.returncode == 2 and "cannot write in" in result.stderr
    assert "Traceback" not in result.stderr


def test_a_constant_that_does_not_fit_its_port_is_refused_at_the_connection(tmp_path):
    result = cli("validate", "exp2", "--set", "conceptual_tendency.value=[0, 1, 0]")
    assert result.returncode == 2 and "Traceback" not in result.stderr
    lines = (data_dir("graphs") / "exp2_schemes.yaml").read_text().splitlines()
    line = lines.index("  - conceptual_tendency.out -> conceptual.tendency") + 1
    message = "block 'conceptual.pleasantness': tendency float[3]"
    assert f"exp2_schemes.yaml:{line}:5: {message}" in result.stderr


def test_a_run_failing_at_its_first_step_keeps_the_blocks_error_first(tmp_path, monkeypatch):
    """A vector column over no steps summarised (it used to fail, and hid the block's
    error behind 'cannot reshape')."""

    def refuse(self, *inputs):
        raise ValueError("the block's own error")

    monkeypatch.setattr("appraisal_flow.blocks.stores.InternalState.step", refuse)
    settings = RunSettings(steps=200, out=tmp_path / "run", progress=False)
    result = run_graph(assemble("exp2", world="city"), settings)
    assert result.status == "failed" and result.steps_done == 0
    error = rundir.read_run(result.directory).error
    assert error.startswith("block 'state' failed at step 0: ValueError: the block's own error")
    assert "finishing" not in error
