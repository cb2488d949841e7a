"""Executors: run members in parallel, one member per process task, and report as they end.

``local`` uses a process pool with the ``spawn`` start method (PyBullet is not fork-safe once
connected); ``ray`` sends one Ray task per member to a local or existing Ray cluster. Either
way a member is exactly ``run_graph`` into its own run directory, so its results are the
same bit for bit as ``appraisal-flow run`` with the same seed and overrides.

A member failing in its own code (a block raising) is marked failed and not retried; a
member whose worker process dies is retried up to ``RETRIES`` times.
"""

from __future__ import annotations

import multiprocessing
import multiprocessing.connection
import os
import signal
import sys
import threading
import time
import traceback
import warnings
from collections import Counter
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, CancelledError, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from appraisal_flow import rundir
from appraisal_flow.core.errors import Problem, UserError
from appraisal_flow.exits import Signals
from appraisal_flow.sweep.spec import HERE

RETRIES = 2  # extra attempts for a member whose worker died
# One thread per member: BLAS pools of parallel members would fight over the cores (on 2
# cores, exp1 runs 2x slower with them). A user's own setting wins.
SINGLE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class Task:
    """What a worker needs to run one member (plain data: it crosses process boundaries)."""

    member: str
    graph: str
    overrides: dict[str, Any]
    seed: int
    steps: int
    world: str | None
    out: str
    checkpoint_every: int | None = None
    resume: bool = False  # continue the member's run directory from its checkpoint
    robot: str | None = None  # a robot file (else the graph's robot)
    robot_set: dict[str, Any] = field(default_factory=dict)  # the keys it was made with


def run_member(task: Task) -> dict[str, Any]:
    """Run one member here (or continue it from its checkpoint); a failure of the member's
    own is returned, not raised."""
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.run import RunSettings, resume_run, run_graph

    out = Path(task.out)
    try:
        if task.resume and rundir.has(out / rundir.CHECKPOINT):
            settings = RunSettings(
                steps=task.steps, progress=False, checkpoint_every=task.checkpoint_every
            )
            result = resume_run(out, settings)
        else:
            # an earlier attempt's run.json (its worker died before its first checkpoint):
            # the sweep owns this folder and runs the member again from scratch
            (out / rundir.RUN_JSON).unlink(missing_ok=True)
            run = assemble(task.graph, task.robot, task.world, task.overrides)
            settings = RunSettings(
                steps=task.steps,
                seed=task.seed,
                out=out,
                progress=False,
                checkpoint_every=task.checkpoint_every,
                robot_set=dict(task.robot_set),
            )
            result = run_graph(run, settings)
    except Exception as exc:  # bad input seen only here (a world file) or a bug: the member failed
        error = (
            str(exc)
            if isinstance(exc, UserError)
            else (f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}")
        )
        return mark_ended(task, "failed", error)
    info = rundir.maybe_run(out)
    rate = info.steps_per_s if info is not None else None
    return {"member": task.member, "status": result.status, "steps_per_s": rate}


