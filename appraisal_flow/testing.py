"""Property tests for blocks: hypothesis strategies and a contract check for any block.

A block's params and port types say what it accepts; the strategies here draw from
exactly that, so a user's test needs no hand-written examples::

    from appraisal_flow.testing import check_block

    def test_leaky_keeps_the_block_contract():
        check_block(Leaky)

``check_block`` asserts the contract of ``appraisal_flow.core.block``: outputs fit
their declared types, the same seed gives the same outputs, ``reset`` starts again
from scratch, inputs and earlier outputs are never mutated, and the declared state is
all the state: a fresh block loaded with it halfway through goes on exactly as the first.

``check_environment`` does the same for a backend (``appraisal_flow.core.environment``),
as Gymnasium's ``check_env`` does for an env::

    def test_my_backend_keeps_the_environment_contract():
        check_environment(MyBackend(robot, world, dt=0.032))
"""

from __future__ import annotations

import copy
import enum
import math
import types
import typing
import warnings
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np
from annotated_types import MaxLen, MinLen
from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from pydantic import BaseModel, ValidationError

from appraisal_flow.core.block import Block, BlockParams
from appraisal_flow.core.environment import SUPERVISOR, offered
from appraisal_flow.core.ports import PortType, compatible

# Generated values stay small: big enough to exercise a block, small enough that
# sums over a few dozen steps stay finite and arrays stay cheap.
PARAM_SPAN = 100.0  # width of the range drawn for an unbounded float param
INT_SPAN = 16  # width of the range drawn for an int param (sizes, depths, counts)
LIST_MAX = 4  # longest list param drawn (beyond its min_length)
VALUE_SPAN = 1000.0  # |value| drawn for an unbounded float or int port
OPEN_LENGTH = 3  # length chosen for an open dimension (``Vector(None)``)


# -- params -----------------------------------------------------------------------


def params_strategy(block_class: type[Block]) -> st.SearchStrategy[BlockParams]:
    """Valid ``Params`` of a block class, drawn from its fields' types and bounds.

    Each field draws from its annotation (bool, int, float, Literal, Enum, unions,
    lists and tuples, nested models) within its ``ge``/``gt``/``le``/``lt`` and
    length bounds, or its default. Candidates the model still rejects (a validator
    across fields) are filtered out.
    """
    return _model_strategy(block_class.Params)


def _model_strategy(model: type[BaseModel]) -> st.SearchStrategy[BaseModel]:
    fields = {name: _field_strategy(name, info) for name, info in model.model_fields.items()}

    def build(values: dict[str, Any]) -> BaseModel | None:
        try:
            return model(**values)
        except ValidationError:
            return None

    return st.fixed_dictionaries(fields).map(build).filter(lambda p: p is not None)


def _field_strategy(name: str, info: Any) -> st.SearchStrategy[Any]:
    try:
        derived = _annotation_strategy(info.annotation, list(info.metadata))
    except TypeError:  # a nested model with a field we cannot draw
        if info.is_required():
            raise
        derived = None
    if info.is_required():
        if derived is None:
            raise TypeError(f"cannot draw param {name!r} ({info.annotation}): give params=")
        return derived
    default = st.builds(info.default_factory) if info.default_factory else st.just(info.default)
    if derived is None:
        return default
    if isinstance(info.default, list | tuple) and info.default:
        # also lists as long as the default: a list that must match an input's length (one
        # weight per IR reading) then fits more often than by chance
        same = len(info.default)
        fixed = [m for m in info.metadata if not isinstance(m, MinLen | MaxLen)]
        sized = _annotation_strategy(info.annotation, [*fixed, MinLen(same), MaxLen(same)])
        return st.one_of(default, sized, derived)
    return st.one_of(default, derived)


