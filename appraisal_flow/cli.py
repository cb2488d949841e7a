"""The ``appraisal-flow`` command: validate, render, blocks, run, world.

Exit codes: 0 ok, 1 the run failed, 2 bad input (graph, world, arguments), 130 interrupted
(Ctrl-C, SIGTERM). Anything a user can cause is reported as ``FILE:LINE:COL: message``,
never as a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import UnionType
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import yaml

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.overrides import split_assignment
from appraisal_flow.core.spec import GraphSpec, load_graph
from appraisal_flow.core.validate import Graph, validate
from appraisal_flow.data import bundled, bundled_names

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
COMMAND_LINE = "<command line>"
EXIT_OF_STATUS = {"completed": EXIT_OK, "interrupted": EXIT_INTERRUPTED, "failed": EXIT_FAILED}


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UserError as exc:
        for problem in exc.problems:
            print(problem, file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


# -- graphs ---------------------------------------------------------------------------


def graph_path(name: str) -> Path:
    """A graph file path, or the name of a bundled graph (``exp1``)."""
    path = Path(name)
    if path.is_file():
        return path
    found = bundled(name, "graphs")
    if found is not None:
        return found
    names = sorted(bundled_names("graphs"))
    raise UserError(
        Problem(
            Location(name), f"no graph file or bundled graph {name!r} (bundled: {', '.join(names)})"
        )
    )


def parse_set(items: list[str]) -> list[tuple[str, Any]]:
    """``block.param[.key...]=value`` pairs; the value is read as YAML (numbers, lists, ...)."""
    pairs = []
    for item in items:
        key, text = split_assignment(item)
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            value = text
        pairs.append((key, value))
    return pairs


def load(name: str, sets: list[str] | None = None) -> tuple[GraphSpec, Graph]:
    """Load, override and validate a graph.

    Blocks named by import path (``my_blocks:Leaky``) are found beside the graph file
    or in the current directory, as a user who keeps both together expects.
    """
    path = graph_path(name)
    for folder in (str(path.resolve().parent), str(Path.cwd())):
        if folder not in sys.path:
            sys.path.append(folder)
    spec = load_graph(path)
    spec.set_params((key, value, Location(COMMAND_LINE)) for key, value in parse_set(sets or []))
    return spec, validate(spec)


# -- commands -------------------------------------------------------------------------


def cmd_validate(args) -> int:
    """Everything ``run`` would check before its first step: the graph, its metrics against
    the simulator's own columns, the world file and the start pose."""
    from appraisal_flow.run import check_run_metrics, open_environment

    problems: list[Problem] = []
    for name in args.graphs:
        try:
            spec, graph = load(name)
            env = open_environment(spec, graph, args.world)
            try:
                check_run_metrics(spec, graph, env)
            finally:
                if env is not None:
                    env.close()
            print(f"{name}: ok ({len(graph.blocks)} blocks, {len(spec.connections)} connections)")
        except UserError as exc:
            problems += exc.problems
    if problems:
        raise UserError(problems)
    return EXIT_OK


