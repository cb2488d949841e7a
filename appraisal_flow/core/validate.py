"""Validation: a declared ``GraphSpec`` becomes a checked, immutable ``Graph`` ready to compile.

Stages, each run on whatever the earlier ones left standing so that one pass reports every
problem of a file (a bad param in one block and a cycle elsewhere come out together):
resolve (block types, params, rates), wire (ports exist, each input fed once, required
inputs fed; the reserved node ``env`` offers the robot's sensors as outputs and takes
its motors as inputs, typed by the robot file), order (no cycle without a delay; a
topological order), type (resolve every port and state type, check both ends of every
connection). A ``Graph`` holds no live
blocks: each ``Runner`` builds its own from the ``BlockInfo`` descriptions.
"""

from __future__ import annotations

import difflib
from collections import deque
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

import networkx as nx
import numpy as np
from pydantic import ValidationError

from appraisal_flow.core.block import Block, BlockParams, In, Out, UnknownBlockType, block_class
from appraisal_flow.core.defaults import find_robot
from appraisal_flow.core.environment import ENV, EnvironmentPorts, robot_ports
from appraisal_flow.core.errors import Location, Problem, Problems
from appraisal_flow.core.overrides import apply_overrides
from appraisal_flow.core.ports import PortType, compatible
from appraisal_flow.core.spec import BlockSpec, Connection, GraphSpec
from appraisal_flow.core.state import ResolvedState
from appraisal_flow.core.yamlio import dotted_path, locate, problems_of

MAX_EVERY = 1_000_000


@dataclass(frozen=True)
class BlockInfo:
    """One validated block: class, params, resolved port and state types, rate.

    ``build()`` makes a fresh live block with these types; nothing here is ever stepped.
    """

    name: str
    cls: type[Block]
    params: BlockParams
    inputs: Mapping[str, PortType]
    outputs: Mapping[str, PortType]
    state: Mapping[str, ResolvedState]
    every: int = 1
    offset: int = 0

    @property
    def type_name(self) -> str:
        return self.cls.type_name

    @property
    def input_ports(self) -> dict[str, In]:
        return self.cls.input_ports

    @property
    def output_ports(self) -> dict[str, Out]:
        return self.cls.output_ports

    def build(self) -> Block:
        block = self.cls(self.params, name=self.name)
        block.inputs = dict(self.inputs)
        block.outputs = dict(self.outputs)
        block.state_types = dict(self.state)
        return block


@dataclass(frozen=True)
class Graph:
    """A validated graph: block descriptions, resolved types, an execution order."""

    spec: GraphSpec
    blocks: Mapping[str, BlockInfo]
    order: tuple[str, ...]
    feeds: Mapping[tuple[str, str], Connection]  # (block, input port) -> its connection
    environment: EnvironmentPorts | None  # the robot's ports, if the graph wires env
    port_types: Mapping[str, PortType] = field(default_factory=dict)  # "block.port" -> type
    notes: tuple[Problem, ...] = ()  # checks left out (``structure_only``): what needs what

    @property
    def output_ports(self) -> set[str]:
        """Every output port as ``block.port``: what can be recorded or summarised."""
        return set(self.port_types)

    def endpoint(self, text: str) -> tuple[str, int | None] | None:
        """What ``text`` names: (``block.port``, entry index or None), or None.

        Accepts ``block.port``, a subgraph's exposed output (``seq.significance``) and one
        named entry of a vector port (``body.pattern.front``, or ``ir.values.3``).
        """
        text = self.spec.outputs.get(text, text)
        if text in self.port_types:
            return text, None
        port, _, entry = text.rpartition(".")
        port = self.spec.outputs.get(port, port)
        t = self.port_types.get(port)
        if t is None:
            return None
        index = t.entry(entry)
        return None if index is None else (port, index)