def _annotation_strategy(annotation: Any, metadata: list[Any]) -> st.SearchStrategy | None:
    """A strategy for one annotation under its constraints, or None when unknown."""
    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Annotated:
        extra = [getattr(m, "metadata", [m]) for m in args[1:]]
        return _annotation_strategy(args[0], metadata + [m for ms in extra for m in ms])
    if origin is typing.Literal:
        return st.sampled_from(args)
    if origin in (typing.Union, types.UnionType):
        options = [s for s in (_annotation_strategy(a, metadata) for a in args) if s is not None]
        return st.one_of(options) if options else None
    if annotation is type(None):
        return st.none()
    if origin in (list, tuple) or annotation in (list, tuple):
        return _sequence_strategy(origin or annotation, args, metadata)
    if isinstance(annotation, type):
        if issubclass(annotation, bool):
            return st.booleans()
        if issubclass(annotation, str):  # only names: other text (a path) keeps its default
            pattern = _first(metadata, "pattern")
            if pattern is None:
                return None
            return st.from_regex(pattern, fullmatch=True).filter(lambda s: len(s) <= 12)
        if issubclass(annotation, enum.Enum):
            return st.sampled_from(list(annotation))
        if issubclass(annotation, int):
            return _int_strategy(*_bounds(metadata), span=INT_SPAN)
        if issubclass(annotation, float):
            return _float_strategy(*_bounds(metadata), span=PARAM_SPAN)
        if issubclass(annotation, BaseModel):
            return _model_strategy(annotation)
    return None


def _sequence_strategy(kind, args, metadata) -> st.SearchStrategy | None:
    if kind is tuple and args and args[-1] is not Ellipsis:
        items = [_annotation_strategy(a, []) for a in args]
        return None if None in items else st.tuples(*items)
    item = _annotation_strategy(args[0] if args else float, [])
    if item is None:
        return None
    low = _first(metadata, "min_length", 0)
    high = min(_first(metadata, "max_length", low + LIST_MAX), low + LIST_MAX)
    drawn = st.lists(item, min_size=low, max_size=high)
    return drawn.map(tuple) if kind is tuple else drawn


def _bounds(metadata: list[Any]) -> tuple[Any, Any, bool, bool]:
    """(low, high, low excluded, high excluded) from annotated_types Ge/Gt/Le/Lt."""
    ge, gt = _first(metadata, "ge"), _first(metadata, "gt")
    le, lt = _first(metadata, "le"), _first(metadata, "lt")
    low = gt if gt is not None else ge
    high = lt if lt is not None else le
    return low, high, gt is not None, lt is not None


def _first(metadata: list[Any], attr: str, default: Any = None) -> Any:
    for m in metadata:
        value = getattr(m, attr, None)
        if value is not None:
            return value
    return default


def _int_strategy(low, high, low_open=False, high_open=False, span=INT_SPAN):
    lo = None if low is None else math.floor(low) + 1 if low_open else math.ceil(low)
    hi = None if high is None else math.ceil(high) - 1 if high_open else math.floor(high)
    if lo is None and hi is None:
        lo, hi = -span, span
    elif hi is None:
        hi = lo + span
    elif lo is None:
        lo = hi - span
    return st.integers(lo, min(hi, lo + 2 * span))


def _float_strategy(low, high, low_open=False, high_open=False, span=PARAM_SPAN):
    if low is None and high is None:
        low, high = -span, span
    elif high is None:
        high = low + span
    elif low is None:
        low = high - span
    return st.floats(
        float(low), float(high), exclude_min=low_open, exclude_max=high_open,
        allow_nan=False, allow_infinity=False,
    )  # fmt: skip


# -- port values -------------------------------------------------------------------


def value_strategy(port_type: PortType) -> st.SearchStrategy[Any]:
    """Values of a resolved port type: a Python scalar or an array of its shape and dtype.

    Floats are finite; values lie within the type's low/high when it has them.
    """
    if not port_type.resolved:
        raise ValueError(
            f"port type {port_type.describe()} is not resolved: build the block "
            "with build_block(..., input_types=...) first"
        )
    kind = port_type.kind
    if kind == "bool":
        element = st.booleans()
    elif kind == "int":
        element = _int_strategy(port_type.low, port_type.high, span=int(VALUE_SPAN))
    else:
        element = _float_strategy(port_type.low, port_type.high, span=VALUE_SPAN)
    if not port_type.shape:
        return element.map(port_type.scalar)
    return hnp.arrays(port_type.dtype, port_type.shape, elements=element)


def inputs_strategy(block: Block) -> st.SearchStrategy[tuple[Any, ...]]:
    """One step's inputs for a built block, in declared order (its types resolved)."""
    unresolved = [n for n, t in block.inputs.items() if not t.resolved]
    if unresolved:
        raise ValueError(
            f"{_name(block)}: inputs {', '.join(unresolved)} have open types; "
            "build the block with build_block(..., input_types=...)"
        )
    return st.tuples(*(value_strategy(block.inputs[n]) for n in block.input_ports))


# -- building a lone block --------------------------------------------------------


