"""Sweeps: one graph over seeds and param values, run in parallel, summarised in tables and plots.

    appraisal-flow sweep GRAPH_OR_SWEEP_FILE --seeds 0-9 --set block.param=v1,v2 --steps N
                         [--world W] [--executor local|ray] [--workers K] [--address ADDR]
                         --out DIR
    appraisal-flow sweep-report DIR

Each member is an ordinary run (``run_graph``) into ``DIR/runs/<member>/``, checkpointed every
``checkpoint_every`` steps. Running the same sweep into the same DIR again skips the members
already completed with the same graph and settings, continues the interrupted (or killed,
or shorter) ones from their last checkpoint, and redoes the rest. See docs/sweeps.md.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from appraisal_flow import exits, rundir
from appraisal_flow.core.assembly import Assembly, assemble
from appraisal_flow.core.errors import Problem, UserError
from appraisal_flow.sweep.execute import Tally, Task, run_local, run_ray
from appraisal_flow.sweep.spec import HERE, Sweep, load_sweep, robot_text

__all__ = ["Sweep", "check_variants", "load_sweep", "run_sweep"]


def run_sweep(
    sweep: Sweep,
    executor: str = "local",
    workers: int | None = None,
    address: str | None = None,
    quiet: bool = False,
    band: str = "sd",
) -> int:
    """Run every member not yet completed, then write the report. Returns the exit code:
    0 all completed, 1 some member failed, 130 interrupted (Ctrl-C, SIGTERM)."""
    name = sweep.name or sweep.graph.stem
    out = sweep.out or Path("sweeps") / name
    members = sweep.members()  # bounded and checked, like every variant, before anything runs
    expected, robots = check_variants(sweep)
    graphs = {v.label: sweep.graph_of(v) for v in sweep.variants}
    out.mkdir(parents=True, exist_ok=True)
    rundir.write_json(out / rundir.SWEEP_JSON, sweep.to_dict())
    rundir.folder(out, rundir.RUNS)
    tasks = []
    for member in members:
        run = rundir.member_run(out, member.id)
        state = _member_state(run, {**expected[member.variant], "seed": member.seed}, sweep.steps)
        if state != "completed":
            if state == "stale":
                rundir.remove_tree(run)  # another graph, or nothing to go on from
            robot = sweep.robot
            if member.variant in robots:  # its own robot file, kept in its run directory
                run.mkdir(parents=True, exist_ok=True)
                robot = str((run / rundir.ROBOT).resolve())
                rundir.write_text(run / rundir.ROBOT, robots[member.variant])
            tasks.append(
                Task(
                    member.id,
                    str(graphs[member.variant].resolve()),
                    member.overrides,
                    member.seed,
                    sweep.steps,
                    sweep.world,
                    str(run),
                    sweep.checkpoint_every,
                    resume=state == "resumable",
                    robot=robot,
                    robot_set=member.robot_set,
                )
            )
        run.mkdir(parents=True, exist_ok=True)
        rundir.write_json(run / rundir.MEMBER_JSON, member.plain())
    workers = workers or os.cpu_count() or 1
    resumed = sum(task.resume for task in tasks)
    print(
        f"{name}: {len(members)} members ({len(sweep.variants)} variant(s) x "
        f"{len(sweep.seeds)} seed(s)) x {sweep.steps:,} steps = "
        f"{len(members) * sweep.steps:,} steps, {len(members) - len(tasks)} already completed, "
        f"{len(tasks)} to run{f' ({resumed} from their checkpoints)' if resumed else ''} "
        f"({executor}, {workers} workers) -> {out}"
    )

    # The first signal stops the sweep (running members end as interrupted); further
    # signals wait until the members have written their directories and the report is out.
    with exits.Signals() as signals:
        try:
            with _progress(len(tasks), quiet) as tally:
                if executor == "ray":
                    run_ray(tasks, workers, address, tally, signals)
                elif tasks:
                    run_local(tasks, workers, tally, signals)
        except KeyboardInterrupt:
            pass
        with signals.held():
            from appraisal_flow.sweep.report import describe, write_report  # pandas, matplotlib

            summary = write_report(out, band)
    print(describe(summary, out))
    if signals.count:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return exits.INTERRUPTED
    return exits.OK if (summary["status"] == "completed").all() else exits.FAILED


def check_variants(sweep: Sweep) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """Validate every variant before anything runs: what a completed member's run.json
    holds, by variant, and the robot file each variant with ``robot_set`` runs on (text)."""
    with tempfile.TemporaryDirectory(prefix="sweep-robots-") as scratch:
        return _checked(sweep, Path(scratch))


def _checked(sweep: Sweep, scratch: Path) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    problems: list[Problem] = []
    expected, robots = {}, {}
    environments: dict[str, Assembly] = {}  # world -> a variant's run on it
    for i, variant in enumerate(sweep.variants):
        try:
            robot = sweep.robot
            if variant.robot_set:
                robots[variant.label] = robot_text(sweep.graph_of(variant), variant, robot)
                robot = str(scratch / f"{i}.yaml")
                Path(robot).write_text(robots[variant.label], encoding="utf-8")
            run = assemble(
                sweep.graph_of(variant),
                robot,
                sweep.world,
                variant.overrides,
                where=HERE,
                overrides_where=variant.where,
                steps=sweep.steps,
            )
        except UserError as exc:
            problems += [p for p in exc.problems if p not in problems]
            continue
        if run.world is not None:
            environments.setdefault(run.world, run)
        expected[variant.label] = {
            "graph_hash": rundir.graph_hash(run.spec),
            "world": run.world,
            "robot_set": variant.robot_set,
        }
    if problems:
        raise UserError(problems)
    for _, run in sorted(environments.items()):
        # a bad world file is bad input, found before any member runs
        env = run.open()
        if env is not None:
            env.close()
    return expected, robots


def _member_state(run: Path, expected: dict[str, Any], steps: int) -> str:
    """completed (nothing to do), resumable (go on from its checkpoint to ``steps``) or stale
    (start again: another graph or world, or no checkpoint)."""
    try:
        info = rundir.maybe_run(run)
    except UserError:  # not a run.json a run wrote: the member starts again
        return "stale"
    if info is None or not all(getattr(info, k) == v for k, v in expected.items()):
        return "stale"
    if info.status == "completed" and info.steps == steps:
        return "completed"
    done = info.steps_done
    if (
        not rundir.run_is_live(info)
        and rundir.has(run / rundir.CHECKPOINT)
        and done is not None
        and done < steps
    ):
        return "resumable"
    return "stale"


@contextmanager
def _progress(total: int, quiet: bool) -> Iterator[Tally]:
    """A rich bar over members: done / running / failed, members ended per minute and the
    steps/s of one member (``Tally``)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    columns = (
        TextColumn("[bold]members"),
        BarColumn(bar_width=20),
        TextColumn("{task.completed}/{task.total} done"),
        TextColumn("{task.fields[running]} running"),
        TextColumn("{task.fields[failed]} failed"),
        TextColumn("{task.fields[per_minute]:,.1f}/min"),
        TextColumn("{task.fields[member_rate]:,.0f} steps/s each"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, disable=quiet) as bar:
        fields = {"running": 0, "failed": 0, "per_minute": 0.0, "member_rate": 0.0}
        task = bar.add_task("sweep", total=total, **fields)

        def update(tally: Tally) -> None:
            bar.update(
                task,
                completed=tally.done,
                running=tally.running,
                failed=tally.failed,
                per_minute=tally.per_minute,
                member_rate=tally.member_rate,
            )

        yield Tally(total, update)
