"""The ``appraisal-flow`` command: validate, render, blocks, run, drive, report, world, sweep.

Exit codes (``appraisal_flow.exits``): 0 ok, 1 the run failed, 2 bad input (graph, world,
arguments), 130 interrupted (Ctrl-C, SIGTERM), 141 the output pipe closed. Anything a user
can cause is reported as ``FILE:LINE:COL: message`` (``<command line>: message`` for an
argument), never as a traceback.
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from types import UnionType
from typing import Annotated, Any, Literal, Union, get_args, get_origin

from appraisal_flow import exits
from appraisal_flow.core.errors import COMMAND_LINE, Problem, UserError

# Only the standard library above: what a command needs is imported inside it, under
# ``exits.command``, so a Ctrl-C during start-up is an exit 130 and not a traceback.

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = (
    exits.OK,
    exits.FAILED,
    exits.BAD_INPUT,
    exits.INTERRUPTED,
)


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit code."""
    return exits.command(lambda: _main(argv))


def _main(argv: list[str] | None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad argument (argparse said why)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    command: Command = args.command_of
    command.check_ranges(args)
    return command.run(args)


# -- graphs ---------------------------------------------------------------------------


def graph_path(name: str) -> Path:
    """A graph file path, or the name of a bundled graph (``exp1``)."""
    from appraisal_flow.core.files import resolve

    return resolve(name, "graph")


def check(
    name: str,
    world: str | None = None,
    sets: list[str] | None = None,
    robot: str | None = None,
    structure_only: bool = False,
):
    """Everything ``run`` checks before its first step: the run assembled (graph, robot,
    world, ``--set`` values: ``core.assembly.assemble``), its metrics against the
    simulator's own columns, the world built and the start pose. Returns the assembly.
    With ``structure_only``, what needs a module not installed is a note in
    ``graph.notes`` (``core.validate.validate``), not a problem."""
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.core.overrides import parse_set
    from appraisal_flow.reports.metric_checks import check_run_metrics

    run = assemble(name, robot, world, dict(parse_set(sets or [])), structure_only=structure_only)
    env = run.open()
    try:
        check_run_metrics(run.spec, run.graph, env)
    finally:
        if env is not None:
            env.close()
    return run


# -- commands -------------------------------------------------------------------------


def cmd_validate(args) -> int:
    """Every graph given, checked as ``run`` would; all problems of all of them reported.
    A check that needs a module not installed here (an optional extra) is a note: the
    graph's structure is valid, and what it needs to run is said. A robot or world file
    not there is said once, alone (every graph's check stops at it)."""
    problems: list[Problem] = []
    for name in args.graphs:
        try:
            run = check(name, args.world, args.set, args.robot, structure_only=True)
            blocks, connections = len(run.graph.blocks), len(run.spec.connections)
            print(f"{name}: ok ({blocks} blocks, {connections} connections)")
            for note in run.graph.notes:
                print(f"{note.location}: note: {note.message}")
        except UserError as exc:
            problems += [p for p in exc.problems if p not in problems]
    if problems:
        raise UserError(problems)
    return EXIT_OK


def cmd_render(args) -> int:
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.core.files import output_path
    from appraisal_flow.render import render

    target = output_path(args.output, "-o") if args.output else None
    graph = assemble(args.graph).graph
    text = render(graph, args.format, part=args.part, overview=args.overview)
    if target is not None:
        target.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)
    return EXIT_OK


def cmd_blocks(args) -> int:
    from appraisal_flow.core.block import registered_blocks

    catalogue = [_describe(name, cls) for name, cls in registered_blocks().items()]
    if args.json:
        print(json.dumps(catalogue, indent=2, default=str))
        return EXIT_OK
    for entry in catalogue:
        print(f"{entry['name']}: {entry['doc']}")
        for port in entry["inputs"]:
            print(f"    in  {port['name']}: {port['type']}")
        for port in entry["outputs"]:
            print(f"    out {port['name']}: {port['type']}")
        for state in entry["state"]:
            print(f"    state {state['name']}: {state['type']}  {state['doc']}".rstrip())
        for p in entry["params"]:
            bounds = f" {p['bounds']}" if p["bounds"] else ""
            print(f"    param {p['name']}: {p['type']} = {p['default']!r}{bounds}  {p['doc']}")
    return EXIT_OK


