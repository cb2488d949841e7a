"""The block: a typed step function with params, ports and state.

A block class declares its params as a nested pydantic ``Params`` model and its ports
as class attributes ``name = In(type)`` / ``name = Out(type)`` (a trailing underscore
is dropped, so ``in_`` declares the port ``in``). ``step`` takes the inputs in declared
order and returns the single output, a tuple of outputs in declared order, or None.

Contract: ``reset(rng)`` builds all state from scratch; ``step`` never mutates its
inputs nor an array it returned on an earlier step; random draws come only from the
rng given to ``reset``.
"""

from __future__ import annotations

import difflib
import importlib
from dataclasses import replace
from importlib.metadata import entry_points
from typing import Any, ClassVar

import numpy as np
from pydantic import BaseModel, ConfigDict

from appraisal_flow.core.ports import PortType


class BlockParams(BaseModel):
    """Base of every block's ``Params``: frozen, unknown params rejected."""

    model_config = ConfigDict(frozen=True, extra="forbid")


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
    environment: ClassVar[str | None] = None  # e.g. "khepera": needs a simulator
    type_name: ClassVar[str] = ""
    input_ports: ClassVar[dict[str, In]] = {}
    output_ports: ClassVar[dict[str, Out]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        inputs = dict(cls.input_ports)
        outputs = dict(cls.output_ports)
        for attr, value in list(vars(cls).items()):
            if isinstance(value, In):
                inputs[attr.rstrip("_")] = value
            elif isinstance(value, Out):
                outputs[attr.rstrip("_")] = value
        cls.input_ports, cls.output_ports = inputs, outputs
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
        self.env: Any = None

    def resolve_outputs(self, inputs: dict[str, PortType]) -> dict[str, PortType]:
        """Output types once the input types are known.

        A ``Like`` port takes an input's kind and shape, not its range: a gain or a sum
        can leave the range of what it reads.
        """
        return {
            name: replace(inputs[t.like], low=t.low, high=t.high, like=None) if t.like else t
            for name, t in self.outputs.items()
        }

    def check_inputs(self, inputs: dict[str, PortType]) -> str | None:
        """Why these resolved input types do not go together (e.g. unequal shapes), or None."""
        return None

    def bind(self, env: Any) -> None:
        """Called before the first step for blocks that declare an ``environment``."""
        self.env = env

    def reset(self, rng: np.random.Generator) -> None:
        """Build the block's state from scratch."""

    def step(self, *inputs: Any) -> Any:
        raise NotImplementedError(f"{type(self).__name__}.step")

    def state_dict(self) -> dict[str, np.ndarray]:
        """The block's state as named arrays, for checkpoints and inspection."""
        return {}

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore what ``state_dict`` gave."""
        if state:
            raise NotImplementedError(f"{type(self).__name__} has no state to load")

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, params={self.params!r})"


def _inherited(cls: type, attr: str) -> Any:
    return getattr(cls.__mro__[1], attr, None)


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


def block_class(type_name: str) -> type[Block]:
    """The class for a registered name or a ``pkg.module:Class`` import path."""
    if ":" in type_name:
        module_name, _, attr = type_name.partition(":")
        try:
            module = importlib.import_module(module_name)
        except Exception as exc:  # an import error in user code is the user's to see
            raise UnknownBlockType(f"cannot import module {module_name!r}: {exc}") from None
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