class InputsMismatch(ValueError):
    """The block's params do not fit its input types (``Block.check_inputs`` says why);
    ``path`` is the param at fault when the block names one."""

    def __init__(self, message: str, path: tuple = ()):
        super().__init__(message)
        self.path = path


def build_block(
    block_class: type[Block],
    params: BlockParams | dict[str, Any] | None = None,
    input_types: dict[str, PortType] | None = None,
) -> Block:
    """A block with every port type resolved, as validation would in a graph.

    An input with an open type takes its type from ``input_types``, else a scalar
    (``Signal``), else a length of 3 for each open dimension (``Vector(None)``). Inputs the
    block's ``check_inputs`` refuses (a sensor index beyond the length) raise
    ``InputsMismatch``, as validation would report them.
    """
    if isinstance(params, dict):
        params = block_class.Params(**params)
    block = block_class(params)
    given_types = dict(input_types or {})
    unknown = set(given_types) - set(block.input_ports)
    if unknown:
        raise ValueError(
            f"{_name(block)} has no input ports {sorted(unknown)} "
            f"(inputs: {', '.join(block.input_ports) or 'none'})"
        )
    inputs: dict[str, PortType] = {}
    for port, declared in block.inputs.items():
        if port in given_types:
            t = given_types[port]
            why = None if declared.like else compatible(t, declared)
            if not t.resolved or why:
                raise ValueError(
                    f"{_name(block)}.{port}: cannot take {t.describe()} ({why or 'not resolved'})"
                )
            inputs[port] = t
        elif declared.like is None:
            inputs[port] = _choose(declared)
    for port, declared in block.inputs.items():
        if port not in inputs:
            inputs[port] = inputs[declared.like]
    block.inputs = inputs
    why = block.check_inputs(block.inputs)
    path: tuple = ()
    if isinstance(why, tuple):
        path, why = tuple(why[0]), why[1]
    if why:
        raise InputsMismatch(f"{_name(block)}: {why}", path)
    block.outputs = block.resolve_outputs(block.inputs)
    block.state_types = block.resolve_state(block.inputs)
    open_outputs = [n for n, t in block.outputs.items() if not t.resolved]
    if open_outputs:
        raise ValueError(
            f"{_name(block)}: cannot work out the types of outputs "
            f"{', '.join(open_outputs)} from inputs {_describe(inputs)}"
        )
    return block


def _choose(t: PortType) -> PortType:
    if t.resolved:
        return t
    shape = () if t.shape is None else tuple(OPEN_LENGTH if d is None else d for d in t.shape)
    return replace(t, shape=shape)


# -- the contract check -----------------------------------------------------------


def check_block(
    block_class: type[Block],
    params: BlockParams | dict[str, Any] | None = None,
    input_types: dict[str, PortType] | None = None,
    steps: int = 20,
    max_examples: int = 25,
) -> None:
    """Assert a block keeps the block contract, for random params, seeds and inputs.

    Over ``max_examples`` runs of ``steps`` steps (params drawn unless given), each
    output fits its declared type, two fresh instances reset with one seed give
    bitwise equal outputs, a reset replays them, inputs are not mutated, and an
    array returned on a step is not changed by later steps. Drawn params that do not
    fit ``input_types`` (``check_inputs``) are skipped. A failure raises
    AssertionError naming the block, the check, the params and the step.

    Last, the checkpoint check: a fresh block given the first one's ``state_dict()`` (and
    its random generator's state) halfway through gives the same outputs from there on,
    so a block that keeps something between steps outside its declared ``State`` fails.
    """
    if isinstance(params, dict):
        params = block_class.Params(**params)
    drawn_params = st.just(params) if params is not None else params_strategy(block_class)

    @settings(
        max_examples=max_examples,
        deadline=None,
        database=None,  # one inner test serves every block: stored examples would mix
        report_multiple_bugs=False,
        phases=[Phase.explicit, Phase.generate, Phase.shrink],  # "explain" takes seconds
        # params that do not fit the inputs are skipped by design (assume below)
        suppress_health_check=[
            HealthCheck.too_slow,
            HealthCheck.data_too_large,
            HealthCheck.filter_too_much,
        ],
    )
    @given(data=st.data())
    def contract(data):
        p = data.draw(drawn_params, label="params")
        try:
            probe = build_block(block_class, p, input_types)
        except InputsMismatch:
            if params is not None:
                raise
            assume(False)  # drawn params that do not fit the inputs: not this block's use
        sequence = data.draw(
            st.lists(inputs_strategy(probe), min_size=steps, max_size=steps), label="inputs"
        )
        seed = data.draw(st.integers(0, 2**32 - 1), label="seed")
        _Contract(block_class, p, input_types, seed).check(sequence)

    contract()


