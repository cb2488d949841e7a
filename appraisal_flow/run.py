"""One run of a graph: build the environment, step the graph, write the run directory.

Used by ``appraisal-flow run`` (and ``run --resume``) and by sweeps, so a member of a sweep
is exactly a run. While stepping, the trace is written piece by piece, a checkpoint of the
whole run state every ``checkpoint_every`` steps, and ``run.json`` carries a heartbeat; the
first Ctrl-C or SIGTERM stops the run at the end of the step under way and it is finished
as ``interrupted`` with a final checkpoint, so ``resume_run`` continues it to the same
result, bit for bit, as if it had never stopped.

A run directory is never left lying: every file is written under a temporary name and
renamed; while files are written, signals wait (``exits.Signals.held``) and then stop the
run; before the directory exists a signal stops the command at once. However a run ends,
``run.json`` says completed, interrupted or failed (with the error: a block raising, or a
write failing on a full disk), or it says running with the pid and heartbeat of a process
that is gone (``rundir.run_is_live`` tells). ``report.html`` comes after the final ``run.json``:
a signal then stops the page, not the run.
"""

from __future__ import annotations

import os
import socket
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from appraisal_flow import rundir
from appraisal_flow.core.assembly import Assembly, assemble
from appraisal_flow.core.defaults import MAX_STEPS
from appraisal_flow.core.environment import Environment
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.runner import BlockFailure, Runner, StateMismatch
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.state import readable
from appraisal_flow.core.validate import check_steps
from appraisal_flow.exits import Signals, describe
from appraisal_flow.progress import StepProgress
from appraisal_flow.reports.metric_checks import check_run_metrics, series_types
from appraisal_flow.reports.metrics import (
    column_info,
    metric_sources,
    partial_note,
    value_labels,
    window_for,
    window_metrics,
)

FLUSH_EVERY = 10_000  # steps between pieces of the trace (memory stays flat on long runs)
HEARTBEAT_S = 20.0  # the longest a running run goes without a heartbeat in run.json


@dataclass
class RunSettings:
    """How a run goes (what it runs, graph, robot, world and overrides: ``Assembly``)."""

    steps: int
    seed: int = 0
    out: Path | None = None
    gui: bool = False
    debug: bool = False
    record: list[str] = field(default_factory=list)
    progress: bool = True
    initial_state: Path | None = None  # a state.npz to start the blocks from
    checkpoint_every: int | None = None  # steps between checkpoints (None: at the end only)
    robot_set: dict[str, Any] = field(default_factory=dict)  # robot file keys a sweep set
    window: int | None = None  # metrics windows of this many steps (else the graph's, fitted)
    report: bool = True  # write report.html, the run explorer, at the end (--no-report: not)
    driver: rundir.Driver | None = None  # who drove, when the graph did not (run.json)


class Stepping(Protocol):
    """How a run takes its steps when not as fast as it can: a drive
    (``appraisal_flow.drive``) takes one a control period, at a person's commands."""

    def environment(self, env: Environment | None) -> Environment | None:
        """The environment the runner steps: ``env``, or a view of it that watches."""

    def advance(self, runner: Runner, steps: int) -> None:
        """Take up to ``steps`` steps (fewer if it stops, or to let a heartbeat out)."""


def _at_full_speed(runner: Runner, steps: int) -> None:
    runner.run(steps, chunk=FLUSH_EVERY)


@dataclass
class RunResult:
    directory: Path
    status: str  # completed | interrupted | failed
    steps_done: int
    wall_time: float
    metrics: Any  # pandas DataFrame
    summary: str
    signalled: bool = False  # a signal came (during the last writes of a completed run, say)


def run_graph(
    assembly: Assembly, settings: RunSettings, stepping: Stepping | None = None
) -> RunResult:
    """Run the assembled graph (``core.assembly.assemble``) for ``settings.steps`` steps and
    leave a complete run directory (``stepping``: how the steps are taken, default as fast
    as it can)."""
    check_steps(assembly.graph, settings.steps)
    out = rundir.run_dir_path(settings.out, assembly.spec, settings.seed)

    def prepare(run: _Run) -> tuple[dict[str, Any], int | None]:
        run.runner.reset(settings.seed)
        if settings.initial_state is not None:
            _load_blocks(run.runner, settings.initial_state)
        return _new_info(assembly, settings, run.env), None

    return _launch(assembly, settings, out, prepare, stepping)