def validate(
    spec: GraphSpec, robot: EnvironmentPorts | str | None = None, structure_only: bool = False
) -> Graph:
    """Check a spec; raises ``GraphError`` listing every problem found in one pass.

    A graph that wires ``env`` is checked against ``robot``: its ports, or a bundled robot's
    name or a robot file (default: the graph's ``robot:``, else ``core.defaults.DEFAULT_ROBOT``).

    With ``structure_only`` (``validate``, the docs), a block's check that needs a module
    not installed here (an optional extra: the policy block's model file needs ``rl``) is
    left out and said in ``Graph.notes``; the rest of the graph is checked as ever. Such a
    graph does not run here: run and sweep validate without it, and refuse it."""
    problems = Problems(notes=[] if structure_only else None)
    environment = _environment(spec, robot, problems)  # a robot not found: said alone
    prototypes, rates = _resolve_blocks(spec, problems)
    if environment is not None:
        prototypes[ENV] = _environment_block(environment)
        rates[ENV] = (1, 0)
    feeds = _wire(spec, prototypes, problems)
    order = _order(spec, problems)
    infos = _resolve_types(spec, prototypes, rates, feeds, problems)
    infos.pop(ENV, None)
    port_types = {
        f"{name}.{port}": t for name, info in infos.items() for port, t in info.outputs.items()
    }
    if environment is not None:
        port_types |= {f"{ENV}.{port}": t for port, t in environment.observations.items()}
    graph = Graph(
        spec,
        MappingProxyType(infos),
        tuple(order),
        MappingProxyType(feeds),
        environment,
        MappingProxyType(port_types),
        tuple(dict.fromkeys(problems.notes or ())),
    )
    if len(infos) == len(spec.blocks):
        _check_record(graph, problems)
    problems.raise_if_any()
    return graph


# -- resolve ------------------------------------------------------------------------


def _resolve_blocks(spec: GraphSpec, problems: Problems):
    """A prototype block (for working out types) per block whose type and params are good."""
    blocks: dict[str, Block] = {}
    rates: dict[str, tuple[int, int]] = {}
    if not spec.blocks:
        problems.add(
            spec.where.get("blocks", Location(spec.source, 1, 1)), "the graph has no blocks"
        )
    for name, block_spec in spec.blocks.items():
        rate = _rate(name, block_spec, problems)
        try:
            cls = block_class(block_spec.type)
        except UnknownBlockType as exc:
            problems.add(block_spec.type_where, f"block {name!r}: {exc}")
            continue
        block_spec = apply_overrides(block_spec, cls, problems)  # from --set and sweeps
        named = [k for k in block_spec.params if not isinstance(k, str)]
        if named:
            message = f"block {name!r}: params: a param name must be text, got {named[0]!r}"
            problems.add(block_spec.where, message)
            continue
        try:
            params = cls.Params(**block_spec.params)
        except ValidationError as exc:
            missing = _missing_module(exc)
            if missing is None or problems.notes is None:
                _param_problems(name, cls, block_spec, exc, problems)
                continue
            why = "; ".join(str(e["ctx"]["error"]) for e in exc.errors())
            _note_missing(name, block_spec.where, missing, why, problems)
            params = cls.Params.model_construct(**block_spec.params)  # the fields passed
        try:
            blocks[name] = cls(params, name=name)
        except Exception as exc:  # a user's block failing to build is bad input
            problems.add(block_spec.where, f"block {name!r}: cannot build: {exc}")
            continue
        if rate is not None:
            rates[name] = rate
    return blocks, rates


def _missing_module(exc: BaseException | None) -> str | None:
    """The module not installed that ``exc`` comes from (a ``ModuleNotFoundError`` it was
    raised from or while handling, in each of a ``ValidationError``'s errors), else None."""
    if isinstance(exc, ValidationError):
        found = [_missing_module(e.get("ctx", {}).get("error")) for e in exc.errors()]
        return found[0] if found and None not in found else None
    seen: set[int] = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, ModuleNotFoundError):
            return exc.name or str(exc)
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _rate(name: str, spec: BlockSpec, problems: Problems) -> tuple[int, int] | None:
    every, offset = spec.every, spec.offset
    ok = True
    for key, value, low, high in (("every", every, 1, MAX_EVERY), ("offset", offset, 0, None)):
        if (
            isinstance(value, bool)
            or not isinstance(value, int)
            or value < low
            or (high is not None and value > high)
        ):
            bound = f"in {low}..{high}" if high else f">= {low}"
            problems.add(
                spec.rate_where.get(key, spec.where),
                f"block {name!r}: {key} must be a whole number {bound}, got {value!r}",
            )
            ok = False
    if ok and offset >= every:
        problems.add(
            spec.rate_where.get("offset", spec.where),
            f"block {name!r}: offset {offset} must be below every ({every})",
        )
        ok = False
    return (every, offset) if ok else None


def _param_problems(name, cls, block_spec: BlockSpec, exc: ValidationError, problems) -> None:
    """One problem per param path, at the YAML place of the nested key at fault."""
    found = problems_of(
        exc,
        block_spec.params,
        block_spec.where,
        at=lambda loc: _param_where(block_spec, loc),
        describe=lambda error, loc, message: _param_message(cls, loc, error, message),
    )
    for problem in found:
        problems.add(problem.location, f"block {name!r}: {problem.message}")