def _describe(name: str, cls) -> dict[str, Any]:
    params = []
    for pname, field in cls.Params.model_fields.items():
        bounds = " ".join(
            f"{attr} {getattr(m, attr)}"
            for m in field.metadata
            for attr in ("ge", "gt", "le", "lt")
            if hasattr(m, attr)
        )
        default = None if field.is_required() else field.get_default(call_default_factory=True)
        params.append(
            {
                "name": pname,
                "type": _type_name(field.annotation),
                "default": default,
                "required": field.is_required(),
                "bounds": bounds,
                "doc": field.description or "",
            }
        )
    return {
        "name": name,
        "class": f"{cls.__module__}:{cls.__qualname__}",
        "doc": (cls.__doc__ or "").strip().splitlines()[0] if cls.__doc__ else "",
        "inputs": [
            {"name": n, "type": p.type.describe(), "required": p.required}
            for n, p in cls.input_ports.items()
        ],
        "outputs": [{"name": n, "type": p.type.describe()} for n, p in cls.output_ports.items()],
        "state": [
            {"name": n, "type": s.type.describe(), "doc": s.doc}
            for n, s in cls.declared_state.items()
        ],
        "params": params,
    }


def _type_name(annotation: Any) -> str:
    """A param's type as a reader writes it: ``list[int] | None``, ``Literal['a', 'b']``."""
    origin, args = get_origin(annotation), get_args(annotation)
    if origin is Annotated:
        return _type_name(args[0])
    if origin in (Union, UnionType):
        return " | ".join(_type_name(a) for a in args)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin is not None:
        inner = ", ".join(_type_name(a) for a in args)
        return f"{getattr(origin, '__name__', str(origin))}[{inner}]"
    if annotation is type(None):
        return "None"
    return getattr(annotation, "__name__", str(annotation))


def cmd_run(args) -> int:
    from appraisal_flow.core.assembly import assemble
    from appraisal_flow.core.defaults import DEFAULT_STEPS
    from appraisal_flow.core.files import output_path
    from appraisal_flow.core.overrides import parse_set
    from appraisal_flow.run import RunSettings, resume_run, run_graph

    where = COMMAND_LINE
    if args.resume is not None:
        given = [
            flag
            for flag, value in (
                ("GRAPH", args.graph),
                ("--set", args.set),
                ("--world", args.world),
                ("--robot", args.robot),
                ("--out", args.out),
                ("--record", args.record),
                ("--load-state", args.load_state),
                ("--window", args.window),
            )
            if value
        ]
        if given:
            raise UserError(
                Problem(where, f"--resume continues a run as it was: drop {', '.join(given)}")
            )
        settings = RunSettings(
            steps=args.steps or 0,
            gui=args.gui,
            debug=args.debug,
            progress=not args.quiet,
            checkpoint_every=args.checkpoint_every,
            report=not args.no_report,
        )
        result = resume_run(args.resume, settings)
    else:
        if args.graph is None:
            raise UserError(Problem(where, "run needs a GRAPH (or --resume DIR)"))
        out = output_path(args.out, "--out", folder=True) if args.out is not None else None
        run = assemble(args.graph, args.robot, args.world, dict(parse_set(args.set)))
        unknown = [e for e in args.record or [] if run.graph.endpoint(e) is None]
        if unknown:
            names = ", ".join(unknown)
            raise UserError(Problem(where, f"--record {names}: not an output port of the graph"))
        settings = RunSettings(
            steps=args.steps or DEFAULT_STEPS,
            seed=args.seed,
            out=out,
            gui=args.gui,
            debug=args.debug,
            record=args.record or [],
            progress=not args.quiet,
            initial_state=args.load_state,
            checkpoint_every=args.checkpoint_every,
            report=not args.no_report,
            window=args.window,
        )
        result = run_graph(run, settings)
    return _ended(result)