def resume_run(
    directory: Path, settings: RunSettings, stepping: Stepping | None = None
) -> RunResult:
    """Continue the run in ``directory`` from its checkpoint to ``settings.steps`` steps in
    all (0: the steps it was asked for), appending to its trace, metrics and plots. A run
    killed while writing its last files (its checkpoint already at the end) is finished.
    A person's drive goes on only with its driver (``drive --resume``, whose ``stepping``
    takes the page's commands): stepped on its own it would park the robot, commands frozen."""
    info = _resumable(directory)
    if stepping is None and info.driver is not None and info.driver.kind == "person":
        message = f"a person drove this run: go on with appraisal-flow drive --resume {directory}"
        raise UserError(Problem(Location(str(directory / rundir.RUN_JSON)), message))
    assembly = graph_of_run(directory, info)
    arrays, meta = rundir.read_checkpoint(directory)
    step = _continues(directory, info, assembly.spec, meta)
    target = settings.steps or info.steps
    settings = RunSettings(
        steps=target,
        seed=info.seed,
        out=directory,
        gui=settings.gui,
        debug=settings.debug,
        record=list(info.record),
        progress=settings.progress,
        checkpoint_every=settings.checkpoint_every or info.checkpoint_every,
        robot_set=dict(info.robot_set),
        report=settings.report,
    )
    checkpoint = Location(str(directory / rundir.CHECKPOINT))
    if target < step or (target == step and info.status == "completed"):
        raise UserError(
            Problem(
                Location(str(directory)),
                f"the run already has {step:,} steps: ask for more with --steps "
                f"(it was asked for {info.steps:,})",
            )
        )

    def prepare(run: _Run) -> tuple[dict[str, Any], int | None]:
        if run.env is not None and meta.get("identity") != run.env.identity():
            raise UserError(
                Problem(
                    checkpoint,
                    "made with another world or robot file than the run's "
                    f"({assembly.world}): it cannot be continued",
                )
            )
        if meta.get("record") != run.runner.record:
            message = "its 'record' list is not the one the run's checkpoint was made with"
            raise UserError(Problem(Location(str(directory / rundir.RUN_JSON)), message))
        fresh, _ = run.runner.checkpoint()
        if set(fresh) != set(arrays):
            names = sorted(set(fresh) ^ set(arrays))
            message = (
                f"its state does not fit the graph (missing or foreign: {', '.join(names[:5])})"
            )
            raise UserError(Problem(checkpoint, message))
        run.runner.reset(settings.seed)
        try:
            run.runner.restore(arrays, meta)
        except StateMismatch as exc:
            raise UserError([Problem(checkpoint, p) for p in exc.problems]) from None
        run.trace.continue_from(step, meta["trace"]["digest"])  # checked, then cut to it
        run.flushed = run.runner.steps_done
        continued = info.plain()
        continued.update(steps=target, checkpoint_every=settings.checkpoint_every)
        return continued, run.runner.steps_done

    return _launch(assembly, settings, directory, prepare, stepping)


def _launch(
    assembly: Assembly, settings: RunSettings, out: Path, prepare, stepping=None
) -> RunResult:
    """Open the assembly's environment and build the run, ``prepare`` it (reset, restore:
    it gives run.json's content and the step resumed from), write its start, step it and
    finish it.

    Until the run's first files are written a signal stops the command at once (there is
    nothing to leave valid); from then on the first stops the run at the end of the step
    under way, a second cuts that step short, and while files are written signals wait.
    """
    env = None
    with Signals() as signals:
        try:
            env = assembly.open(settings.gui)
            stepped = env if stepping is None else stepping.environment(env)
            run = _Run(assembly, stepped, settings, out, signals)
            if stepping is not None:
                run.advance = stepping.advance
            info, resumed_from = prepare(run)
            with signals.held():
                signals.stop_with(run.runner.request_stop)
                run.start(info, resumed_from)
            return run.go()
        finally:
            if env is not None:
                with signals.held():
                    env.close()