def check_steps(graph: Graph, steps: int) -> None:
    """Refuse a run of ``steps`` steps that a block's params cannot work in (``check_steps``),
    each problem at the param's line."""
    problems = Problems()
    for name, info in graph.blocks.items():
        why = info.build().check_steps(steps)
        where = graph.spec.blocks[name].where
        if isinstance(why, tuple):
            path, why = why
            where = _param_where(graph.spec.blocks[name], tuple(path))
        if why:
            problems.add(where, f"block {name!r}: {why}")
    problems.raise_if_any()


def _param_where(block_spec: BlockSpec, loc: tuple) -> Location:
    if not loc:
        return block_spec.where
    where = block_spec.param_location(str(loc[0]))
    if len(loc) == 1:
        return where
    return locate(block_spec.params.get(loc[0]), loc[1:], where)


def _param_message(cls, loc: tuple, error: dict, message: str) -> str:
    dotted = dotted_path(loc)
    if error["type"] == "extra_forbidden":
        if len(loc) > 1:
            return f"param {dotted!r}: unknown key {str(loc[-1])!r}"
        known = ", ".join(cls.Params.model_fields) or "none"
        return f"unknown param {dotted!r} (params of {cls.type_name}: {known})"
    if error["type"] == "missing":
        return f"param {dotted!r} is required"
    if not loc:
        return message
    shown = repr(error.get("input"))
    if len(shown) > 80:
        shown = shown[:77] + "..."
    return f"param {dotted!r}: {message} (got {shown})"


# -- wire ---------------------------------------------------------------------------


def _wire(spec, blocks, problems) -> dict[tuple[str, str], Connection]:
    feeds: dict[tuple[str, str], Connection] = {}
    named = {(c.dst, c.dst_port) for c in spec.connections}  # fed, even if by a broken edge
    for c in spec.connections:
        ok = _port_exists(c.src, c.src_port, "output", c.where, spec, blocks, problems)
        ok &= _port_exists(c.dst, c.dst_port, "input", c.where, spec, blocks, problems)
        if not ok:
            continue
        first = feeds.get((c.dst, c.dst_port))
        if first is not None:
            problems.add(
                c.where,
                f"input {c.target} is fed twice: by {first.source} (line {first.where.line}) "
                f"and by {c.source}",
            )
            continue
        feeds[(c.dst, c.dst_port)] = c
    for name, block in blocks.items():
        for port, declared in block.input_ports.items():
            if declared.required and (name, port) not in named:
                if name == ENV:
                    where = next(c.where for c in spec.connections if ENV in (c.src, c.dst))
                    problems.add(where, f"the robot's motor {ENV}.{port} is not connected")
                else:
                    problems.add(spec.blocks[name].where, f"input {name}.{port} is not connected")
    return feeds


def _port_exists(name, port, direction, where, spec, blocks, problems) -> bool:
    if name == ENV and ENV not in blocks and ENV not in spec.blocks:
        return False  # no robot: its own problem is already reported
    if name == "supervisor" and name not in spec.blocks:
        problems.add(
            where,
            f"supervisor.{port} is the supervisor's ground truth, which no block sees "
            "(a controller gets only the robot's sensors, env.*): metrics and plots read it",
        )
        return False
    if name not in spec.blocks and name != ENV:
        near = difflib.get_close_matches(name, list(spec.blocks), n=3)
        hint = f" (did you mean {', '.join(near)}?)" if near else ""
        problems.add(where, f"unknown block {name!r}{hint}")
        return False
    if name not in blocks:
        return False  # its own problem is already reported
    block = blocks[name]
    ports, other = (
        (block.output_ports, block.input_ports)
        if direction == "output"
        else (block.input_ports, block.output_ports)
    )
    if port in ports:
        return True
    if port in other:
        problems.add(
            where,
            f"{name}.{port} is an {'input' if direction == 'output' else 'output'}"
            f" port; a connection goes from an output to an input",
        )
    elif name == ENV:
        what = "sensor" if direction == "output" else "motor"
        problems.add(
            where,
            f"the robot ({block.type_name}) has no {what} {port!r} "
            f"({what}s: {', '.join(ports) or 'none'})",
        )
    else:
        problems.add(
            where,
            f"block {name!r} ({block.type_name}) has no {direction} port "
            f"{port!r} ({direction}s: {', '.join(ports) or 'none'})",
        )
    return False