class _Contract:
    """One contract check: one block class, params, seed and input sequence."""

    def __init__(self, block_class, params, input_types, seed):
        self.block_class, self.params, self.seed = block_class, params, seed
        self.input_types = input_types

    def check(self, sequence: list[tuple[Any, ...]]) -> None:
        first = self.fresh()
        state = _snapshot(self.call(first, "state_dict"))
        outputs = self.run(first, sequence, strict=True)
        self.compare(
            outputs,
            self.run(self.fresh(), sequence),
            "same seed gives same outputs",
            "from a second instance reset with the same seed",
        )
        self.call(first, "reset", np.random.default_rng(self.seed))
        if not _same(state, _snapshot(self.call(first, "state_dict"))):
            self.fail(
                "reset restores the initial state",
                0,
                "state_dict() after a second reset differs from after the first",
            )
        self.compare(
            outputs,
            self.run(first, sequence),
            "reset restores the initial state",
            "after a reset with the same seed",
        )
        self.check_restore(sequence, outputs)

    def check_restore(self, sequence, outputs) -> None:
        """Stop halfway, move the declared state (and the rng's) to a fresh block, go on."""
        half = len(sequence) // 2
        rng = np.random.default_rng(self.seed)
        before = self.fresh(rng)
        self.run(before, sequence[:half])
        state = _snapshot(self.call(before, "state_dict", step=half))
        rng_after = np.random.default_rng(self.seed)
        after = self.fresh(rng_after)
        self.call(after, "load_state", state, step=half)
        rng_after.bit_generator.state = rng.bit_generator.state
        self.compare(
            outputs[half:],
            self.run(after, sequence[half:]),
            "the declared state is all the state",
            f"on a fresh block loaded with state_dict() at step {half} (state kept "
            "outside the block's declared State is lost in a checkpoint)",
        )

    def fresh(self, rng: np.random.Generator | None = None) -> Block:
        block = build_block(self.block_class, self.params, self.input_types)
        self.call(block, "reset", rng if rng is not None else np.random.default_rng(self.seed))
        return block

    def run(self, block: Block, sequence, strict: bool = False) -> list[list[Any]]:
        """Step through the inputs; the outputs of every step, as copies."""
        outputs: list[list[Any]] = []
        returned: list[list[Any]] = []  # the very objects, to catch later mutation
        for i, inputs in enumerate(sequence):
            before = copy.deepcopy(inputs)
            result = self.call(block, "step", *inputs, step=i)
            values = self.values(result, i)
            if strict:
                self.check_step(block, inputs, before, values, i)
                for j, (kept, now) in enumerate(zip(outputs, returned, strict=True)):
                    if not _same(kept, now):
                        self.fail(
                            "earlier outputs are not modified",
                            i,
                            f"an output array returned at step {j} was changed",
                        )
            outputs.append(copy.deepcopy(values))
            returned.append(values)
        return outputs

    def check_step(self, block, inputs, before, values, i) -> None:
        for port, value, kept in zip(block.input_ports, inputs, before, strict=True):
            if not _same(kept, value):
                self.fail(
                    "inputs are not mutated",
                    i,
                    f"input {port!r} was changed by step: {kept!r} became {value!r}",
                )
        for (port, t), value in zip(block.outputs.items(), values, strict=True):
            why = t.check_value(value)
            if why:
                self.fail(
                    "outputs match their declared types",
                    i,
                    f"output {port!r} ({t.describe()}): {why}",
                )

    def values(self, result: Any, i: int) -> list[Any]:
        n = len(self.block_class.output_ports)
        if n == 0:
            return []
        if n == 1:
            return [result]
        if not isinstance(result, tuple) or len(result) != n:
            self.fail(
                "step returns one value per output",
                i,
                f"expected a tuple of {n} values, got {type(result).__name__}",
            )
        return list(result)

    def compare(self, expected, got, check: str, how: str) -> None:
        for i, (a, b) in enumerate(zip(expected, got, strict=True)):
            for port, x, y in zip(self.block_class.output_ports, a, b, strict=True):
                if not _same(x, y):
                    self.fail(check, i, f"output {port!r} was {x!r} on the first run, {y!r} {how}")

    def call(self, block: Block, method: str, *args: Any, step: int = 0) -> Any:
        try:
            return getattr(block, method)(*args)
        except AssertionError:
            raise
        except Exception as exc:
            self.fail(f"{method} runs", step, f"raised {type(exc).__name__}: {exc}", exc)

    def fail(self, check: str, step: int, detail: str, cause: BaseException | None = None):
        name = f"{self.block_class.__name__} ({self.block_class.type_name})"
        message = (
            f"{name}: check {check!r} failed at step {step} with {self.params!r}, "
            f"seed {self.seed}: {detail}"
        )
        raise AssertionError(message) from cause


