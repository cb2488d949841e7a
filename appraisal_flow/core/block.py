"""The block: a typed step function with params, ports and state.

A block class declares its params as a nested pydantic ``Params`` model, its ports as
class attributes ``name = In(type)`` / ``name = Out(type)`` (a trailing underscore is
dropped, so ``in_`` declares the port ``in``) and its state as ``name = State(type)``
(``appraisal_flow.core.state``). ``step`` takes the inputs in declared order, its
parameters named as the input ports are declared (``def step(self, in_, when)``), or any
inputs as ``*inputs``; a class whose ``step`` names them otherwise is refused when it is
defined, so two swapped ``In`` lines cannot swap the values silently. ``step`` returns the
single output, a tuple of outputs in declared order, or None.

Contract: ``reset(rng)`` finds every declared state freshly allocated and builds the
rest from scratch; between steps the block changes nothing but its declared state (the
engine saves and restores it); ``step`` never mutates its inputs nor an array it returned
on an earlier step; random draws come only from the rng given to ``reset``, kept as it is.

A block computes; it does not draw or write files. What it leaves at the end of a run is
declared: ``leaves = {"store": "colour_patterns"}`` names declared state (or a param) and
the kind of data it is; the run writes it readably (``core.state.readable``) and the
reports draw it by its kind, knowing nothing of the block.
"""

from __future__ import annotations

import difflib
import functools
import importlib
import inspect
import sys
from dataclasses import replace
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict

from appraisal_flow.core.ports import PortType
from appraisal_flow.core.state import (
    ResolvedState,
    State,
    keys,
    like,
    resolve_declared,
    restore,
    save,
)