def cmd_render(args) -> int:
    from appraisal_flow.render import RENDERERS

    _, graph = load(args.graph)
    text = RENDERERS[args.format](graph)
    if args.output:
        Path(args.output).write_text(text, encoding="utf-8")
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
        "environment": cls.environment,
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
    from appraisal_flow.run import RunSettings, resume_run, run_graph

    where = Location(COMMAND_LINE)
    for option in ("steps", "checkpoint_every"):
        value = getattr(args, option)
        if value is not None and value < 1:
            flag = "--" + option.replace("_", "-")
            raise UserError(Problem(where, f"{flag} must be >= 1, got {value}"))
    if args.seed < 0:
        raise UserError(Problem(where, f"--seed must be >= 0, got {args.seed}"))
    if args.resume is not None:
        given = [
            flag
            for flag, value in (
                ("GRAPH", args.graph),
                ("--set", args.set),
                ("--world", args.world),
                ("--out", args.out),
                ("--record", args.record),
                ("--load-state", args.load_state),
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
        spec, graph = load(args.graph, args.set)
        settings = RunSettings(
            steps=args.steps or DEFAULT_STEPS,
            seed=args.seed,
            world=args.world,
            out=args.out,
            gui=args.gui,
            debug=args.debug,
            record=args.record or [],
            progress=not args.quiet,
            initial_state=args.load_state,
            checkpoint_every=args.checkpoint_every,
            overrides=dict(parse_set(args.set)),
            report=not args.no_report,
        )
        result = run_graph(spec, graph, settings)
    print(result.summary)
    return EXIT_OF_STATUS[result.status]


DEFAULT_STEPS = 1000


def cmd_report(args) -> int:
    """report.html for a run directory: the run explorer (see appraisal_flow.reports.explorer)."""
    from appraisal_flow.reports.explorer import run_environment, write_run_report
    from appraisal_flow.run import run_is_live
    from appraisal_flow.rundir import read_json

    where = Location(str(args.directory))
    if not args.directory.is_dir():
        raise UserError(Problem(where, "no such folder"))
    info = read_json(args.directory / "run.json")
    if run_is_live(info):
        raise UserError(Problem(where, f"the run is still running (pid {info.get('pid')})"))
    env, note = run_environment(args.directory, info)
    try:
        path = write_run_report(args.directory, env, args.start, args.stop, args.output, note)
    finally:
        if env is not None:
            env.close()
    if note:
        print(f"note: {note}", file=sys.stderr)
    print(f"wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return EXIT_OK


def cmd_world_show(args) -> int:
    from appraisal_flow.sim.maps import save_world_map
    from appraisal_flow.sim.world import load_world

    world = load_world(args.world)
    save_world_map(world, Path(args.output))
    print(f"wrote {args.output}")
    return EXIT_OK


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="appraisal-flow", description="Emotion-based controllers as dataflow graphs."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("validate", help="check graphs; print FILE:LINE:COL for every problem")
    p.add_argument("graphs", nargs="+", metavar="GRAPH")
    p.add_argument("--world", metavar="NAME|FILE", help="check against this world instead")
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("render", help="draw a graph as mermaid, dot or svg")
    p.add_argument("graph", metavar="GRAPH")
    p.add_argument("--format", choices=["mermaid", "dot", "svg"], default="mermaid")
    p.add_argument("-o", "--output", metavar="FILE")
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("blocks", help="list every registered block with ports and params")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_blocks)

    p = sub.add_parser("run", help="run one episode and write a run directory")
    p.add_argument(
        "graph", metavar="GRAPH", nargs="?", help="a graph file or a bundled name (exp1, ...)"
    )
    p.add_argument("--world", metavar="NAME|FILE", help="overrides the graph's world")
    p.add_argument(
        "--steps",
        type=int,
        help=f"control steps (default {DEFAULT_STEPS}; with --resume: the total to reach)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--set", action="append", metavar="BLOCK.PARAM=VALUE", default=[])
    p.add_argument(
        "--record",
        action="append",
        metavar="BLOCK.PORT",
        help="also record this output port in the trace",
    )
    p.add_argument("--out", type=Path, metavar="DIR")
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
        "--resume",
        type=Path,
        metavar="DIR",
        help="continue an interrupted or shorter run in DIR from its checkpoint, to --steps",
    )
    p.add_argument("--no-report", action="store_true", help="do not write report.html")
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("report", help="write report.html, the run explorer, for a run directory")
    p.add_argument("directory", type=Path, metavar="RUN_DIR")
    p.add_argument(
        "--from", dest="start", type=int, metavar="STEP", help="first step of the trace shown"
    )
    p.add_argument(
        "--to",
        dest="stop",
        type=int,
        metavar="STEP",
        help="step after the last one shown (default: the run's end; the range defaults to "
        "the last 10,000 steps)",
    )
    p.add_argument("-o", "--output", type=Path, metavar="FILE", help="default RUN_DIR/report.html")
    p.set_defaults(func=cmd_report)

    p = sub.add_parser("world", help="worlds: show a top-down map")
    world_sub = p.add_subparsers(dest="world_command", required=True)
    show = world_sub.add_parser("show", help="draw a world from above")
    show.add_argument("world", metavar="NAME|FILE")
    show.add_argument("-o", "--output", default="map.png")
    show.set_defaults(func=cmd_world_show)

    from appraisal_flow.sweep import add_sweep_commands

    add_sweep_commands(sub)
    return parser


if __name__ == "__main__":
    sys.exit(main())