# -- the environment contract ----------------------------------------------------------


def check_environment(env: Any, seed: int = 0, steps: int = 50) -> None:
    """Assert a backend keeps the environment contract over ``steps`` steps, then close it.

    The commands are drawn within the declared action ranges from ``seed``. Checked: the
    declared ports are resolved; readings from ``reset`` and ``step`` fit the observation
    ports and truth rows fit ``records()`` (``take_records`` gives them back as columns),
    which gives each known ground-truth column (``Truth``) its kind, and names the values
    of those that are labelled; ``default_metrics()`` reads only recorded columns;
    ``world_map()`` gives the map format of ``appraisal_flow.reports.maps`` as JSON, and
    the optional ``count_obstacles(None)`` the radius and the free floor's count;
    an earlier step's readings are not changed by later steps; ``reset`` with the same seed
    replays the run, and takes another seed as an int or a ``SeedSequence``; an action
    beyond its range acts as the clipped one (``out_of_range = "clip"``) or is refused
    with ValueError and changes nothing (``"refuse"``); ``state()`` gives named arrays that
    later steps leave alone, and ``load_state`` of it continues bit for bit; ``identity()``
    names its files; ``close()`` twice is harmless. A failure raises AssertionError naming
    the backend, the check, the step and the seed.
    """
    if steps < 2:
        raise ValueError(f"check_environment needs at least 2 steps, not {steps}")
    _EnvironmentContract(env, seed).check(steps)


