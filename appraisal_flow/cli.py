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
DEFAULT_STEPS = 1000
MAX_STEPS = 10**12  # control steps of one run (a million simulated years at 32 ms)
MAX_SEED = 2**63 - 1  # seeds are whole numbers that fit in 64 bits


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit code."""
    return exits.command(lambda: _main(argv))


def _main(argv: list[str] | None) -> int:
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a bad argument (argparse said why)
        return exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    return args.func(args)


# -- graphs ---------------------------------------------------------------------------


def graph_path(name: str) -> Path:
    """A graph file path, or the name of a bundled graph (``exp1``)."""
    from appraisal_flow.core.files import resolve

    return resolve(name, "graph")


def load(
    name: str,
    sets: list[str] | None = None,
    robot: str | None = None,
    structure_only: bool = False,
):
    """Load, override and validate a graph against a robot (``--robot``, else the graph's):
    (spec, graph). With ``structure_only``, what needs a module not installed is a note in
    ``graph.notes`` (``core.validate.validate``), not a problem.

    Blocks named by import path (``my_blocks:Leaky``) are found beside the graph file
    or in the current directory, as a user who keeps both together expects.
    """
    from appraisal_flow.core.block import find_blocks_beside
    from appraisal_flow.core.overrides import parse_set
    from appraisal_flow.core.spec import load_graph
    from appraisal_flow.core.validate import validate

    path = graph_path(name)
    find_blocks_beside(path)
    spec = load_graph(path)
    spec.set_params((key, value, COMMAND_LINE) for key, value in parse_set(sets or []))
    return spec, validate(spec, robot, structure_only)


def check(
    name: str,
    world: str | None = None,
    sets: list[str] | None = None,
    robot: str | None = None,
    structure_only: bool = False,
):
    """Everything ``run`` checks before its first step: the graph with its overrides, its
    metrics against the simulator's own columns, the world file and the start pose.
    Returns (spec, graph); ``structure_only`` as in ``load``."""
    from appraisal_flow.reports.metric_checks import check_run_metrics
    from appraisal_flow.run import open_environment

    spec, graph = load(name, sets, robot, structure_only)
    env = open_environment(spec, graph, world)
    try:
        check_run_metrics(spec, graph, env)
    finally:
        if env is not None:
            env.close()
    return spec, graph


# -- commands -------------------------------------------------------------------------


def cmd_validate(args) -> int:
    """Every graph given, checked as ``run`` would; all problems of all of them reported.
    A check that needs a module not installed here (an optional extra) is a note: the
    graph's structure is valid, and what it needs to run is said."""
    from appraisal_flow.core.files import find_given

    find_given(args.robot, args.world)
    problems: list[Problem] = []
    for name in args.graphs:
        try:
            spec, graph = check(name, args.world, args.set, args.robot, structure_only=True)
            print(f"{name}: ok ({len(graph.blocks)} blocks, {len(spec.connections)} connections)")
            for note in graph.notes:
                print(f"{note.location}: note: {note.message}")
        except UserError as exc:
            problems += exc.problems
    if problems:
        raise UserError(problems)
    return EXIT_OK


def cmd_render(args) -> int:
    from appraisal_flow.core.files import output_path
    from appraisal_flow.render import render

    target = output_path(args.output, "-o") if args.output else None
    _, graph = load(args.graph)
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
    from appraisal_flow.core.files import find_given, output_path
    from appraisal_flow.core.overrides import parse_set
    from appraisal_flow.run import RunSettings, resume_run, run_graph

    where = COMMAND_LINE
    for option, high in (
        ("steps", MAX_STEPS),
        ("checkpoint_every", MAX_STEPS),
        ("window", MAX_STEPS),
    ):
        value = getattr(args, option)
        if value is not None and not 1 <= value <= high:
            flag = "--" + option.replace("_", "-")
            raise UserError(Problem(where, f"{flag} must be in 1..{high:,}, got {value}"))
    if not 0 <= args.seed <= MAX_SEED:
        raise UserError(Problem(where, f"--seed must be in 0..2**63-1, got {args.seed}"))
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
        find_given(args.robot, args.world)
        spec, graph = load(args.graph, args.set, args.robot)
        unknown = [e for e in args.record or [] if graph.endpoint(e) is None]
        if unknown:
            names = ", ".join(unknown)
            raise UserError(Problem(where, f"--record {names}: not an output port of the graph"))
        settings = RunSettings(
            steps=args.steps or DEFAULT_STEPS,
            seed=args.seed,
            world=args.world,
            out=out,
            gui=args.gui,
            debug=args.debug,
            record=args.record or [],
            progress=not args.quiet,
            initial_state=args.load_state,
            checkpoint_every=args.checkpoint_every,
            overrides=dict(parse_set(args.set)),
            report=not args.no_report,
            window=args.window,
        )
        result = run_graph(spec, graph, settings)
    print(result.summary)
    if result.status == "completed" and result.signalled:
        return EXIT_INTERRUPTED  # a signal during the last writes: they ended, then it counts
    return exits.OF_STATUS[result.status]


def cmd_drive(args) -> int:
    """Drive the robot in a browser (appraisal_flow.drive): a run whose driver is a person."""
    from appraisal_flow.core.files import find_given, output_path
    from appraisal_flow.drive import DriveSettings, drive

    where = COMMAND_LINE
    if args.steps is not None and not 1 <= args.steps <= MAX_STEPS:
        raise UserError(Problem(where, f"--steps must be in 1..{MAX_STEPS:,}, got {args.steps}"))
    if not 0 <= args.seed <= MAX_SEED:
        raise UserError(Problem(where, f"--seed must be in 0..2**63-1, got {args.seed}"))
    if not 0 <= args.port <= 65535:
        raise UserError(Problem(where, f"--port must be in 0..65535, got {args.port}"))
    model = None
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
    else:
        find_given(args.robot, args.world)
    if args.resume is None and args.graph is not None:
        model, _ = load(args.graph, [], args.robot)
    settings = DriveSettings(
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
    result = drive(model, settings, announce=lambda line: print(line, flush=True))
    print(result.summary)
    if result.status == "completed" and result.signalled:
        return EXIT_INTERRUPTED
    return exits.OF_STATUS[result.status]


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
    from appraisal_flow.core.files import output_path
    from appraisal_flow.reports.maps import save_map
    from appraisal_flow.sim.maps import world_map
    from appraisal_flow.sim.world import load_world

    target = output_path(args.output, "-o")
    save_map(world_map(load_world(args.world)), target)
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


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="appraisal-flow", description="Emotion-based controllers as dataflow graphs."
    )
    parser.add_argument("--version", action="version", version=f"appraisal-flow {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("validate", help="check graphs; print FILE:LINE:COL for every problem")
    p.add_argument("graphs", nargs="+", metavar="GRAPH")
    p.add_argument("--world", metavar="NAME|FILE", help="check against this world instead")
    p.add_argument("--robot", metavar="NAME|FILE", help="check against this robot instead")
    p.add_argument(
        "--set",
        action="append",
        metavar="BLOCK.PARAM=VALUE",
        default=[],
        help="check with this override, as run --set applies it",
    )
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("render", help="draw a graph as mermaid, dot or svg")
    p.add_argument("graph", metavar="GRAPH")
    p.add_argument(
        "--format", choices=["mermaid", "dot", "svg"], default="mermaid", help="what to draw"
    )
    view = p.add_mutually_exclusive_group()
    view.add_argument(
        "--part", metavar="NAME", help="one part only: a subgraph or a block family (goals)"
    )
    view.add_argument("--overview", action="store_true", help="one node per part")
    p.add_argument("-o", "--output", metavar="FILE", help="write here instead of to stdout")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("blocks", help="list every registered block with ports and params")
    p.add_argument("--json", action="store_true", help="as JSON")
    p.set_defaults(func=cmd_blocks)

    p = sub.add_parser("run", help="run one episode and write a run directory")
    p.add_argument(
        "graph", metavar="GRAPH", nargs="?", help="a graph file or a bundled name (exp1, ...)"
    )
    p.add_argument("--world", metavar="NAME|FILE", help="overrides the graph's world")
    p.add_argument(
        "--robot",
        metavar="NAME|FILE",
        help="the robot: a bundled one (khepera, epuck) or a robot file; default the graph's",
    )
    p.add_argument(
        "--steps",
        type=int,
        help=f"control steps (default {DEFAULT_STEPS}; with --resume: the total to reach)",
    )
    p.add_argument("--seed", type=int, default=0, help="the run's random seed")
    p.add_argument(
        "--set",
        action="append",
        metavar="BLOCK.PARAM=VALUE",
        default=[],
        help="override a param (nested: block.param.key=value)",
    )
    p.add_argument(
        "--record",
        action="append",
        metavar="BLOCK.PORT",
        help="also record this output port in the trace",
    )
    p.add_argument("--out", type=Path, metavar="DIR", help="default: runs/<graph>-<time>-s<seed>")
    p.add_argument("--gui", action="store_true", help="show the PyBullet window")
    p.add_argument("--debug", action="store_true", help="check every value against its port type")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--load-state",
        type=Path,
        metavar="STATE.NPZ",
        help="start a new run from the learned block state of an earlier run (its state.npz)",
    )
    p.add_argument(
        "--checkpoint-every",
        type=int,
        metavar="N",
        help="write the whole run state to checkpoint.npz every N steps (always at the end)",
    )
    p.add_argument(
        "--window",
        type=int,
        metavar="N",
        help="count the metrics in windows of N steps (default: the graph's, made smaller "
        "for a run shorter than 10 of them)",
    )
    p.add_argument(
        "--resume",
        type=Path,
        metavar="DIR",
        help="continue an interrupted or shorter run in DIR from its checkpoint, to --steps",
    )
    p.add_argument("--no-report", action="store_true", help="do not write report.html")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("drive", help="drive the robot yourself in a browser, as a run")
    p.add_argument("--world", metavar="NAME|FILE", help="default: the --graph's world, else city")
    p.add_argument(
        "--robot", metavar="NAME|FILE", help="a bundled robot (khepera, epuck) or a robot file"
    )
    p.add_argument("--seed", type=int, default=0, help="the run's random seed")
    p.add_argument(
        "--steps",
        type=int,
        help="control steps (default: five minutes of simulated time; with --resume: the "
        "total to reach)",
    )
    p.add_argument("--out", type=Path, metavar="DIR", help="default: runs/drive-<time>-s<seed>")
    p.add_argument(
        "--port", type=int, default=0, help="the port on 127.0.0.1; 0 picks any free one"
    )
    p.add_argument("--open", action="store_true", help="open the page in the default browser")
    p.add_argument(
        "--show-map",
        action="store_true",
        help="show the world from above too (the experimenter's view; run.json records it)",
    )
    p.add_argument(
        "--graph",
        metavar="GRAPH",
        help="run this model in the shadow on the same readings, recorded but not driving",
    )
    p.add_argument(
        "--resume", type=Path, metavar="DIR", help="go on with the interrupted drive in DIR"
    )
    p.add_argument("--no-report", action="store_true", help="do not write report.html")
    p.set_defaults(func=cmd_drive)

    p = sub.add_parser(
        "report",
        help="write report.html, the run explorer, for a run directory",
        description="Write RUN_DIR/report.html, the run explorer, again. With --from or --to "
        "the page of that range goes beside it as RUN_DIR/report-FROM-TO.html, and the run's "
        "report.html stays as it was.",
    )
    p.add_argument("directory", type=Path, metavar="RUN_DIR")
    p.add_argument(
        "--from",
        dest="start",
        type=int,
        metavar="STEP",
        help="first step of the trace shown (the page: RUN_DIR/report-FROM-TO.html)",
    )
    p.add_argument(
        "--to",
        dest="stop",
        type=int,
        metavar="STEP",
        help="step after the last one shown (default: the run's end; the range defaults to "
        "the last 10,000 steps)",
    )
    p.add_argument(
        "-o",
        "--output",
        type=Path,
        metavar="FILE",
        help="default RUN_DIR/report.html, or RUN_DIR/report-FROM-TO.html for a range chosen",
    )
    p.set_defaults(func=cmd_report)

    p = sub.add_parser(
        "compare",
        help="one table of the same measures per minute for runs, drives and sweeps",
        description="One table of the same measures per minute of simulated time, counted "
        "from the supervisor's columns, for any mix of runs, drives and sweeps. A folder of "
        "runs (a study: study/alice, study/bob, each a drive's --out) is not one of them: "
        "give each run, as the shell does for study/*.",
    )
    p.add_argument(
        "runs",
        nargs="+",
        type=Path,
        metavar="RUN_OR_SWEEP",
        help="a run's folder (run or drive --out, a sweep member) or a sweep's (sweep --out)",
    )
    p.add_argument("--markdown", type=Path, metavar="FILE", help="also write the table here")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("world", help="worlds: show a top-down map")
    world_sub = p.add_subparsers(dest="world_command", required=True, parser_class=_Parser)
    show = world_sub.add_parser("show", help="draw a world from above")
    show.add_argument("world", metavar="NAME|FILE")
    show.add_argument("-o", "--output", default="map.png", help="the PNG to write")
    show.set_defaults(func=cmd_world_show)

    from appraisal_flow.sweep import add_sweep_commands

    add_sweep_commands(sub)
    return parser


if __name__ == "__main__":
    sys.exit(main())