class BlockParams(BaseModel):
    """Base of every block's ``Params``: frozen, unknown params rejected, numbers finite
    (a block that means infinity by a param says so with its own ``model_config``)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)


class In:
    """An input port. With a ``default`` it may stay unconnected."""

    def __init__(self, type: PortType, default: Any = None, doc: str = ""):
        self.type, self.default, self.doc = type, default, doc

    @property
    def required(self) -> bool:
        return self.default is None


class Out:
    """An output port."""

    def __init__(self, type: PortType, doc: str = ""):
        self.type, self.doc = type, doc


class Block:
    """Base class of all blocks; see the module docstring for the contract."""

    Params: ClassVar[type[BlockParams]] = BlockParams
    type_name: ClassVar[str] = ""
    input_ports: ClassVar[dict[str, In]] = {}
    output_ports: ClassVar[dict[str, Out]] = {}
    declared_state: ClassVar[dict[str, State]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        inputs = dict(cls.input_ports)
        outputs = dict(cls.output_ports)
        state = dict(cls.declared_state)
        for attr, value in list(vars(cls).items()):
            if isinstance(value, In):
                inputs[attr.rstrip("_")] = value
            elif isinstance(value, Out):
                outputs[attr.rstrip("_")] = value
            elif isinstance(value, State):
                state[attr] = value
        cls.input_ports, cls.output_ports, cls.declared_state = inputs, outputs, state
        _check_step_parameters(cls)
        unknown = set(cls.leaves) - set(state) - set(cls.Params.model_fields)
        if unknown:
            raise TypeError(
                f"{cls.__qualname__}.leaves: {', '.join(sorted(unknown))} is neither declared "
                "state nor a param"
            )
        if "reset" in vars(cls):
            cls.reset = _after_fresh_state(vars(cls)["reset"])
        if not cls.type_name or cls.type_name == _inherited(cls, "type_name"):
            cls.type_name = f"{cls.__module__}:{cls.__qualname__}"

    def __init__(self, params: BlockParams | None = None, name: str = "", **values: Any):
        self.params = params if params is not None else self.Params(**values)
        self.name = name or type(self).__name__.lower()
        self.inputs: dict[str, PortType] = {
            n: p.type.with_params(self.params) for n, p in self.input_ports.items()
        }
        self.outputs: dict[str, PortType] = {
            n: p.type.with_params(self.params) for n, p in self.output_ports.items()
        }
        self.state_types: dict[str, ResolvedState] = {
            n: resolve_declared(s, self.params) for n, s in self.declared_state.items()
        }

    def resolve_outputs(self, inputs: dict[str, PortType]) -> dict[str, PortType]:
        """Output types once the input types are known.

        A ``Like`` port takes an input's kind and shape, not its range: a gain or a sum
        can leave the range of what it reads.
        """
        return {
            name: replace(inputs[t.like], low=t.low, high=t.high, like=None) if t.like else t
            for name, t in self.outputs.items()
        }

    def resolve_state(self, inputs: dict[str, PortType]) -> dict[str, ResolvedState]:
        """State types once the input types are known (a ``Like`` state takes an input's
        kind and shape)."""
        return {name: like(s, inputs) for name, s in self.state_types.items()}

    def check_inputs(self, inputs: dict[str, PortType]) -> str | tuple | None:
        """Why these resolved input types do not go together (e.g. unequal shapes), or None.

        Return ``(param_path, message)`` (``(("processes", 2, "sensors"), "no sensor x")``)
        to have the problem reported at that param's own line, or ``(input_port, message)``
        (``("tendency", "...")``) at the line of the connection that feeds the port."""
        return None

    def check_steps(self, steps: int) -> str | tuple | None:
        """Why a run of ``steps`` steps cannot use these params (a learning window longer
        than the run), or None; a ``(param_path, message)`` is reported at the param."""
        return None

    def reset(self, rng: np.random.Generator) -> None:
        """Build the block's state from scratch (declared state is already fresh)."""
        self.fresh_state()

    def step(self, *inputs: Any) -> Any:
        raise NotImplementedError(f"{type(self).__name__}.step")

    def loaded(self) -> None:
        """Rebuild what ``reset`` derived from the declared state, after a load (caches)."""

    # what a block leaves at the end of a run, each declared state entry (or param) it
    # names with the kind of data it is ("colour_patterns"): the run writes them into
    # ``<block name>.json`` and ``appraisal_flow.reports.leaves`` draws the kinds it knows
    leaves: ClassVar[dict[str, str]] = {}

    # -- declared state: allocated, saved and restored by the engine -------------------------

    def fresh_state(self) -> None:
        """Set every declared state to a new value: zeros (or its initial), an empty list."""
        for name, declared in self.state_types.items():
            if not declared.resolved:
                raise TypeError(
                    f"{type(self).__name__}.{name}: state type {declared.describe()} is not "
                    "resolved (build the block through a graph or testing.build_block)"
                )
            setattr(self, name, declared.fresh())

    def state_dict(self) -> dict[str, np.ndarray]:
        """The declared state as named arrays (copies): ``name``, or ``name.field`` for a
        record list."""
        out: dict[str, np.ndarray] = {}
        for name, declared in self.state_types.items():
            out.update(save(name, getattr(self, name), declared))
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what ``state_dict`` gave; a missing, unknown or ill-fitting array is a
        ``ValueError`` naming it, and nothing is changed."""
        for name, value in self.check_state(state).items():
            setattr(self, name, value)
        self.loaded()

    def check_state(self, state: dict[str, np.ndarray]) -> dict[str, Any]:
        """The declared state rebuilt from saved arrays, the block left as it is; raises
        ``ValueError`` naming a missing, unknown or ill-fitting array."""
        known: set[str] = set()
        values = {}
        for name, declared in self.state_types.items():
            known |= set(keys(name, declared))
            values[name] = restore(name, state, declared, declared.fresh())
        unknown = sorted(set(state) - known)
        if unknown:
            raise ValueError(f"no such state: {', '.join(unknown)}")
        return values

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, params={self.params!r})"


def _inherited(cls: type, attr: str) -> Any:
    return getattr(cls.__mro__[1], attr, None)


def _check_step_parameters(cls: type) -> None:
    """Refuse a class whose ``step`` does not take its inputs by their declared names, in
    declared order (``in_`` for the port ``in``); ``step(self, *inputs)`` takes any."""
    parameters = list(inspect.signature(cls.step).parameters.values())[1:]
    if [p.kind for p in parameters] == [inspect.Parameter.VAR_POSITIONAL]:
        return
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    names = [p.name for p in parameters]
    if [n.rstrip("_") for n in names] != list(cls.input_ports) or any(
        p.kind not in positional for p in parameters
    ):
        raise TypeError(
            f"{cls.__qualname__}.step takes ({', '.join(names)}), but the block's input ports "
            f"are ({', '.join(cls.input_ports)}): name step's parameters after the inputs, "
            "in the order they are declared (in_ for the port in), or take *inputs"
        )


def _after_fresh_state(reset):
    """A block's own ``reset``, run once its declared state has been freshly allocated."""
    if getattr(reset, "fresh_first", False):
        return reset

    @functools.wraps(reset)
    def reset_after_fresh_state(self, rng):
        self.fresh_state()
        reset(self, rng)

    reset_after_fresh_state.fresh_first = True
    return reset_after_fresh_state


