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

import argparse
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from appraisal_flow import exits, rundir
from appraisal_flow.core.errors import Problem, UserError
from appraisal_flow.core.files import find_given, output_path
from appraisal_flow.core.validate import check_steps
from appraisal_flow.sweep.execute import Tally, Task, run_local, run_ray
from appraisal_flow.sweep.spec import (
    HERE,
    MAX_STEPS,
    Sweep,
    build_graph,
    combine,
    is_sweep_file,
    load_sweep,
    parse_seeds,
    parse_set_values,
    resolve_target,
    robot_file,
)

DEFAULT_STEPS = 1000
MAX_WORKERS = 256  # parallel members on one machine

__all__ = ["Sweep", "add_sweep_commands", "check_variants", "load_sweep", "run_sweep"]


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
    environments = {}  # world -> a variant's graph that runs on it
    for i, variant in enumerate(sweep.variants):
        try:
            robot = sweep.robot
            if variant.robot_set:
                robots[variant.label] = robot_file(sweep.graph_of(variant), variant, robot)
                robot = str(scratch / f"{i}.yaml")
                Path(robot).write_text(robots[variant.label], encoding="utf-8")
            spec, graph = build_graph(sweep.graph_of(variant), variant, robot)
            check_steps(graph, sweep.steps)
        except UserError as exc:
            problems += [p for p in exc.problems if p not in problems]
            continue
        world = sweep.world or spec.world
        if graph.environment and world is None:
            problems.append(
                Problem(
                    HERE,
                    f"{sweep.graph_of(variant)}: the graph wires the robot (env) but "
                    "names no world: add 'world:' or pass --world",
                )
            )
        if graph.environment and world is not None:
            environments.setdefault(world, (spec, graph))
        expected[variant.label] = {
            "graph_hash": rundir.graph_hash(spec),
            "world": world if graph.environment else None,
            "robot_set": variant.robot_set,
        }
    if problems:
        raise UserError(problems)
    from appraisal_flow.run import open_environment

    for world, (spec, graph) in sorted(environments.items()):
        # a bad world file is bad input, found before any member runs
        open_environment(spec, graph, world).close()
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


# -- command line ---------------------------------------------------------------------------


def cmd_sweep(args: argparse.Namespace) -> int:
    find_given(args.robot, args.world)  # before the sweep's graphs are checked
    cli_grid = parse_set_values(args.set)
    target = resolve_target(args.target)
    if is_sweep_file(target):
        sweep = load_sweep(target, cli_grid)
    else:
        sweep = Sweep(target, DEFAULT_STEPS, [0], combine([], cli_grid))
    for flag, value, high in (
        ("--steps", args.steps, MAX_STEPS),
        ("--checkpoint-every", args.checkpoint_every, MAX_STEPS),
        ("--workers", args.workers, MAX_WORKERS),
    ):
        if value is not None and not 1 <= value <= high:
            raise UserError(Problem(HERE, f"{flag} must be in 1..{high:,}, got {value}"))
    if args.steps is not None:
        sweep.steps = args.steps
    if args.seeds is not None:
        try:
            sweep.seeds = parse_seeds(args.seeds)
        except ValueError as exc:
            raise UserError(Problem(HERE, f"--seeds: {exc}")) from None
    if args.checkpoint_every is not None:
        sweep.checkpoint_every = args.checkpoint_every
    if args.address and args.executor != "ray":
        raise UserError(Problem(HERE, "--address names a Ray cluster: use it with --executor ray"))
    sweep.world = args.world or sweep.world
    if args.robot is not None:
        from appraisal_flow.core.files import resolve

        sweep.robot = str(resolve(args.robot, "robot").resolve())
    if args.out is not None:
        sweep.out = output_path(args.out, "--out", folder=True)
    elif sweep.out is not None:
        sweep.out = output_path(sweep.out, "out", folder=True)
    return run_sweep(sweep, args.executor, args.workers, args.address, args.quiet, args.band)