class _EnvironmentContract:
    """One contract check: one environment, seed and command sequence."""

    def __init__(self, env: Any, seed: int):
        self.env, self.seed = env, seed

    def check(self, steps: int) -> None:
        self.check_ports()
        self.check_known_truth()
        self.check_default_metrics()
        self.check_world_map()
        self.check_count_obstacles()
        rng = np.random.default_rng(self.seed)
        actions = [{port: _draw(t, rng) for port, t in self.actions.items()} for _ in range(steps)]
        first = self.run(actions, strict=True)
        self.compare(first, self.run(actions), "reset with the same seed replays the run")
        for other in (self.seed + 1, np.random.SeedSequence(self.seed + 1)):
            self.check_readings(self.call("reset", other), "reset readings fit", 0)
        self.check_restore(actions, first)
        self.check_out_of_range(actions, first)
        self.check_identity()
        for _ in range(2):
            self.call("close", step=steps)

    def check_ports(self) -> None:
        self.observations = self.call("observations")
        self.actions = self.call("actions")
        self.records = self.call("records")
        for what, ports in (
            ("observations", self.observations),
            ("actions", self.actions),
            ("records", self.records),
        ):
            for port, t in ports.items():
                why = None
                if not isinstance(t, PortType):
                    why = f"is a {type(t).__name__}, not a PortType"
                elif not t.resolved:
                    why = f"{t.describe()} is not resolved"
                why = why or t.check_names()
                if why:
                    self.fail("declared ports are resolved", 0, f"{what}()[{port!r}] {why}")

    def check_known_truth(self) -> None:
        """The ground truth the framework knows has its kind (and its values' names)."""
        for truth in offered(self.records):
            t = self.records[truth.key]
            why = None
            if t.kind != truth.kind or t.shape:
                why = f"is {t.describe()}, not a {truth.kind}"
            elif truth.labelled and not isinstance(t.labels, tuple):
                why = "names none of its values (labels)"
            if why:
                detail = f"records()[{truth.key!r}] ({truth.meaning}) {why}"
                self.fail("known ground truth has its kind", 0, detail)

    def check_default_metrics(self) -> None:
        """Every series a default metric reads is a recorded column."""
        metrics = self.call("default_metrics")
        check = "default metrics read recorded columns"
        if not isinstance(metrics, dict):
            self.fail(check, 0, f"default_metrics() gave a {type(metrics).__name__}")
        recorded = {f"{SUPERVISOR}.{key}" for key in self.records}
        for name, column in metrics.items():
            if not isinstance(column, dict) or "of" not in column:
                self.fail(check, 0, f"metric {name!r} is no mapping with 'of'")
            for key in ("of", "when", "unless"):
                if key in column and column[key] not in recorded:
                    detail = f"metric {name!r} reads {column[key]!r}, which records() lacks"
                    self.fail(check, 0, detail)

    def check_world_map(self) -> None:
        """``world_map()`` is the map format the reports draw, and a run can keep it."""
        world = self.call("world_map")
        why = _map_fault(world)
        if why:
            self.fail("world_map gives a map the reports draw", 0, why)

    def check_count_obstacles(self) -> None:
        """The optional ``count_obstacles(None)`` gives what a run keeps of it: the radius
        (m, above 0) and the free floor's count (a number, or None)."""
        if getattr(self.env, "count_obstacles", None) is None:
            return
        from appraisal_flow.reports.metrics import OBSTACLE_KEYS

        kept = self.call("count_obstacles", None)
        check = "count_obstacles gives a radius and a count"
        if not isinstance(kept, dict) or set(kept) != set(OBSTACLE_KEYS):
            self.fail(check, 0, f"got {_kinds(kept)}, expected the keys {list(OBSTACLE_KEYS)}")
        radius, uniform = (kept[key] for key in OBSTACLE_KEYS)
        if not _positive(radius) or not (uniform is None or _number(uniform) and uniform >= 0):
            self.fail(check, 0, f"radius {radius!r} m and count {uniform!r}: not both numbers")

    def run(self, actions: list[dict], strict: bool = False) -> list[tuple[dict, dict]]:
        """Reset with the seed and step through ``actions``: the readings of the reset
        (with no truth) and of every step with its truth, as copies."""
        readings = self.call("reset", self.seed)
        if strict:
            self.check_readings(readings, "reset readings fit", 0)
            self.call("take_records")  # forget what reset may have recorded
        kept = [(_copy(readings), {})]
        # the very values (a backend's readings may be a view, valid until its next step,
        # but an array it handed out must not change later)
        returned = [dict(readings)]
        for i, action in enumerate(actions, start=1):
            readings, truth = self.step(action, i)
            if strict:
                self.check_readings(readings, "step readings fit", i)
                self.check_truth(truth, i)
            kept.append((_copy(readings), _copy(truth)))
            returned.append(dict(readings))
        if strict:
            for j, ((before, _), now) in enumerate(zip(kept, returned, strict=True)):
                if not _same(before, _copy(now)):
                    self.fail(
                        "earlier readings are not modified",
                        len(actions),
                        f"the readings returned at step {j} were changed by later steps",
                    )
            self.check_columns(self.call("take_records", step=len(actions)), len(actions))
        return kept

    def step(self, action: dict, i: int) -> tuple[Mapping, Mapping]:
        result = self.call("step", action, step=i)
        if not isinstance(result, tuple) or len(result) != 2:
            self.fail("step returns readings and truth", i, f"got {type(result).__name__}")
        return result

    def steps(self, actions: list[dict], start: int) -> list[tuple[dict, dict]]:
        """Step through ``actions`` (numbered from ``start``): copies of what each gave."""
        return [
            (_copy(readings), _copy(truth))
            for readings, truth in (
                self.step(action, i) for i, action in enumerate(actions, start=start)
            )
        ]

    def check_readings(self, readings: Any, check: str, i: int) -> None:
        self.check_row(readings, self.observations, check, "observations", i)

    def check_truth(self, truth: Any, i: int) -> None:
        self.check_row(truth, self.records, "truth rows fit records()", "records", i)
        if not callable(getattr(truth, "copy", None)):
            self.fail("truth rows copy to a dict", i, f"{type(truth).__name__} has no copy()")
        kept = truth.copy()
        if type(kept) is not dict or kept.keys() != truth.keys():
            self.fail("truth rows copy to a dict", i, f"copy() gave {type(kept).__name__}")

    def check_row(self, row: Any, ports: dict, check: str, declared: str, i: int) -> None:
        if not isinstance(row, Mapping):
            self.fail(check, i, f"expected a mapping, got {type(row).__name__}")
        if set(row) != set(ports):
            self.fail(
                check,
                i,
                f"keys {sorted(row)} differ from the declared {declared} {sorted(ports)}",
            )
        for port, t in ports.items():
            why = t.check_value(row[port])
            if why:
                self.fail(check, i, f"{port!r} ({t.describe()}): {why}")

    def check_columns(self, columns: Any, steps: int) -> None:
        check = "take_records gives the truth rows as columns"
        if not isinstance(columns, Mapping) or set(columns) != set(self.records):
            keys = sorted(columns) if isinstance(columns, Mapping) else type(columns).__name__
            self.fail(check, steps, f"got {keys}, expected {sorted(self.records)}")
        for column, t in self.records.items():
            values = np.asarray(columns[column])
            if values.shape != (steps, *t.shape):
                self.fail(check, steps, f"{column!r} has shape {values.shape} after {steps} steps")
            why = replace(t, shape=values.shape).check_value(values)
            if why:
                self.fail(check, steps, f"{column!r} ({t.describe()}): {why}")

    def check_restore(self, actions: list[dict], first: list) -> None:
        """Save halfway, go on, restore the saved state, go on again: the same run."""
        half = len(actions) // 2
        self.call("reset", self.seed)
        self.steps(actions[:half], 1)
        state = self.call("state", step=half)
        if not isinstance(state, dict) or not all(
            isinstance(k, str) and isinstance(v, np.ndarray) for k, v in state.items()
        ):
            self.fail("state() gives named arrays", half, f"got {_kinds(state)}")
        saved = _copy(state)
        self.steps(actions[half:], half + 1)
        if not _same(saved, _copy(state)):
            changed = [k for k in saved if not _same(saved[k], state.get(k))]
            self.fail(
                "state() is not changed by later steps",
                len(actions),
                f"entries {changed} of the state saved at step {half} changed",
            )
        readings = self.call("load_state", saved, step=half)
        check = "load_state continues bit for bit"
        self.check_readings(readings, check, half)
        again = [(_copy(readings), first[half][1])]  # load_state gives readings, no truth
        again += self.steps(actions[half:], half + 1)
        self.compare(first[half:], again, check, half)

    def check_out_of_range(self, actions: list[dict], first: list) -> None:
        """Each bounded action beyond either end, then the fixed commands."""
        policy = getattr(type(self.env), "out_of_range", None)
        if policy not in ("clip", "refuse"):
            self.fail("out_of_range is 'clip' or 'refuse'", 0, f"it is {policy!r}")
        tail = actions[1:4]
        for port, t in self.actions.items():
            for end, bound in (("low", t.low), ("high", t.high)):
                if bound is None or t.kind == "bool":
                    continue
                beyond = bound - (1 + abs(bound)) if end == "low" else bound + (1 + abs(bound))
                bad = {**actions[0], port: _filled(t, beyond)}
                clipped = {**actions[0], port: _filled(t, bound)}
                what = f"{port!r} = {beyond:g}, beyond its {end} bound {bound:g}"
                if policy == "clip":
                    self.check_clipped(bad, clipped, tail, what)
                else:
                    self.check_refused(bad, actions, first, what)

    def check_clipped(self, bad: dict, clipped: dict, tail: list[dict], what: str) -> None:
        self.call("reset", self.seed)
        start = _copy(self.call("state"))
        with warnings.catch_warnings():  # a backend may warn of a clipped command: sent here
            warnings.simplefilter("ignore")  # on purpose
            run = self.steps([bad, *tail], 1)
        self.call("load_state", start)
        expected = self.steps([clipped, *tail], 1)
        self.compare(expected, run, "an action out of range acts as the clipped one", 1, what)

    def check_refused(self, bad: dict, actions: list[dict], first: list, what: str) -> None:
        self.call("reset", self.seed)
        try:
            self.env.step(bad)
        except ValueError:
            pass
        except Exception as exc:
            self.fail("an action out of range is refused", 1, f"{what}: raised {exc!r}", exc)
        else:
            self.fail("an action out of range is refused", 1, f"{what}: no ValueError")
        again = self.steps(actions[:3], 1)
        self.compare(first[1:4], again, "a refused action changes nothing", 1, what)

    def check_identity(self) -> None:
        identity = self.call("identity")
        if not isinstance(identity, dict) or not all(
            isinstance(k, str) and isinstance(v, str) for k, v in identity.items()
        ):
            self.fail("identity() names its files as text", 0, f"got {_kinds(identity)}")

    def compare(self, expected: list, got: list, check: str, start: int = 0, how: str = ""):
        """Bitwise equal (readings, truth) pairs, numbered from step ``start``."""
        for i, ((readings_a, truth_a), (readings_b, truth_b)) in enumerate(
            zip(expected, got, strict=True), start=start
        ):
            for what, a, b in (("reading", readings_a, readings_b), ("truth", truth_a, truth_b)):
                for key in a:
                    if not _same(a[key], b.get(key)):
                        detail = f"{what} {key!r} was {a[key]!r}, then {b.get(key)!r}"
                        self.fail(check, i, f"{how}: {detail}" if how else detail)

    def call(self, method: str, *args: Any, step: int = 0) -> Any:
        try:
            return getattr(self.env, method)(*args)
        except AssertionError:
            raise
        except Exception as exc:
            self.fail(f"{method} runs", step, f"raised {type(exc).__name__}: {exc}", exc)

    def fail(self, check: str, step: int, detail: str, cause: BaseException | None = None):
        message = (
            f"{type(self.env).__name__}: check {check!r} failed at step {step}, "
            f"seed {self.seed}: {detail}"
        )
        raise AssertionError(message) from cause