# -- registry -----------------------------------------------------------------

_REGISTRY: dict[str, type[Block]] = {}
_ENTRY_POINTS_LOADED = False
ENTRY_POINT_GROUP = "appraisal_flow.blocks"


def block(name: str):
    """Register a block class under a short name usable as ``type:`` in YAML."""

    def register(cls: type[Block]) -> type[Block]:
        known = _REGISTRY.get(name)
        if known is not None and known.__qualname__ != cls.__qualname__:
            raise ValueError(f"block name {name!r} is taken by {known.__module__}.{known.__name__}")
        cls.type_name = name
        _REGISTRY[name] = cls
        return cls

    return register


class UnknownBlockType(LookupError):
    """A ``type:`` that names no registered block and no importable class."""


def load_entry_points() -> None:
    """Import every module that contributes blocks (ours and third parties')."""
    global _ENTRY_POINTS_LOADED
    if _ENTRY_POINTS_LOADED:
        return
    _ENTRY_POINTS_LOADED = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        ep.load()


def registered_blocks() -> dict[str, type[Block]]:
    load_entry_points()
    return dict(sorted(_REGISTRY.items()))


def find_blocks_beside(graph_file: Path) -> None:
    """Let blocks named by import path (``my_blocks:Leaky``) be found beside the graph
    file or in the current directory, as a user who keeps both together expects: both
    folders go on the import path (at its end, so no module of theirs hides ours). Every
    command that loads a graph a user names calls it."""
    for folder in (str(Path(graph_file).resolve().parent), str(Path.cwd())):
        if folder not in sys.path:
            sys.path.append(folder)


def block_class(type_name: str) -> type[Block]:
    """The class for a registered name or a ``pkg.module:Class`` import path."""
    if ":" in type_name:
        module_name, _, attr = type_name.partition(":")
        try:
            module = importlib.import_module(module_name)
        except (Exception, SystemExit) as exc:  # the user's code failing is theirs to see
            why = f"{type(exc).__name__}: {exc}" if isinstance(exc, SystemExit) else exc
            raise UnknownBlockType(f"cannot import module {module_name!r}: {why}") from None
        cls = getattr(module, attr, None)
        if not (isinstance(cls, type) and issubclass(cls, Block)):
            raise UnknownBlockType(f"{type_name!r} is not a Block class")
        return cls
    load_entry_points()
    if type_name in _REGISTRY:
        return _REGISTRY[type_name]
    near = difflib.get_close_matches(type_name, list(_REGISTRY), n=3)
    hint = f" (did you mean {', '.join(near)}?)" if near else ""
    raise UnknownBlockType(f"unknown block type {type_name!r}{hint}")