def mark_ended(task: Task, status: str, error: str = "") -> dict[str, Any]:
    """Record a member that ended before or outside ``run_graph`` (its run.json says
    running, or is missing): failed with ``error``, or interrupted."""
    out = Path(task.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        found = rundir.maybe_run(out)
    except UserError:  # not a run.json a run wrote: this one replaces it
        found = None
    info = found.plain() if found is not None else {}
    if info.get("status") in (None, "running"):
        info.update(
            seed=task.seed,
            steps=task.steps,
            status=status,
            steps_done=info.get("steps_done", 0),
            **({"error": error} if error else {}),
        )
        rundir.write_run(out, info)
    return {"member": task.member, "status": status, "steps_per_s": None}


@dataclass
class Tally:
    """Counts for the progress bar: done / running / failed, the members ended per minute
    and the steps/s of one member.

    Not the steps of the ended members over the sweep's time: that counted each member's
    start-up and writing as if it stepped, and no step of a member still running (667
    steps/s on a bar whose members each stepped 5-7k a second)."""

    total: int
    on_change: Callable[[Tally], None] = lambda tally: None
    done: int = 0
    failed: int = 0
    running: int = 0
    rates: list[float] = field(default_factory=list)  # each ended member's own steps/s
    start: float = field(default_factory=time.perf_counter)

    def finished(self, result: dict[str, Any]) -> None:
        if result["status"] == "cancelled":  # never started: the sweep was stopped
            return
        self.done += 1
        self.failed += result["status"] != "completed"
        if result.get("steps_per_s"):
            self.rates.append(float(result["steps_per_s"]))
        self.on_change(self)

    def set_running(self, n: int) -> None:
        """How many members run now; called every half second or so, which also keeps the
        members per minute current between the members' ends."""
        self.running = n
        self.on_change(self)

    @property
    def member_rate(self) -> float:
        """The mean steps/s of the members that ended, each as its run.json counts it (its
        steps over the time it took them): how fast one member steps. 0 before the first."""
        return sum(self.rates) / len(self.rates) if self.rates else 0.0

    @property
    def per_minute(self) -> float:
        """Members ended per minute since the sweep began: how fast the sweep gets through
        them, each member's start-up and writing included."""
        return self.done / max(time.perf_counter() - self.start, 1e-9) * 60


# -- local ---------------------------------------------------------------------------------

_stop: Any = None  # in a worker: the sweep's stop event
_member = threading.Event()  # in a worker: set while it runs a member
_orphaned = threading.Event()  # in a worker: set once the sweep's process is gone
ORPHAN_GRACE_S = 300.0  # how long an orphaned worker lets its member finish its files


def run_local(tasks: list[Task], workers: int, tally: Tally, signals=None) -> None:
    """Run tasks in a pool of ``spawn``ed processes; Ctrl-C interrupts running members.
    ``signals`` (``exits.Signals``) holds further signals while the pool shuts down."""
    _quiet_resource_tracker()
    context = multiprocessing.get_context("spawn")
    stop = context.Event()
    todo, tries = list(tasks), Counter()
    with _environ(SINGLE_THREAD):  # what spawned workers start with
        _run_pools(todo, tries, workers, context, stop, tally, signals)


def _quiet_resource_tracker() -> None:
    """multiprocessing's resource tracker (a helper process the pool's locks need) prints
    tracebacks of its own if it is killed and started again: start it with its output sent
    nowhere, and without the warning that it was started again. Its work is the same."""
    from multiprocessing import resource_tracker

    tracker = getattr(resource_tracker, "_resource_tracker", None)
    if tracker is None or getattr(tracker, "quiet", False):
        return
    start = tracker.ensure_running

    def ensure_running() -> None:
        sys.stderr.flush()
        saved = os.dup(2)
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 2)
            with warnings.catch_warnings():
                warnings.filterwarnings("ignore", message="resource_tracker: process died")
                start()
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            os.close(devnull)

    tracker.ensure_running = ensure_running
    tracker.quiet = True


def _run_pools(todo, tries, workers, context, stop, tally, signals) -> None:
    """Pools until every task has ended; a broken pool (a dead worker) is replaced."""
    held = signals.held if signals is not None else nullcontext
    while todo:
        pool = ProcessPoolExecutor(
            min(workers, len(todo)), mp_context=context, initializer=_init_worker, initargs=(stop,)
        )
        futures = {pool.submit(_local_member, task): task for task in todo}
        todo, pending = [], set(futures)
        try:
            while pending:
                done, pending = wait(pending, timeout=0.5, return_when=FIRST_COMPLETED)
                for future in done:
                    task = futures[future]
                    try:
                        tally.finished(future.result())
                    except CancelledError:
                        continue
                    except BrokenProcessPool:  # a worker died (killed, crashed in C code)
                        tries[task.member] += 1
                        if tries[task.member] <= RETRIES:
                            todo.append(replace(task, resume=True))  # from its checkpoint
                        else:
                            tally.finished(mark_ended(task, "failed", "the worker process died"))
                tally.set_running(min(len(pending), workers))
        except KeyboardInterrupt:
            with held():  # a second Ctrl-C must not cut the members' last writes short
                stop.set()
                for future in futures:
                    future.cancel()
                _interrupt(pool)
                pool.shutdown(wait=True)  # running members write their interrupted directories
            raise
        finally:
            with held():
                pool.shutdown(wait=True, cancel_futures=True)


@contextmanager
def _environ(values: dict[str, str]) -> Iterator[None]:
    added = {k: v for k, v in values.items() if k not in os.environ}
    os.environ.update(added)
    try:
        yield
    finally:
        for key in added:
            os.environ.pop(key, None)