# -- order --------------------------------------------------------------------------


def _order(spec: GraphSpec, problems: Problems) -> list[str]:
    """A topological order over the undelayed connections; every undelayed cycle reported."""
    graph = nx.DiGraph()
    graph.add_nodes_from(spec.blocks)
    inside: dict[tuple[str, str], Connection] = {}
    for c in spec.connections:
        if c.delay == 0 and c.src in spec.blocks and c.dst in spec.blocks:
            graph.add_edge(c.src, c.dst)
            inside.setdefault((c.src, c.dst), c)
    position = {name: i for i, name in enumerate(spec.blocks)}
    cyclic = False
    for component in nx.strongly_connected_components(graph):
        first = next(iter(component))
        if len(component) == 1 and not graph.has_edge(first, first):
            continue
        cyclic = True
        first = min(component, key=position.get)  # the same cycle in every process
        cycle = [edge[0] for edge in nx.find_cycle(graph.subgraph(component), source=first)]
        edges = [c for (a, b), c in inside.items() if a in component and b in component]
        where = min((c.where for c in edges), default=Location(spec.source))
        members = ", ".join(sorted(component, key=position.get))
        problems.add(
            where,
            f"cycle without a delay: {' -> '.join([*cycle, cycle[0]])} "
            f"(blocks on it: {members}); give one of its connections delay: 1",
        )
    if cyclic:
        return []
    return list(nx.lexicographical_topological_sort(graph, key=position.get))


# -- type ---------------------------------------------------------------------------


def _resolve_types(spec, blocks, rates, feeds, problems) -> dict[str, BlockInfo]:
    """Fill in every port type (from params, producers, defaults) and check each edge.

    A worklist in data-flow order: a block's outputs are worked out as soon as the inputs
    they depend on are known (a ``Like`` output needs only its own input, so a block may
    feed itself through a delay), and each block is retried only when a producer of it
    resolves, so the cost is linear in blocks and connections.
    """
    consumers: dict[str, list[str]] = {}
    producers: dict[str, set[str]] = {name: set() for name in blocks}
    for (dst, _), c in feeds.items():
        consumers.setdefault(c.src, []).append(dst)
        producers[dst].add(c.src)
    pending_in, pending_out = set(blocks), set(blocks)
    queue, queued = deque(blocks), set(blocks)
    while queue:
        name = queue.popleft()
        queued.discard(name)
        block = blocks[name]
        inputs = _known_inputs(name, blocks, feeds, pending_out)
        if name in pending_in and all(t.resolved for t in inputs.values()):
            block.inputs = inputs
            pending_in.discard(name)
        if name in pending_out:
            outputs = _try_outputs(block, inputs)
            if outputs is not None and all(t.resolved for t in outputs.values()):
                block.outputs = outputs
                pending_out.discard(name)
                for consumer in consumers.get(name, ()):
                    if consumer not in queued:
                        queue.append(consumer)
                        queued.add(consumer)
                if name not in queued and name in pending_in:
                    queue.append(name)  # it may feed itself through a delay
                    queued.add(name)

    forgot = {n for n in blocks if n in pending_out and n not in pending_in}
    after_forgot = _downstream(forgot, consumers) - forgot  # their inputs wait on it
    infos: dict[str, BlockInfo] = {}
    for name, block in blocks.items():
        if name in forgot:
            _unresolved_outputs(name, block, spec, problems)
            continue
        if name in pending_in or name in pending_out:
            if name in after_forgot:
                continue  # the block it waits on is told why
            if producers[name] <= set(blocks) and _fed_by_known(name, spec, blocks):
                problems.add(
                    spec.blocks[name].where,
                    f"cannot work out the port types of block {name!r}: its inputs take"
                    " their shape from producers that take theirs from it",
                )
            continue
        info = _finish_block(name, block, spec, rates, problems)
        if info is not None:
            infos[name] = info
    for (dst, port), c in feeds.items():
        if c.src not in infos or dst not in infos:
            continue
        producer = infos[c.src].outputs[c.src_port]
        declared = blocks[dst].input_ports[port].type.with_params(blocks[dst].params)
        why = compatible(producer, declared, c.relabel)
        if why:
            problems.add(
                c.where,
                f"{c.source} ({producer.describe()}) cannot feed {c.target} "
                f"({declared.describe()}): {why}",
            )
        elif c.initial is not None:
            _check_initial(c, producer, problems)
    return infos