def _ended(result) -> int:
    """Print a run's (or drive's) summary line; its exit code."""
    print(result.summary)
    if result.status == "completed" and result.signalled:
        return EXIT_INTERRUPTED  # a signal during the last writes: they ended, then it counts
    return exits.OF_STATUS[result.status]


def cmd_drive(args) -> int:
    """Drive the robot in a browser (appraisal_flow.drive): a run whose driver is a person."""
    from appraisal_flow.core.files import output_path
    from appraisal_flow.drive import DriveSettings, drive

    where = COMMAND_LINE
    if args.resume is not None:
        given = [
            flag
            for flag, value in (
                ("--graph", args.graph),
                ("--world", args.world),
                ("--robot", args.robot),
                ("--out", args.out),
                ("--show-map", args.show_map),
            )
            if value
        ]
        if given:
            raise UserError(
                Problem(where, f"--resume continues a drive as it was: drop {', '.join(given)}")
            )
        if not args.resume.is_dir():
            raise UserError(Problem(where, f"--resume {args.resume}: no such folder"))
    settings = DriveSettings(
        graph=args.graph,
        steps=args.steps,
        seed=args.seed,
        world=args.world,
        robot=args.robot,
        out=output_path(args.out, "--out", folder=True) if args.out is not None else None,
        port=args.port,
        open=args.open,
        show_map=args.show_map,
        resume=args.resume,
        report=not args.no_report,
    )
    return _ended(drive(settings, announce=lambda line: print(line, flush=True)))


def cmd_report(args) -> int:
    """report.html for a run directory: the run explorer (see appraisal_flow.reports.explorer)."""
    from appraisal_flow.core.errors import Location
    from appraisal_flow.core.files import output_path
    from appraisal_flow.reports.explorer import write_run_report
    from appraisal_flow.rundir import given_folder, killed, read_run, run_is_live

    where = Location(str(args.directory))
    target = output_path(args.output, "-o") if args.output is not None else None
    given_folder(args.directory, "a run's folder")
    info = read_run(args.directory)
    if run_is_live(info):
        raise UserError(Problem(where, f"the run is still running (pid {info.pid})"))
    if info.status == "running":
        print(f"{args.directory}: {killed(info)}", file=sys.stderr)
    path = write_run_report(args.directory, args.start, args.stop, target)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return EXIT_OK


def cmd_compare(args) -> int:
    """One table of the same measures per simulated minute for runs, drives and sweeps."""
    from appraisal_flow.compare import compare, markdown, print_table
    from appraisal_flow.core.files import output_path

    page = output_path(args.markdown, "--markdown") if args.markdown is not None else None
    headings, table = compare(args.runs)
    print_table(headings, table)
    if page is not None:
        page.write_text(markdown(headings, table), encoding="utf-8")
        print(f"-> {page}")
    return EXIT_OK


def cmd_world_show(args) -> int:
    """The world from above, as the robot's backend builds it (its ``world_map()``): any
    backend's world, drawn as a run's reports draw it."""
    from appraisal_flow.core.defaults import DEFAULT_DT, find_robot, find_world
    from appraisal_flow.core.environment import open_environment
    from appraisal_flow.core.files import output_path
    from appraisal_flow.reports.maps import save_map

    target = output_path(args.output, "-o")
    robot, world = find_robot(args.robot), find_world(args.world)
    env = open_environment(robot, world, dt=DEFAULT_DT)  # the map is the same at any dt
    try:
        save_map(env.world_map(), target)
    finally:
        env.close()
    print(f"wrote {args.output}")
    return EXIT_OK


