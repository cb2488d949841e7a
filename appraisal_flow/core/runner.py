"""The runner: steps a compiled graph, alone or against a simulator environment.

One step: the environment senses, the plan calls every block in order, delayed
values are committed, the environment acts (applies motors, advances physics).
``reset(seed)`` seeds every block and the environment from one ``SeedSequence``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from appraisal_flow.core.compile import PLAN_FILE, compile_graph
from appraisal_flow.core.environment import Environment
from appraisal_flow.core.errors import GraphError, Location, Problem, UserError
from appraisal_flow.core.ports import NUMPY_DTYPES, PortType
from appraisal_flow.core.validate import Graph


class BlockFailure(RuntimeError):
    """A block raised during a step: the run failed (exit code 1), not the input."""

    def __init__(self, block: str, step: int, error: BaseException):
        self.block, self.step, self.error = block, step, error
        super().__init__(f"block {block!r} failed at step {step}: {type(error).__name__}: {error}")


class Runner:
    """Runs a validated graph; records chosen output ports to an in-memory trace."""

    def __init__(
        self,
        graph: Graph,
        env: Environment | None = None,
        record: list[str] | None = None,
        debug: bool = False,
        timed: bool = False,
    ):
        self.graph, self.env = graph, env
        self.record = list(graph.spec.record if record is None else record)
        _check_environment(graph, env)
        _check_record(graph, self.record)
        for block in graph.blocks.values():
            if block.environment:
                block.bind(env)
        self.plan = compile_graph(graph, self.record, env is not None, timed)
        namespace: dict[str, Any] = {"clock": time.perf_counter}
        for i, name in enumerate(self.plan.order):
            block = graph.blocks[name]
            namespace[f"f{i}"] = _checked(block) if debug else block.step
        for k, value in enumerate(self.plan.constants):
            namespace[f"c{k}"] = value
        if env is not None:
            namespace["sense"], namespace["act"] = env.sense, env.act
        self._run = self.plan.build(namespace)
        self.timing = [0.0, 0.0]  # seconds in the environment, in the graph (timed=True)
        self.reset(0)

    # -- state --------------------------------------------------------------------------
    def reset(self, seed: int) -> None:
        """Start again: every block and the environment reseeded from ``seed``."""
        self.seed = seed
        root = np.random.SeedSequence(seed)
        names = sorted(self.graph.blocks)
        children = root.spawn(len(names) + 1)
        if self.env is not None:
            self.env.reset(np.random.default_rng(children[0]))
        for name, child in zip(names, children[1:]):
            self.graph.blocks[name].reset(np.random.default_rng(child))
        self._values = [s.type.zero() for s in self.plan.slots.values()]
        self._delays = [
            [_initial(d.initial, d.type) for _ in range(d.depth)] for d in self.plan.delays
        ]
        self._state = [0]
        self._chunks: dict[str, list[np.ndarray]] = {e: [] for e in self.plan.recorded}
        self.timing[:] = [0.0, 0.0]

    @property
    def steps_done(self) -> int:
        return self._state[0]

    # -- stepping -----------------------------------------------------------------------
    def run(
        self,
        steps: int,
        chunk: int = 10_000,
        on_chunk: Callable[[int], None] | None = None,
    ) -> int:
        """Run ``steps`` steps; ``on_chunk(done_so_far)`` after each chunk. Returns steps run.

        On an interruption (Ctrl-C) or a failing block the trace keeps every step
        completed before it; the exception propagates (a block's as ``BlockFailure``).
        """
        start = self.steps_done
        while self.steps_done - start < steps:
            n = min(chunk, steps - (self.steps_done - start))
            buffers = [_buffer(n, self.plan.slots[e].type) for e in self.plan.recorded]
            before = self.steps_done
            try:
                self._run(n, buffers, self._state, self._values, self._delays, self.timing)
            except Exception as exc:
                raise self._failure(exc) from exc
            finally:
                done = self.steps_done - before
                for e, buf in zip(self.plan.recorded, buffers):
                    self._chunks[e].append(buf[:done])
            if on_chunk is not None:
                on_chunk(self.steps_done - start)
        return self.steps_done - start

    def step(self) -> None:
        self.run(1, chunk=1)

    def value(self, endpoint: str) -> Any:
        """The value an output port gave on the last step."""
        if endpoint not in self.plan.slots:
            raise KeyError(f"no output port {endpoint!r}")
        return self._values[self.plan.slots[endpoint].index]

    def trace(self) -> dict[str, np.ndarray]:
        """Every recorded port over the steps run, one array each (steps first)."""
        out = {}
        for e, chunks in self._chunks.items():
            t = self.plan.slots[e].type
            out[e] = np.concatenate(chunks) if chunks else _buffer(0, t)
        return out

    def state_dict(self) -> dict[str, np.ndarray]:
        """The state of every block, keyed ``block.key`` (dotted names throughout)."""
        return {
            f"{name}.{key}": value
            for name, block in self.graph.blocks.items()
            for key, value in block.state_dict().items()
        }

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        for name, block in self.graph.blocks.items():
            prefix = name + "."
            own = {
                k[len(prefix) :]: v
                for k, v in state.items()
                if k.startswith(prefix) and "." not in k[len(prefix) :]
            }
            if own:
                block.load_state(own)

    def _failure(self, exc: Exception) -> Exception:
        tb = exc.__traceback__
        block = None
        while tb is not None:
            if tb.tb_frame.f_code.co_filename == PLAN_FILE:
                block = self.plan.line_to_block.get(tb.tb_lineno)
            tb = tb.tb_next
        if block is None:
            return exc
        return BlockFailure(block, self.steps_done, exc)


def _check_environment(graph: Graph, env: Environment | None) -> None:
    where = Location(graph.spec.source, 1, 1)
    if graph.environment and env is None:
        users = [n for n, b in graph.blocks.items() if b.environment]
        raise UserError(
            Problem(
                where,
                f"blocks {', '.join(users)} need a {graph.environment} "
                "simulator: give the graph a world (--world)",
            )
        )
    if env is not None and graph.environment and env.kind != graph.environment:
        raise UserError(
            Problem(where, f"graph needs a {graph.environment} simulator, got {env.kind}")
        )


def _check_record(graph: Graph, record: list[str]) -> None:
    unknown = [e for e in record if e not in graph.output_ports]
    if unknown:
        raise GraphError(
            Problem(
                Location(graph.spec.source), f"cannot record {', '.join(unknown)}: not output ports"
            )
        )


def _buffer(n: int, t: PortType) -> np.ndarray:
    return np.zeros((n, *t.shape), dtype=NUMPY_DTYPES[t.kind])


def _initial(value: Any, t: PortType) -> Any:
    if value is None:
        return t.zero()
    if t.shape:
        return np.asarray(value, dtype=NUMPY_DTYPES[t.kind])
    return {"float": float, "int": int, "bool": bool}[t.kind](value)


def _checked(block) -> Callable[..., Any]:
    """The block's step, with every output checked against its declared type."""
    step, types = block.step, list(block.outputs.items())

    def checked(*inputs):
        result = step(*inputs)
        values = [] if not types else [result] if len(types) == 1 else list(result)
        if len(values) != len(types):
            raise TypeError(
                f"{block.name}.step returned {len(values)} values for {len(types)} outputs"
            )
        for (port, t), value in zip(types, values):
            why = t.check_value(value)
            if why:
                raise TypeError(f"output {block.name}.{port}: {why}")
        return result

    return checked