def _downstream(names: set[str], consumers: dict[str, list[str]]) -> set[str]:
    """``names`` and every block fed from them, directly or through others."""
    seen, todo = set(names), list(names)
    while todo:
        for consumer in consumers.get(todo.pop(), ()):
            if consumer not in seen:
                seen.add(consumer)
                todo.append(consumer)
    return seen


def _unresolved_outputs(name: str, block: Block, spec: GraphSpec, problems: Problems) -> None:
    """The problem of a block whose inputs are known but whose outputs are not: its
    ``resolve_outputs`` does not give them (a block whose output takes its shape from
    nothing it declares must say it there), or fails."""
    where = spec.blocks[name].where
    kind = spec.blocks[name].type
    try:
        outputs = block.resolve_outputs(block.inputs)
    except Exception as exc:  # a user's resolve_outputs failing on known types
        problems.add(where, f"block {name!r} ({kind}): resolve_outputs fails on its inputs: {exc}")
        return
    for port, declared in block.output_ports.items():
        t = outputs.get(port)
        if t is None or not t.resolved:
            shown = (t or declared.type).describe()
            problems.add(
                where,
                f"block {name!r} ({kind}): output {port!r} ({shown}) is not resolved once its "
                f"inputs are known: the block forgot to resolve its outputs (resolve_outputs "
                f"must give {port!r} its shape)",
            )


def _fed_by_known(name: str, spec: GraphSpec, blocks: dict[str, Block]) -> bool:
    """Whether every connection into ``name`` comes from a block that resolved its params
    (else the types cannot be known, and the producer's own problem says why)."""
    return all(c.src in blocks for c in spec.connections if c.dst == name)


def _try_outputs(block: Block, inputs: dict[str, PortType]) -> dict[str, PortType] | None:
    try:
        return block.resolve_outputs(inputs)
    except Exception:  # inputs not known yet: a user's resolve_outputs may not expect that
        return None


def _finish_block(name, block, spec, rates, problems) -> BlockInfo | None:
    where = spec.blocks[name].where if name in spec.blocks else Location(spec.source, 1, 1)
    try:
        block.outputs = block.resolve_outputs(block.inputs)
        why = _check_inputs(name, block, where, problems)
        state = block.resolve_state(block.inputs)
    except Exception as exc:  # a user's block failing on its own types is bad input
        problems.add(where, f"block {name!r}: cannot work out its types: {exc}")
        return None
    if isinstance(why, tuple) and isinstance(why[0], str):  # (input port, message)
        port, why = why
        feeding = [c.where for c in spec.connections if c.dst == name and c.dst_port == port]
        where = feeding[0] if feeding else where
    elif isinstance(why, tuple):  # (param path, message): at the param's own line
        path, why = why
        where = _param_where(spec.blocks[name], tuple(path))
    if why:
        problems.add(where, f"block {name!r}: {why}")
    ok = not why
    where = spec.blocks[name].where if name in spec.blocks else where
    for port, t in block.outputs.items():
        why = t.check_names()
        if why:
            problems.add(where, f"block {name!r}: output {port}: {why}")
            ok = False
    for key, s in state.items():
        if not s.resolved:
            problems.add(where, f"block {name!r}: cannot work out the type of state {key!r}")
            ok = False
    if not ok or name not in rates:
        return None
    every, offset = rates[name]
    return BlockInfo(
        name,
        type(block),
        block.params,
        MappingProxyType(dict(block.inputs)),
        MappingProxyType(dict(block.outputs)),
        MappingProxyType(state),
        every,
        offset,
    )


def _check_inputs(name: str, block: Block, where: Location, problems: Problems):
    """``block.check_inputs``; noted and passed when it needs a module not installed here
    and the validation notes such checks (``structure_only``)."""
    try:
        return block.check_inputs(block.inputs)
    except Exception as exc:
        missing = _missing_module(exc)
        if missing is None or problems.notes is None:
            raise
        _note_missing(name, where, missing, str(exc), problems)
        return None


def _note_missing(name: str, where: Location, missing: str, why: str, problems: Problems):
    """The note of a block's check left out for want of a module (one per block and why)."""
    message = f"block {name!r}: checked without what needs {missing!r}, not installed: {why}"
    if Problem(where, message) not in problems.notes:
        problems.note(where, message)