class _Help(argparse.HelpFormatter):
    """Help that shows each option's default, where it has one worth showing."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        shown = not (default is None or default is False or default == [])
        shown = shown and default is not argparse.SUPPRESS
        if shown and "default" not in text and action.option_strings:
            text += " (default: %(default)s)"
        return text


class _Parser(argparse.ArgumentParser):
    """argparse with defaults in --help and a "did you mean" for a mistyped choice."""

    def __init__(self, *args: Any, **kwargs: Any):
        kwargs.setdefault("formatter_class", _Help)
        super().__init__(*args, **kwargs)

    def error(self, message: str):
        found = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if found:
            choices = re.findall(r"'([^']*)'", found[2])
            near = difflib.get_close_matches(found[1], choices, n=1)
            if near:
                message += f"; did you mean {near[0]!r}?"
        super().error(message)


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("appraisal-flow")
    except PackageNotFoundError:
        return "unknown"


def cmd_sweep(args) -> int:
    """Run a graph or a sweep file over seeds and param values (appraisal_flow.sweep)."""
    from appraisal_flow.core.defaults import DEFAULT_STEPS, find_robot, find_world
    from appraisal_flow.core.files import output_path
    from appraisal_flow.sweep import run_sweep
    from appraisal_flow.sweep.spec import (
        Sweep,
        combine,
        is_sweep_file,
        load_sweep,
        parse_seeds,
        parse_set_values,
        resolve_target,
    )

    robot = None if args.robot is None else str(find_robot(args.robot).resolve())
    find_world(args.world)  # both found before the sweep's graphs are checked against them
    cli_grid = parse_set_values(args.set)
    target = resolve_target(args.target)
    if is_sweep_file(target):
        sweep = load_sweep(target, cli_grid)
    else:
        sweep = Sweep(target, DEFAULT_STEPS, [0], combine([], cli_grid))
    if args.steps is not None:
        sweep.steps = args.steps
    if args.seeds is not None:
        try:
            sweep.seeds = parse_seeds(args.seeds)
        except ValueError as exc:
            raise UserError(Problem(COMMAND_LINE, f"--seeds: {exc}")) from None
    if args.checkpoint_every is not None:
        sweep.checkpoint_every = args.checkpoint_every
    if args.address and args.executor != "ray":
        message = "--address names a Ray cluster: use it with --executor ray"
        raise UserError(Problem(COMMAND_LINE, message))
    sweep.world = args.world or sweep.world
    sweep.robot = robot or sweep.robot
    if args.out is not None:
        sweep.out = output_path(args.out, "--out", folder=True)
    elif sweep.out is not None:
        sweep.out = output_path(sweep.out, "out", folder=True)
    return run_sweep(sweep, args.executor, args.workers, args.address, args.quiet, args.band)


def cmd_sweep_report(args) -> int:
    """A sweep's tables and plots again from its folder (and a reproduction page)."""
    from appraisal_flow.core.files import output_path
    from appraisal_flow.reports.figure3 import sweep_claims, write_claims
    from appraisal_flow.sweep.report import checked_code, describe, write_markdown, write_report

    page = output_path(args.markdown, "--markdown") if args.markdown is not None else None
    if page is None and args.allow_dirty:
        message = "--allow-dirty goes with --markdown PAGE (a page's figures)"
        raise UserError(Problem(COMMAND_LINE, message))
    if page is not None:  # members from uncommitted or unknown code: refused before writing
        checked_code(args.directory, args.allow_dirty)
    claims = sweep_claims(args.directory)  # checked before anything is written
    summary = write_report(args.directory, args.band)
    print(describe(summary, args.directory))
    if page is not None:
        write_markdown(args.directory, page, args.golden_steps, allow_dirty=args.allow_dirty)
        if claims is not None:  # Figure 3's claims, when the sweep file asks for them
            write_claims(args.directory, page, claims)
        print(f"-> {page}")
    return EXIT_OK


# -- the command line -------------------------------------------------------------------
# Every command's options in one table (``_commands``), each built the same way: argparse's
# flags and keywords, and for a whole number the range it takes (checked before the
# command runs: a located error, exit 2). An option several commands take is one function.