MAP_KEYS = ("name", "size", "floor_color", "border", "shapes")  # reports.maps' format
SHAPE_KEYS = ("kind", "name", "color", "center", "yaw_deg", "height", "solid", "forbidden")


def _map_fault(world: Any) -> str | None:
    """What keeps ``world`` from being a map the reports draw (``reports.maps``), or None."""
    import json

    if not isinstance(world, dict):
        return f"got a {type(world).__name__}, not a dict"
    missing = [k for k in MAP_KEYS if k not in world]
    if missing:
        return f"it has no {missing[0]!r} (a map has {', '.join(MAP_KEYS)})"
    size = world["size"]
    if not (isinstance(size, list) and len(size) == 2 and all(_positive(v) for v in size)):
        return f"size {size!r} is not [x, y] in m, both above 0"
    if not isinstance(world["shapes"], list):
        return f"shapes is a {type(world['shapes']).__name__}, not a list"
    for k, shape in enumerate(world["shapes"]):
        keys = [key for key in SHAPE_KEYS if key not in shape] if isinstance(shape, dict) else []
        if not isinstance(shape, dict) or keys:
            return f"shapes[{k}] has no {keys[0] if keys else 'keys'!r}"
        if shape.get("size") is None and shape.get("radius") is None:
            return f"shapes[{k}] has neither a size nor a radius"
    try:
        json.dumps(world, allow_nan=False)
    except (TypeError, ValueError) as exc:
        return f"it is not plain data a run can keep as map.json: {exc}"
    return None