def _known_inputs(name, blocks, feeds, outputs_pending) -> dict[str, PortType]:
    """Input types as far as known now; an unknown one stays as declared."""
    block = blocks[name]
    known: dict[str, PortType] = {}
    for port, declared in block.input_ports.items():
        t = declared.type.with_params(block.params)
        c = feeds.get((name, port))
        if t.resolved:
            known[port] = t
            if c is not None and c.src in blocks and c.src not in outputs_pending:
                known[port] = _names_from(t, blocks[c.src].outputs[c.src_port])
        elif c is None:
            known[port] = _type_of_default(t, declared.default)
        elif c.src in outputs_pending or c.src not in blocks:
            known[port] = t
        else:
            known[port] = _infer(t, blocks[c.src].outputs[c.src_port])
    return known


def _names_from(consumer: PortType, producer: PortType) -> PortType:
    """A resolved input type, with the producer's entry and value names where it has none."""
    fields, groups = consumer.fields, consumer.groups
    if fields is None and producer.fields is not None and producer.shape == consumer.shape:
        fields, groups = producer.fields, producer.groups
    labels = consumer.labels if consumer.labels is not None else producer.labels
    if labels is not None and producer.low != consumer.low:
        labels = consumer.labels  # numbered from another low: the names would shift
    return replace(consumer, fields=fields, labels=labels, groups=groups)


def _infer(consumer: PortType, producer: PortType) -> PortType:
    if consumer.shape is None:
        shape = producer.shape
    elif len(consumer.shape) == len(producer.shape):
        shape = tuple(p if c is None else c for c, p in zip(consumer.shape, producer.shape))
    else:
        shape = producer.shape  # the mismatch is reported by the edge check
    low = consumer.low if consumer.low is not None else producer.low
    high = consumer.high if consumer.high is not None else producer.high
    fields, groups = consumer.fields, consumer.groups
    if fields is None:
        fields, groups = producer.fields, producer.groups
    labels = consumer.labels if consumer.labels is not None else producer.labels
    if fields is not None and (len(shape or ()) != 1 or len(fields) != shape[0]):
        fields, groups = None, None  # names that do not fit; the edge check reports it
    return replace(
        consumer,
        shape=shape,
        low=low,
        high=high,
        like=None,
        fields=fields,
        labels=labels,
        groups=groups,
    )


def _type_of_default(t: PortType, default: Any) -> PortType:
    shape = np.shape(default)
    return replace(
        t,
        shape=shape
        if t.shape is None
        else tuple(s if d is None else d for d, s in zip(t.shape, shape, strict=False)),
    )


def _check_initial(c: Connection, t: PortType, problems: Problems) -> None:
    try:
        value = np.asarray(c.initial, dtype=t.dtype)
    except (TypeError, ValueError, OverflowError):
        problems.add(c.where, f"initial value {c.initial!r} is not a {t.describe()}")
        return
    if value.shape != tuple(t.shape):
        problems.add(c.where, f"initial value has shape {value.shape}, {c.source} gives {t.shape}")


# -- the rest -----------------------------------------------------------------------


def _environment(spec: GraphSpec, robot, problems: Problems) -> EnvironmentPorts | None:
    """The robot's ports when the graph wires ``env`` (or records from it), else None.
    A robot file not found or broken is a ``UserError`` of its own, raised before any
    block is checked against the robot it should have given."""
    if ENV in spec.blocks:
        problems.add(
            spec.blocks[ENV].where, f"{ENV!r} is the robot's node: name the block otherwise"
        )
        return None
    if not wires_environment(spec):
        return None
    if isinstance(robot, EnvironmentPorts):
        return robot
    return robot_ports(find_robot(robot or None, spec))


def wires_environment(spec: GraphSpec) -> bool:
    """Whether the graph wires the robot's node ``env`` (or records from it)."""
    ends = [e for c in spec.connections for e in (c.src, c.dst)]
    ends += [e.partition(".")[0] for e in spec.record]
    return ENV in ends


def _environment_block(ports: EnvironmentPorts) -> Block:
    """A stand-in block for ``env`` while wiring and typing: the sensors are its outputs,
    the motors its (required) inputs. It is never built nor stepped."""
    attributes = {f"{port}_": Out(t) for port, t in ports.observations.items()}
    attributes |= {f"{port}_": In(t) for port, t in ports.actions.items()}
    cls = type("Robot", (Block,), {"type_name": f"robot {ports.robot.name}", **attributes})
    return cls(BlockParams(), name=ENV)


def _check_record(graph: Graph, problems: Problems) -> None:
    spec = graph.spec
    where = spec.where.get("record", Location(spec.source, 1, 1))
    for endpoint in spec.record:
        if graph.endpoint(endpoint) is None:
            problems.add(where, f"record: {endpoint!r} is not an output port of the graph")