@dataclass(frozen=True)
class Option:
    flags: tuple[str, ...]
    settings: dict[str, Any]
    within: tuple[int, int, str] | None = None  # lowest, highest, and the range as said
    exclusive: str | None = None  # the options of one exclusive group share its name

    @property
    def dest(self) -> str:
        return self.settings.get("dest") or self.flags[-1].lstrip("-").replace("-", "_")


def option(*flags: str, within=None, exclusive=None, **settings: Any) -> Option:
    return Option(flags, settings, within, exclusive)


@dataclass(frozen=True)
class Command:
    name: str  # "world show": the subcommand show of world
    run: Callable[[argparse.Namespace], int]
    help: str
    options: list[Option]
    description: str | None = None

    def check_ranges(self, args: argparse.Namespace) -> None:
        """Each whole-number option inside its range, else a ``UserError`` naming it."""
        for o in self.options:
            value = getattr(args, o.dest)
            if o.within and value is not None and not o.within[0] <= value <= o.within[1]:
                message = f"{o.flags[-1]} must be in {o.within[2]}, got {value}"
                raise UserError(Problem(COMMAND_LINE, message))


def _commands() -> list[Command]:
    from appraisal_flow.core.defaults import (
        DEFAULT_STEPS,
        MAX_SEED,
        MAX_STEPS,
        MAX_WORKERS,
        SEED_RANGE,
    )

    steps = (1, MAX_STEPS, f"1..{MAX_STEPS:,}")

    def world(help: str) -> Option:
        return option("--world", metavar="NAME|FILE", help=help)

    def robot(help: str) -> Option:
        return option("--robot", metavar="NAME|FILE", help=help)

    def sets(help: str, metavar: str = "BLOCK.PARAM=VALUE") -> Option:
        return option("--set", action="append", metavar=metavar, default=[], help=help)

    def count(flag: str, help: str, **settings: Any) -> Option:
        """A number of steps: 1 to ``MAX_STEPS``."""
        return option(flag, type=int, help=help, within=steps, **settings)

    def flag(name: str, help: str) -> Option:
        return option(name, action="store_true", help=help)

    def band(help: str) -> Option:
        return option("--band", choices=["sd", "minmax"], default="sd", help=help)

    seed = option(
        "--seed",
        type=int,
        default=0,
        help="the run's random seed",
        within=(0, MAX_SEED, SEED_RANGE),
    )
    no_report = flag("--no-report", "do not write report.html")
    quiet = flag("--quiet", "no progress bar")
    return [
        Command(
            "validate",
            cmd_validate,
            "check graphs; print FILE:LINE:COL for every problem",
            [
                option("graphs", nargs="+", metavar="GRAPH"),
                world("check against this world instead"),
                robot("check against this robot instead"),
                sets("check with this override, as run --set applies it"),
            ],
        ),
        Command(
            "render",
            cmd_render,
            "draw a graph as mermaid, dot or svg",
            [
                option("graph", metavar="GRAPH"),
                option(
                    "--format",
                    choices=["mermaid", "dot", "svg"],
                    default="mermaid",
                    help="what to draw",
                ),
                option(
                    "--part",
                    metavar="NAME",
                    help="one part only: a subgraph or a block family (goals)",
                    exclusive="view",
                ),
                option(
                    "--overview", action="store_true", help="one node per part", exclusive="view"
                ),
                option("-o", "--output", metavar="FILE", help="write here instead of to stdout"),
            ],
        ),
        Command(
            "blocks",
            cmd_blocks,
            "list every registered block with ports and params",
            [flag("--json", "as JSON")],
        ),
        Command(
            "run",
            cmd_run,
            "run one episode and write a run directory",
            [
                option(
                    "graph",
                    metavar="GRAPH",
                    nargs="?",
                    help="a graph file or a bundled name (exp1, ...)",
                ),
                world("overrides the graph's world"),
                robot(
                    "the robot: a bundled one (khepera, epuck) or a robot file; default the graph's"
                ),
                count(
                    "--steps",
                    f"control steps (default {DEFAULT_STEPS}; with --resume: the total to reach)",
                ),
                seed,
                sets("override a param (nested: block.param.key=value)"),
                option(
                    "--record",
                    action="append",
                    metavar="BLOCK.PORT",
                    help="also record this output port in the trace",
                ),
                option(
                    "--out", type=Path, metavar="DIR", help="default: runs/<graph>-<time>-s<seed>"
                ),
                flag("--gui", "show the PyBullet window"),
                flag("--debug", "check every value against its port type"),
                quiet,
                option(
                    "--load-state",
                    type=Path,
                    metavar="STATE.NPZ",
                    help="start a new run from the learned block state of an earlier run "
                    "(its state.npz)",
                ),
                count(
                    "--checkpoint-every",
                    "write the whole run state to checkpoint.npz every N steps (always at the end)",
                    metavar="N",
                ),
                count(
                    "--window",
                    "count the metrics in windows of N steps (default: the graph's, made "
                    "smaller for a run shorter than 10 of them)",
                    metavar="N",
                ),
                option(
                    "--resume",
                    type=Path,
                    metavar="DIR",
                    help="continue an interrupted or shorter run in DIR from its checkpoint, "
                    "to --steps",
                ),
                no_report,
            ],
        ),
        Command(
            "drive",
            cmd_drive,
            "drive the robot yourself in a browser, as a run",
            [
                world("default: the --graph's world, else city"),
                robot("a bundled robot (khepera, epuck) or a robot file"),
                seed,
                count(
                    "--steps",
                    "control steps (default: five minutes of simulated time; with --resume: "
                    "the total to reach)",
                ),
                option(
                    "--out", type=Path, metavar="DIR", help="default: runs/drive-<time>-s<seed>"
                ),
                option(
                    "--port",
                    type=int,
                    default=0,
                    help="the port on 127.0.0.1; 0 picks any free one",
                    within=(0, 65535, "0..65535"),
                ),
                flag("--open", "open the page in the default browser"),
                flag(
                    "--show-map",
                    "show the world from above too (the experimenter's view; run.json records it)",
                ),
                option(
                    "--graph",
                    metavar="GRAPH",
                    help="run this model in the shadow on the same readings, recorded but not "
                    "driving",
                ),
                option(
                    "--resume",
                    type=Path,
                    metavar="DIR",
                    help="go on with the interrupted drive in DIR",
                ),
                no_report,
            ],
        ),
        Command(
            "report",
            cmd_report,
            "write report.html, the run explorer, for a run directory",
            [
                option("directory", type=Path, metavar="RUN_DIR"),
                option(
                    "--from",
                    dest="start",
                    type=int,
                    metavar="STEP",
                    help="first step of the trace shown (the page: RUN_DIR/report-FROM-TO.html)",
                ),
                option(
                    "--to",
                    dest="stop",
                    type=int,
                    metavar="STEP",
                    help="step after the last one shown (default: the run's end; the range "
                    "defaults to the last 10,000 steps)",
                ),
                option(
                    "-o",
                    "--output",
                    type=Path,
                    metavar="FILE",
                    help="default RUN_DIR/report.html, or RUN_DIR/report-FROM-TO.html for a "
                    "range chosen",
                ),
            ],
            description="Write RUN_DIR/report.html, the run explorer, again. With --from or "
            "--to the page of that range goes beside it as RUN_DIR/report-FROM-TO.html, and "
            "the run's report.html stays as it was.",
        ),
        Command(
            "compare",
            cmd_compare,
            "one table of the same measures per minute for runs, drives and sweeps",
            [
                option(
                    "runs",
                    nargs="+",
                    type=Path,
                    metavar="RUN_OR_SWEEP",
                    help="a run's folder (run or drive --out, a sweep member) or a sweep's "
                    "(sweep --out)",
                ),
                option("--markdown", type=Path, metavar="FILE", help="also write the table here"),
            ],
            description="One table of the same measures per minute of simulated time, counted "
            "from the supervisor's columns, for any mix of runs, drives and sweeps. A folder "
            "of runs (a study: study/alice, study/bob, each a drive's --out) is not one of "
            "them: give each run, as the shell does for study/*.",
        ),
        Command(
            "world show",
            cmd_world_show,
            "draw a world from above",
            [
                option("world", metavar="NAME|FILE"),
                option(
                    "--robot",
                    metavar="NAME|FILE",
                    help="whose backend builds the world (default: khepera)",
                ),
                option("-o", "--output", default="map.png", help="the PNG to write"),
            ],
        ),
        Command(
            "sweep",
            cmd_sweep,
            "run a graph over seeds and param values in parallel",
            [
                option(
                    "target",
                    metavar="GRAPH_OR_SWEEP_FILE",
                    help="a graph (file or bundled name) or a sweep file (graphs/sweeps/*.yaml)",
                ),
                option("--seeds", metavar="SEEDS", help="0-9, or 0,3,7 (default: 0)"),
                sets(
                    "a grid axis: commas separate values, a YAML list [1,2] is one value",
                    metavar="BLOCK.PARAM=V1,V2",
                ),
                count("--steps", f"steps per member (default {DEFAULT_STEPS})"),
                world("overrides the graph's world"),
                robot("overrides the graph's robot"),
                count(
                    "--checkpoint-every",
                    "each member checkpoints every N steps, so a stopped sweep resumes members "
                    "where they were (default 10000)",
                    metavar="N",
                ),
                option(
                    "--executor",
                    choices=["local", "ray"],
                    default="local",
                    help="local processes, or Ray tasks (pip install 'appraisal-flow[ray]')",
                ),
                option(
                    "--workers",
                    type=int,
                    metavar="K",
                    help="parallel members (default: cores)",
                    within=(1, MAX_WORKERS, f"1..{MAX_WORKERS:,}"),
                ),
                option(
                    "--address", metavar="ADDR", help="an existing Ray cluster (--executor ray)"
                ),
                option("--out", type=Path, metavar="DIR", help="default: sweeps/<graph or sweep>"),
                band("plot band: mean +- 1 sd (default) or min to max over seeds"),
                quiet,
            ],
        ),
        Command(
            "sweep-report",
            cmd_sweep_report,
            "rebuild a sweep's tables and plots from DIR",
            [
                option("directory", type=Path, metavar="DIR"),
                band("plot band: +- 1 sd or min to max"),
                option(
                    "--markdown",
                    type=Path,
                    metavar="PAGE",
                    help="also write the sweep's tables and figure into PAGE (a reproduction page)",
                ),
                count(
                    "--golden-steps",
                    "steps of the first member the page states for the golden test",
                    default=100_000,
                    metavar="N",
                ),
                flag(
                    "--allow-dirty",
                    "write the page even from members whose code is uncommitted (+dirty) or not "
                    "a commit of this checkout's history; the page names them",
                ),
            ],
        ),
    ]


GROUPS = {"world": "worlds: show a top-down map"}  # commands with subcommands


def _parser() -> argparse.ArgumentParser:
    """The command line from ``_commands``: one subparser per command, built one way."""
    parser = _Parser(
        prog="appraisal-flow", description="Emotion-based controllers as dataflow graphs."
    )
    parser.add_argument("--version", action="version", version=f"appraisal-flow {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    groups: dict[str, Any] = {}
    for command in _commands():
        group, _, name = command.name.rpartition(" ")
        within = sub
        if group:
            if group not in groups:
                p = sub.add_parser(group, help=GROUPS[group])
                dest = f"{group}_command"
                groups[group] = p.add_subparsers(dest=dest, required=True, parser_class=_Parser)
            within = groups[group]
        p = within.add_parser(name, help=command.help, description=command.description)
        exclusive: dict[str, Any] = {}
        for o in command.options:
            target = p
            if o.exclusive is not None:
                if o.exclusive not in exclusive:
                    exclusive[o.exclusive] = p.add_mutually_exclusive_group()
                target = exclusive[o.exclusive]
            target.add_argument(*o.flags, **o.settings)
        p.set_defaults(command_of=command)
    return parser


if __name__ == "__main__":
    sys.exit(main())