def _number(value: Any) -> bool:
    """A finite int or float (a bool is none)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _positive(value: Any) -> bool:
    return _number(value) and value > 0


def _draw(t: PortType, rng: np.random.Generator) -> Any:
    """A command of type ``t`` within its range (unbounded ends: -1 or 1 beyond the other)."""
    low = t.low if t.low is not None else (t.high - 2 if t.high is not None else -1)
    high = t.high if t.high is not None else low + 2
    shape = t.shape or None
    if t.kind == "bool":
        value = rng.random(shape) < 0.5
    elif t.kind == "int":
        value = rng.integers(math.ceil(low), math.floor(high) + 1, shape)
    else:
        value = rng.uniform(low, high, shape)
    return value if t.shape else {"float": float, "int": int, "bool": bool}[t.kind](value)


def _filled(t: PortType, value: float) -> Any:
    """``value`` as a command of type ``t``: a scalar, or an array of it."""
    scalar = int(value) if t.kind == "int" else float(value)
    return np.full(t.shape, scalar, dtype=t.dtype) if t.shape else scalar


def _copy(row: Mapping) -> dict[str, Any]:
    """A mapping as a plain dict of copies (reading each entry, as a lazy one wants)."""
    return {k: copy.deepcopy(row[k]) for k in row}


def _kinds(value: Any) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k!r}: {type(v).__name__}" for k, v in value.items()) + "}"
    return type(value).__name__


def _snapshot(state: dict[str, Any]) -> dict[str, Any]:
    return {k: copy.deepcopy(v) for k, v in state.items()}


def _same(a: Any, b: Any) -> bool:
    """Bitwise equality of two values: same types, shapes, dtypes and bytes."""
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, np.ndarray):
        return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
    if isinstance(a, (float, np.floating)):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return bool(a == b)


def _name(block: Block) -> str:
    return f"{type(block).__name__} ({block.type_name})"


def _describe(inputs: dict[str, PortType]) -> str:
    return ", ".join(f"{n}: {t.describe()}" for n, t in inputs.items()) or "none"