def _init_worker(stop) -> None:
    global _stop
    _stop = stop
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # an idle worker must not die on Ctrl-C
    threading.Thread(target=_watch_parent, daemon=True, name="watch-sweep").start()


def _watch_parent() -> None:
    """Leave when the sweep's process dies (SIGKILL, a crash): the member under way stops
    as on Ctrl-C and writes its interrupted directory (so the sweep, run again, resumes
    it), then the worker exits instead of idling for good."""
    parent = multiprocessing.parent_process()
    if parent is None:
        return
    multiprocessing.connection.wait([parent.sentinel])
    _orphaned.set()
    if _member.is_set():
        os.kill(os.getpid(), signal.SIGTERM)  # the run's own handler stops it at a step's end
        deadline = time.monotonic() + ORPHAN_GRACE_S
        while _member.is_set() and time.monotonic() < deadline:
            time.sleep(0.1)
    os._exit(130)


def _local_member(task: Task) -> dict[str, Any]:
    if _stop is not None and _stop.is_set():
        return {"member": task.member, "status": "cancelled"}
    _member.set()
    result = None
    try:
        with Signals():  # a signal before run_graph takes them over, or after: interrupted
            result = run_member(task)
    except KeyboardInterrupt:
        pass
    finally:
        _member.clear()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        if _orphaned.is_set():
            os._exit(130)  # the directory is written; nobody waits for the result
    return result if result is not None else mark_ended(task, "interrupted")


def _interrupt(pool: ProcessPoolExecutor) -> None:
    """Pass Ctrl-C on to the workers (a SIGTERM to this process alone reaches no worker)."""
    for process in list(getattr(pool, "_processes", {}).values()):
        try:
            os.kill(process.pid, signal.SIGINT)
        except (OSError, AttributeError):
            pass


# -- ray -----------------------------------------------------------------------------------


def start_ray(workers: int, address: str | None = None) -> None:
    """Join the cluster at ``address``, or start a local Ray of ``workers`` CPUs whose
    workers see this process's import path (so custom blocks named by import path load)."""
    import ray

    env = {k: os.environ.get(k, v) for k, v in SINGLE_THREAD.items()}
    if address:
        ray.init(
            address=address,
            logging_level="ERROR",
            log_to_driver=False,
            runtime_env={"env_vars": env},
        )
        return
    env["PYTHONPATH"] = os.pathsep.join(filter(None, sys.path))
    ray.init(
        num_cpus=workers,
        include_dashboard=False,
        logging_level="ERROR",
        log_to_driver=False,
        runtime_env={"env_vars": env},
    )


def run_ray(tasks: list[Task], workers: int, address: str | None, tally: Tally, signals=None):
    """One Ray task per member; results stream back as members end (``ray.wait``)."""
    try:
        import ray
        from ray.exceptions import RayError, RayTaskError
    except ImportError:
        raise UserError(
            Problem(HERE, "--executor ray needs Ray: pip install 'appraisal-flow[ray]'")
        ) from None
    started = not ray.is_initialized()  # else: reuse the Ray the caller started
    if started:
        start_ray(workers, address)
    remote = ray.remote(num_cpus=1, max_retries=RETRIES)(run_member)
    capacity = max(1, int(ray.cluster_resources().get("CPU", workers)))
    refs = {remote.remote(task): task for task in tasks}
    tries = Counter()
    try:
        while refs:
            done, _ = ray.wait(list(refs), num_returns=1, timeout=0.5)
            for ref in done:
                task = refs.pop(ref)
                try:
                    tally.finished(ray.get(ref))
                except RayTaskError as exc:  # raised in our own code: not a worker death
                    tally.finished(mark_ended(task, "failed", str(exc)))
                except RayError as exc:  # the worker or its node died, after Ray's own retries
                    tries[task.member] += 1
                    if tries[task.member] <= RETRIES:
                        task = replace(task, resume=True)  # from its checkpoint
                        refs[remote.remote(task)] = task
                    else:
                        tally.finished(mark_ended(task, "failed", f"the worker died: {exc}"))
            tally.set_running(min(len(refs), capacity))
    except KeyboardInterrupt:
        with signals.held() if signals is not None else nullcontext():
            for ref in refs:
                ray.cancel(ref)  # a running member gets KeyboardInterrupt: interrupted
            ray.wait(list(refs), num_returns=len(refs), timeout=30)
        raise
    finally:
        if started:
            ray.shutdown()