def graph_of_run(directory: Path, info: rundir.RunInfo) -> Assembly:
    """The run's graph, assembled again from its files with its overrides (each found or not
    at run.json); refused when it no longer resolves to the graph the run started with
    (its ``graph.yaml``)."""
    where = Location(str(directory / rundir.RUN_JSON))
    assembly = assemble(info.graph_file, info.robot, info.world, info.overrides, where=where)
    if rundir.read_text(directory / rundir.GRAPH) != assembly.spec.to_yaml():
        raise UserError(
            Problem(
                Location(info.graph_file),
                f"changed since the run in {directory} started (it no longer resolves to that "
                "run's graph.yaml): the run cannot be continued with it",
            )
        )
    return assembly


def _resumable(directory: Path) -> rundir.RunInfo:
    where = Location(str(directory))
    info = rundir.read_run(directory)
    if rundir.run_is_live(info):
        raise UserError(Problem(where, f"the run is still running (pid {info.pid})"))
    if not rundir.has(directory / rundir.CHECKPOINT):
        raise UserError(Problem(where, "holds no checkpoint.npz to continue from"))
    for key in ("seed", "steps", "graph_file", "status"):
        if getattr(info, key) is None:
            raise UserError(Problem(Location(str(directory / rundir.RUN_JSON)), f"no {key!r}"))
    if info.status == "running":  # and not live: its process is gone
        print(
            f"{directory}: {rundir.killed(info)}; it goes on from its last checkpoint",
            file=sys.stderr,
        )
    return info


def _continues(directory: Path, info: rundir.RunInfo, spec: GraphSpec, meta: dict) -> int:
    """The step the checkpoint continues from, once it is shown to be this run's: made
    with its graph, params and seed, at the end of the trace rows it names."""
    where = Location(str(directory / rundir.CHECKPOINT))
    step, trace = meta.get("step"), meta.get("trace")
    faults = []
    if meta.get("graph_hash") != rundir.graph_hash(spec):
        faults.append("made with another graph, or the graph with other params")
    if meta.get("overrides") != info.overrides:
        faults.append("made with other --set values than run.json names")
    if meta.get("seed") != info.seed:
        faults.append(f"made with seed {meta.get('seed')!r}, not run.json's {info.seed}")
    if isinstance(step, bool) or not isinstance(step, int) or not 0 <= step <= MAX_STEPS:
        faults.append(f"its step count {step!r} is not a whole number of steps")
    elif not isinstance(trace, dict) or trace.get("rows") != step or "digest" not in trace:
        faults.append("it names no trace rows it continues")
    if faults:
        raise UserError([Problem(where, f"{fault}: it cannot be continued") for fault in faults])
    return step


def _new_info(assembly: Assembly, settings: RunSettings, env) -> dict[str, Any]:
    spec, robot = assembly.spec, assembly.graph.environment
    info = {
        "graph": spec.name,
        "graph_hash": rundir.graph_hash(spec),
        "graph_file": str(Path(spec.source).resolve()),
        "world": assembly.world if env is not None else None,
        "robot": str(robot.robot.resolve()) if robot is not None else None,
        "seed": settings.seed,
        "overrides": assembly.overrides,
        "record": settings.record,
        "steps": settings.steps,
        "checkpoint_every": settings.checkpoint_every,
        "dt": spec.dt,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "versions": rundir.versions(),
    }
    if settings.driver is not None:
        info["driver"] = settings.driver.model_dump(mode="json")
    if settings.robot_set:  # the robot file (a sweep member's own copy) was made with these
        info["robot_set"] = settings.robot_set
    return info


def _load_blocks(runner: Runner, path: Path) -> None:
    """Blocks' state from an earlier run's ``state.npz``, checked against the graph."""
    arrays, _ = rundir.read_arrays(path)
    where = Location(str(path))
    if not arrays:
        raise UserError(Problem(where, "holds no block state"))
    try:
        runner.load_state(arrays)
    except StateMismatch as exc:
        raise UserError([Problem(where, p) for p in exc.problems]) from None