def cmd_sweep_report(args: argparse.Namespace) -> int:
    from appraisal_flow.reports.figure3 import sweep_claims, write_claims
    from appraisal_flow.sweep.report import describe, write_report

    page = output_path(args.markdown, "--markdown") if args.markdown is not None else None
    if not 1 <= args.golden_steps <= MAX_STEPS:
        message = f"--golden-steps must be in 1..{MAX_STEPS:,}, got {args.golden_steps}"
        raise UserError(Problem(HERE, message))
    if page is None and args.allow_dirty:
        raise UserError(Problem(HERE, "--allow-dirty goes with --markdown PAGE (a page's figures)"))
    if page is not None:  # members from uncommitted or unknown code: refused before writing
        from appraisal_flow.sweep.report import checked_code

        checked_code(args.directory, args.allow_dirty)
    claims = sweep_claims(args.directory)  # checked before anything is written
    summary = write_report(args.directory, args.band)
    print(describe(summary, args.directory))
    if page is not None:
        from appraisal_flow.sweep.report import write_markdown

        write_markdown(args.directory, page, args.golden_steps, allow_dirty=args.allow_dirty)
        if claims is not None:  # Figure 3's claims, when the sweep file asks for them
            write_claims(args.directory, page, claims)
        print(f"-> {page}")
    return exits.OK


def add_sweep_commands(subparsers: Any) -> None:
    """Add ``sweep`` and ``sweep-report`` to the CLI's argparse subparsers."""
    p = subparsers.add_parser("sweep", help="run a graph over seeds and param values in parallel")
    p.add_argument(
        "target",
        metavar="GRAPH_OR_SWEEP_FILE",
        help="a graph (file or bundled name) or a sweep file (graphs/sweeps/*.yaml)",
    )
    p.add_argument("--seeds", metavar="SEEDS", help="0-9, or 0,3,7 (default: 0)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="BLOCK.PARAM=V1,V2",
        help="a grid axis: commas separate values, a YAML list [1,2] is one value",
    )
    p.add_argument("--steps", type=int, help=f"steps per member (default {DEFAULT_STEPS})")
    p.add_argument("--world", metavar="NAME|FILE", help="overrides the graph's world")
    p.add_argument("--robot", metavar="NAME|FILE", help="overrides the graph's robot")
    p.add_argument(
        "--checkpoint-every",
        type=int,
        metavar="N",
        help="each member checkpoints every N steps, so a stopped sweep resumes members "
        "where they were (default 10000)",
    )
    p.add_argument(
        "--executor",
        choices=["local", "ray"],
        default="local",
        help="local processes, or Ray tasks (pip install 'appraisal-flow[ray]')",
    )
    p.add_argument("--workers", type=int, metavar="K", help="parallel members (default: cores)")
    p.add_argument("--address", metavar="ADDR", help="an existing Ray cluster (--executor ray)")
    p.add_argument("--out", type=Path, metavar="DIR", help="default: sweeps/<graph or sweep>")
    p.add_argument(
        "--band",
        choices=["sd", "minmax"],
        default="sd",
        help="plot band: mean +- 1 sd (default) or min to max over seeds",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_sweep)

    p = subparsers.add_parser("sweep-report", help="rebuild a sweep's tables and plots from DIR")
    p.add_argument("directory", type=Path, metavar="DIR")
    p.add_argument(
        "--band", choices=["sd", "minmax"], default="sd", help="plot band: +- 1 sd or min to max"
    )
    p.add_argument(
        "--markdown",
        type=Path,
        metavar="PAGE",
        help="also write the sweep's tables and figure into PAGE (a reproduction page)",
    )
    p.add_argument(
        "--golden-steps",
        type=int,
        default=100_000,
        metavar="N",
        help="steps of the first member the page states for the golden test",
    )
    p.add_argument(
        "--allow-dirty",
        action="store_true",
        help="write the page even from members whose code is uncommitted (+dirty) or not a "
        "commit of this checkout's history; the page names them",
    )
    p.set_defaults(func=cmd_sweep_report)
