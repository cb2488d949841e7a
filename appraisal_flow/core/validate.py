"""Validation: a declared ``GraphSpec`` becomes a checked ``Graph`` ready to compile.

Stages, each collecting every problem it finds before the next one runs on what
survived: resolve (block types, params), wire (ports exist, each input fed once,
required inputs fed), type (resolve every port type, check both ends of every
connection), order (no cycle without a delay; a topological order for the runner).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import networkx as nx
import numpy as np
from pydantic import ValidationError

from appraisal_flow.core.block import Block, UnknownBlockType, block_class
from appraisal_flow.core.errors import Location, Problems
from appraisal_flow.core.ports import NUMPY_DTYPES, PortType, compatible
from appraisal_flow.core.spec import Connection, GraphSpec


@dataclass
class Graph:
    """A validated graph: live blocks, resolved port types, an execution order."""

    spec: GraphSpec
    blocks: dict[str, Block]
    order: list[str]
    feeds: dict[tuple[str, str], Connection]  # (block, input port) -> its connection
    environment: str | None  # the simulator kind its blocks need, if any

    @property
    def output_ports(self) -> set[str]:
        """Every output port as ``block.port``: what can be recorded or summarised."""
        return {f"{name}.{port}" for name, b in self.blocks.items() for port in b.outputs}


def validate(spec: GraphSpec) -> Graph:
    """Check a spec and build its blocks; raises ``GraphError`` listing every problem."""
    problems = Problems()
    blocks = _resolve_blocks(spec, problems)
    feeds = _wire(spec, blocks, problems)
    problems.raise_if_any()
    _resolve_types(spec, blocks, feeds, problems)
    problems.raise_if_any()
    order = _order(spec, blocks, problems)
    environment = _environment(spec, blocks, problems)
    _check_record(spec, blocks, problems)
    problems.raise_if_any()
    return Graph(spec, blocks, order, feeds, environment)


# -- resolve ------------------------------------------------------------------------


def _resolve_blocks(spec: GraphSpec, problems: Problems) -> dict[str, Block]:
    blocks: dict[str, Block] = {}
    if not spec.blocks:
        problems.add(
            spec.where.get("blocks", Location(spec.source, 1, 1)), "the graph has no blocks"
        )
    for name, block_spec in spec.blocks.items():
        try:
            cls = block_class(block_spec.type)
        except UnknownBlockType as exc:
            problems.add(block_spec.type_where, f"block {name!r}: {exc}")
            continue
        try:
            params = cls.Params(**block_spec.params)
        except ValidationError as exc:
            by_param: dict[str, list[str]] = {}
            for error in exc.errors():
                param = str(error["loc"][0]) if error["loc"] else ""
                by_param.setdefault(param, []).append(_param_message(cls, param, error))
            for param, messages in by_param.items():
                message = " or ".join(dict.fromkeys(messages))
                problems.add(block_spec.param_location(param), f"block {name!r}: {message}")
            continue
        try:
            blocks[name] = cls(params, name=name)
        except Exception as exc:  # a user's block failing to build is bad input
            problems.add(block_spec.where, f"block {name!r}: cannot build: {exc}")
    return blocks


def _param_message(cls, param: str, error: dict) -> str:
    if error["type"] == "extra_forbidden":
        known = ", ".join(cls.Params.model_fields) or "none"
        return f"unknown param {param!r} (params of {cls.type_name}: {known})"
    if error["type"] == "missing":
        return f"param {param!r} is required"
    items = [str(part) for part in error["loc"][1:] if isinstance(part, int)]
    where = param + "".join(f"[{i}]" for i in items)
    return f"param {where!r}: {error['msg']} (got {error.get('input')!r})"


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
                problems.add(spec.blocks[name].where, f"input {name}.{port} is not connected")
    return feeds


def _port_exists(name, port, direction, where, spec, blocks, problems) -> bool:
    if name not in spec.blocks:
        problems.add(where, f"unknown block {name!r} (blocks: {', '.join(spec.blocks)})")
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
    else:
        problems.add(
            where,
            f"block {name!r} ({block.type_name}) has no {direction} port "
            f"{port!r} ({direction}s: {', '.join(ports) or 'none'})",
        )
    return False


# -- type ---------------------------------------------------------------------------


def _resolve_types(spec, blocks, feeds, problems) -> None:
    """Fill in every port type (from params, producers, defaults) and check each edge.

    Outputs are worked out as soon as the inputs they depend on are known (a ``Like``
    output needs only its own input), so a block may feed itself through a delay.
    """
    outputs_pending, inputs_pending = set(blocks), set(blocks)
    while outputs_pending or inputs_pending:
        progressed = False
        for name in list(inputs_pending):
            inputs = _known_inputs(name, blocks, feeds, outputs_pending)
            if all(t.resolved for t in inputs.values()):
                blocks[name].inputs = inputs
                inputs_pending.discard(name)
                progressed = True
        for name in list(outputs_pending):
            block = blocks[name]
            outputs = block.resolve_outputs(_known_inputs(name, blocks, feeds, outputs_pending))
            if all(t.resolved for t in outputs.values()):
                block.outputs = outputs
                outputs_pending.discard(name)
                progressed = True
        if not progressed:
            for name in sorted(outputs_pending | inputs_pending, key=list(blocks).index):
                problems.add(
                    spec.blocks[name].where,
                    f"cannot work out the port types of block {name!r}: its inputs take"
                    " their shape from producers that take theirs from it",
                )
            return
    for name, block in blocks.items():
        block.outputs = block.resolve_outputs(block.inputs)
        why = block.check_inputs(block.inputs)
        if why:
            problems.add(spec.blocks[name].where, f"block {name!r}: {why}")
    for (dst, port), c in feeds.items():
        producer = blocks[c.src].outputs[c.src_port]
        declared = blocks[dst].input_ports[port].type.with_params(blocks[dst].params)
        why = compatible(producer, declared)
        if why:
            problems.add(
                c.where,
                f"{c.source} ({producer.describe()}) cannot feed {c.target} "
                f"({declared.describe()}): {why}",
            )
        elif c.initial is not None:
            _check_initial(c, producer, problems)


def _known_inputs(name, blocks, feeds, outputs_pending) -> dict[str, PortType]:
    """Input types as far as known now; an unknown one stays as declared."""
    block = blocks[name]
    known: dict[str, PortType] = {}
    for port, declared in block.input_ports.items():
        t = declared.type.with_params(block.params)
        c = feeds.get((name, port))
        if t.resolved:
            known[port] = t
        elif c is None:
            known[port] = _type_of_default(t, declared.default)
        elif c.src in outputs_pending:
            known[port] = t
        else:
            known[port] = _infer(t, blocks[c.src].outputs[c.src_port])
    return known


def _infer(consumer: PortType, producer: PortType) -> PortType:
    if consumer.shape is None:
        shape = producer.shape
    elif len(consumer.shape) == len(producer.shape):
        shape = tuple(p if c is None else c for c, p in zip(consumer.shape, producer.shape))
    else:
        shape = producer.shape  # the mismatch is reported by the edge check
    low = consumer.low if consumer.low is not None else producer.low
    high = consumer.high if consumer.high is not None else producer.high
    return replace(consumer, shape=shape, low=low, high=high, like=None)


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
        value = np.asarray(c.initial, dtype=NUMPY_DTYPES[t.kind])
    except (TypeError, ValueError):
        problems.add(c.where, f"initial value {c.initial!r} is not a {t.describe()}")
        return
    if value.shape != tuple(t.shape):
        problems.add(c.where, f"initial value has shape {value.shape}, {c.source} gives {t.shape}")


# -- order --------------------------------------------------------------------------


def _order(spec, blocks, problems) -> list[str]:
    graph = nx.DiGraph()
    graph.add_nodes_from(blocks)
    for c in spec.connections:
        if c.delay == 0:
            graph.add_edge(c.src, c.dst)
    position = {name: i for i, name in enumerate(spec.blocks)}
    for component in nx.strongly_connected_components(graph):
        first = next(iter(component))
        if len(component) == 1 and not graph.has_edge(first, first):
            continue
        cycle = [edge[0] for edge in nx.find_cycle(graph.subgraph(component))]
        inside = [
            c
            for c in spec.connections
            if c.delay == 0 and c.src in component and c.dst in component
        ]
        where = min((c.where for c in inside), default=Location(spec.source))
        members = ", ".join(sorted(component, key=position.get))
        problems.add(
            where,
            f"cycle without a delay: {' -> '.join([*cycle, cycle[0]])} "
            f"(blocks on it: {members}); give one of its connections delay: 1",
        )
    if problems:
        return []
    return list(nx.lexicographical_topological_sort(graph, key=position.get))


def _environment(spec, blocks, problems) -> str | None:
    kinds = {b.environment for b in blocks.values() if b.environment}
    if len(kinds) > 1:
        problems.add(
            Location(spec.source, 1, 1), f"blocks need different simulators: {sorted(kinds)}"
        )
    return next(iter(kinds), None)


def _check_record(spec, blocks, problems) -> None:
    where = spec.where.get("record", Location(spec.source, 1, 1))
    for endpoint in spec.record:
        name, _, port = endpoint.rpartition(".")
        if name not in blocks or port not in blocks[name].outputs:
            problems.add(where, f"record: {endpoint!r} is not an output port of the graph")