class _Run:
    """One run directory being written: the runner, its environment, trace and run.json."""

    def __init__(self, assembly: Assembly, env, settings: RunSettings, out: Path, signals: Signals):
        spec, graph = assembly.spec, assembly.graph
        self.spec, self.graph, self.env, self.settings, self.out = spec, graph, env, settings, out
        self.overrides, self.signals = assembly.overrides, signals
        self.metrics = check_run_metrics(spec, graph, env)
        count_obstacles = getattr(env, "count_obstacles", None)  # a simulator that can
        if count_obstacles is not None:  # the radius it counts in, the free floor's count
            self.metrics.update(count_obstacles(self.metrics.get("obstacle_radius")))
        declared = self.metrics["window"]
        self.metrics["window"] = settings.window or window_for(settings.steps, declared)
        record = [*spec.record, *settings.record]
        record += [s for s in metric_sources(self.metrics) if s in graph.port_types]
        self.runner = Runner(graph, env, record=list(dict.fromkeys(record)), debug=settings.debug)
        self.trace = rundir.Trace(out)
        self.flushed = 0  # steps written to the trace so far
        self.info: dict[str, Any] = {}
        self.wall_before = 0.0
        self.beat = time.monotonic()  # when the last heartbeat was written
        self.advance = _at_full_speed  # how the steps are taken (a drive: in real time)

    # -- writing -------------------------------------------------------------------------
    def start(self, info: dict[str, Any], resumed_from: int | None = None) -> None:
        """The directory, the resolved graph and a first checkpoint, then run.json saying
        running (last, so a run.json that says running always has a checkpoint beside it)."""
        rundir.make_run_dir(self.out)
        if resumed_from is None:
            rundir.write_text(self.out / rundir.GRAPH, self.spec.to_yaml())
            self._checkpoint()  # a run killed before its first checkpoint resumes from here
        else:
            info.setdefault("resumed", []).append(
                {"from_step": resumed_from, "at": time.strftime("%Y-%m-%dT%H:%M:%S%z")}
            )
            self.wall_before = float(info.get("wall_time_s") or 0.0)
        if self.env is not None:
            info["identity"] = self.env.identity()
            rundir.write_json(self.out / rundir.MAP, self.env.world_map())  # for the reports
        info.update(status="running", pid=os.getpid(), host=socket.gethostname())
        # what the reports need to read the run without its graph: columns, plots, labels
        labels = value_labels(series_types(self.graph, self.env))
        ports = {p: self.graph.port_types[p].column_names(p) for p in self.runner.record}
        info.update(metrics=column_info(self.metrics), labels=labels, trace_ports=ports)
        info.pop("error", None)
        self.info = info
        self._heartbeat()

    def _heartbeat(self) -> None:
        self.info.update(heartbeat=time.time(), steps_done=self.runner.steps_done)
        rundir.write_run(self.out, self.info)
        self.beat = time.monotonic()

    def _flush(self) -> None:
        """The steps since the last flush, from the runner and the supervisor, into a piece
        of the trace."""
        series = self.runner.take_trace()
        records = self.env.take_records() if self.env is not None else {}
        if self.runner.steps_done == self.flushed:
            return  # nothing ran since the last piece
        columns: dict[str, np.ndarray] = {}
        for endpoint, values in series.items():
            t = self.graph.port_types[endpoint]
            flat = (
                values.reshape(len(values), int(np.prod(t.shape))) if t.shape else values[:, None]
            )
            for k, name in enumerate(t.column_names(endpoint)):
                columns[name] = flat[:, k]
        for name, values in records.items():
            columns[f"supervisor.{name}"] = values
        self.trace.append(columns, self.flushed)
        self.flushed = self.runner.steps_done

    def _checkpoint(self) -> None:
        arrays, meta = self.runner.checkpoint()
        if self.env is not None:
            meta["identity"] = self.env.identity()
        meta.update(
            graph_hash=rundir.graph_hash(self.spec),
            overrides=self.overrides,
            record=self.runner.record,
            trace={"rows": self.flushed, "digest": self.trace.digest()},
        )
        rundir.write_checkpoint(self.out, arrays, meta)

    # -- stepping ------------------------------------------------------------------------
    def go(self) -> RunResult:
        status, error, whole = "completed", None, True
        start = time.perf_counter()
        try:
            self._step_all()
        except KeyboardInterrupt:  # a second signal: the step under way is cut short
            status, whole = "interrupted", False
        except BlockFailure as exc:
            status, error, whole = "failed", str(exc), False
        except OSError as exc:  # a piece of the trace or a checkpoint could not be written
            status, error, whole = "failed", f"cannot write the run: {describe(exc)}", False
        except Exception as exc:  # a bug or a simulator failure: keep what ran
            status, whole = "failed", False
            error = f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"
        if status == "completed" and self.runner.steps_done < self.settings.steps:
            status = "interrupted"
        wall = time.perf_counter() - start
        with self.signals.held():  # from now on a signal waits until every file is written
            table, status, error = self._finish(status, error, whole, wall)
        if self.settings.report:
            self._report()
        steps = self.runner.steps_done
        summary = _summary(self.spec, status, self.info, table, self.out, error, self.metrics)
        signalled = self.signals.count > 0
        return RunResult(self.out, status, steps, wall, table, summary, signalled)

    def _step_all(self) -> None:
        runner, target = self.runner, self.settings.steps
        every = self.settings.checkpoint_every
        tick = max(1, min(FLUSH_EVERY, target // 100 or 1))
        progress = StepProgress(self.spec.name, target, runner.steps_done, self.settings.progress)
        with progress:
            while runner.steps_done < target and not runner.stopped:
                done = runner.steps_done
                marks = [target, (done // tick + 1) * tick, (done // FLUSH_EVERY + 1) * FLUSH_EVERY]
                if every:
                    marks.append((done // every + 1) * every)
                self.advance(runner, min(marks) - done)
                done = runner.steps_done
                due = bool(every) and done % every == 0 and done < target
                with self.signals.held():
                    if due or done % FLUSH_EVERY == 0:
                        self._flush()
                        if due and not runner.stopped:
                            self._checkpoint()
                        self._heartbeat()
                    elif time.monotonic() - self.beat > HEARTBEAT_S:
                        self._heartbeat()
                progress.update(done)

    def _finish(self, status: str, error: str | None, whole: bool, wall: float):
        """Write everything a finished run leaves: trace, checkpoint, state, metrics, plots,
        then run.json with how the run ended. A write that fails (a full disk) or a fault
        while summarising makes the run failed, with the reason, and leaves what was
        written before as it was. Returns (metrics table or None, status, error)."""
        table = None
        steps = self.runner.steps_done
        try:
            self._flush()
            if whole:  # every step ran to its end: the state is one a run can go on from
                self._checkpoint()
            rundir.write_state(self.out / rundir.STATE, self.runner.state_dict())
            self.trace.finish()
            series = self._series()
            table = window_metrics(series, self.metrics, steps)
            rundir.write_csv(self.out / rundir.METRICS, table)
            self._leaves()
            world = rundir.read_json(self.out / rundir.MAP) if steps else {}
            _plots(self.out, table, self.metrics, self.spec, world or None, series)
        except OSError as exc:
            status, error = "failed", _then(error, f"cannot write the run: {describe(exc)}")
        except Exception as exc:  # a bug: the run is still recorded, as failed
            status = "failed"
            fault = f"finishing: {type(exc).__name__}: {exc}\n{traceback.format_exc()}"
            error = _then(error, fault)
        total = self.wall_before + wall
        self.info.update(
            status=status,
            steps_done=steps,
            wall_time_s=round(total, 3),
            steps_per_s=round(steps / total, 1) if total > 0 else None,
            heartbeat=time.time(),
        )
        if error:
            self.info["error"] = error
        rundir.write_run(self.out, self.info)  # may raise: the disk is full
        return table, status, error

    def _leaves(self) -> None:
        """What blocks leave (``Block.leaves``), each block's as ``<block>.json`` (read by
        ``reports.left``): its params, and each entry it names with its kind and its data,
        read through its declared type (``core.state.readable``) or as the param it is."""
        for name, block in self.runner.blocks.items():
            if not block.leaves:
                continue
            params = block.params.model_dump(mode="json")
            left = {
                entry: {
                    "kind": kind,
                    "data": readable(getattr(block, entry), block.state_types[entry])
                    if entry in block.state_types
                    else params[entry],
                }
                for entry, kind in block.leaves.items()
            }
            content = {"block": name, "type": block.type_name, "params": params, "left": left}
            rundir.write_json(self.out / f"{name}.json", content)

    def _report(self) -> None:
        """report.html, the run explorer, once run.json says how the run ended. A run never
        fails for its report: a fault, a full disk or a signal (which stops the report at
        once rather than wait for it) leaves no report.html, and says how to write it."""
        from appraisal_flow.reports.explorer import write_run_report

        self.signals.on_first = None  # the run is written: a signal now stops the report
        try:
            write_run_report(self.out)
        except (Exception, KeyboardInterrupt) as exc:
            if isinstance(exc, KeyboardInterrupt):
                why = "interrupted"
            elif isinstance(exc, OSError):
                why = describe(exc)
            else:
                why = str(exc) or type(exc).__name__
            print(
                f"{self.out}: report.html not written ({why}); "
                f"'appraisal-flow report {self.out}' writes it",
                file=sys.stderr,
            )

    def _series(self) -> dict[str, np.ndarray]:
        """The metric sources (and the supervisor's columns), whole, from the merged trace."""
        ports = [p for p in metric_sources(self.metrics) if p in self.graph.port_types]
        names = {p: self.graph.port_types[p].column_names(p) for p in ports}
        wanted = [c for cs in names.values() for c in cs]
        if self.env is not None:
            wanted += [f"supervisor.{k}" for k in self.env.records()]
        columns = self.trace.read(wanted)
        series = {k: v for k, v in columns.items() if k.startswith("supervisor.")}
        steps = self.runner.steps_done
        for port, cs in names.items():
            shape = tuple(self.graph.port_types[port].shape)
            if all(c in columns for c in cs):
                stacked = np.stack([columns[c] for c in cs], axis=1) if shape else columns[cs[0]]
                series[port] = stacked.reshape(len(stacked), *shape)
            else:
                series[port] = np.zeros((steps, *shape))
        for name, t in (self.env.records() if self.env is not None else {}).items():
            # a run that failed before its first step has no trace to read them from
            series.setdefault(f"supervisor.{name}", np.zeros((steps, *t.shape), t.dtype))
        return series


def _then(error: str | None, later: str) -> str:
    """A fault while finishing, after the error that ended the run (which stays first: it is
    the one to fix)."""
    return later if error is None else f"{error}\nthen, {later}"


def _plots(out, table, metrics, spec, world, series) -> None:
    """The plots, and the pictures of what blocks left, drawn in a temporary folder and
    renamed into plots/ one by one (a reader never meets half a picture)."""
    from appraisal_flow.reports.plots import save_left_pictures, save_plots

    def draw(drawing: Path) -> None:
        save_plots(table, metrics, series, drawing, spec.dt, world)
        save_left_pictures(out, drawing)

    rundir.write_pictures(out, draw)


def _summary(spec, status, info, table, out, error, metrics) -> str:
    """The line a run ends with: its steps and steps/s as run.json has them (all the steps
    over all the time they took, a resumed run's earlier parts included), and the summary
    columns' first and last windows as metrics.csv counts them."""
    steps, wall = info["steps_done"], info["wall_time_s"]
    rate = info.get("steps_per_s") or 0.0
    parts = [f"{spec.name}: {status}, {steps:,} steps in {wall:.1f} s ({rate:,.0f} steps/s)"]
    summary_columns = [c for c in metrics.get("summary", []) if table is not None and c in table]
    if table is not None and len(table) and summary_columns:
        first, last = table.iloc[0], table.iloc[-1]
        parts += [
            f"{c}: first window {first[c]:g}, last window {last[c]:g}" for c in summary_columns
        ]
        note = partial_note(table, int(metrics["window"]))
        parts.append(note or f"windows of {int(metrics['window']):,} steps")
    parts.append(f"-> {out}")
    if error:
        parts.append(f"error: {error.splitlines()[0]}")
    return "; ".join(parts)
