"""Port types: what a value on a connection is (kind, shape, range).

A port type is declared on a block class and may leave parts open: a length or a
bound named after a param (``Vector("processes")``) is filled in from the block's
params, a length of ``None`` is taken from the connected producer, and
``Like("in")`` copies the resolved type of an input port. Validation resolves
every type before the first step and checks each connection's ends against each
other.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

KINDS = ("float", "int", "bool")
Dim = int | str | None  # a fixed length, a param name, or None (taken from the producer)
Bound = float | str | None  # a number, a param name, or None (unbounded)


@dataclass(frozen=True)
class PortType:
    """Kind (float, int, bool), shape (() for a scalar) and an optional closed range."""

    kind: str = "float"
    shape: tuple[Dim, ...] | None = ()  # None: any shape, taken from the producer
    low: Bound = None
    high: Bound = None
    like: str | None = None  # copy the resolved type of this input port

    @property
    def resolved(self) -> bool:
        if self.like is not None or self.shape is None:
            return False
        dims_known = all(isinstance(d, int) for d in self.shape)
        return dims_known and not any(isinstance(b, str) for b in (self.low, self.high))

    def describe(self) -> str:
        if self.like:
            return f"like {self.like}"
        text = self.kind if self.shape == () else f"{self.kind}{_shape(self)}"
        if self.low is not None or self.high is not None:
            low = "-inf" if self.low is None else _fmt(self.low)
            high = "inf" if self.high is None else _fmt(self.high)
            text += f" in [{low}, {high}]"
        return text

    def with_params(self, params: Any) -> PortType:
        """Fill in lengths and bounds named after params."""

        def look(value):
            if isinstance(value, str):
                return getattr(params, value)
            return value

        return replace(
            self,
            shape=None if self.shape is None else tuple(look(d) for d in self.shape),
            low=look(self.low),
            high=look(self.high),
        )

    def zero(self) -> Any:
        """The value a delayed connection holds before its producer's first step."""
        if self.shape:
            return np.zeros(self.shape, dtype=NUMPY_DTYPES[self.kind])
        return {"float": 0.0, "int": 0, "bool": False}[self.kind]

    def check_value(self, value: Any) -> str | None:
        """Why ``value`` does not fit this type, or None when it does (debug mode)."""
        if self.shape:
            if not isinstance(value, np.ndarray):
                return f"expected an array {self.describe()}, got {type(value).__name__}"
            if value.shape != self.shape:
                return f"expected shape {self.shape}, got {value.shape}"
            if np.dtype(value.dtype).kind not in _NUMPY_KINDS[self.kind]:
                return f"expected {self.kind} values, got dtype {value.dtype}"
            if self.kind == "float" and not np.all(np.isfinite(value)):
                return "values are not all finite"
            low = value.min() if value.size else None
            high = value.max() if value.size else None
        else:
            if not isinstance(value, _PYTHON_TYPES[self.kind]):
                return f"expected a {self.kind}, got {type(value).__name__} {value!r}"
            if self.kind == "float" and not np.isfinite(value):
                return f"value {value!r} is not finite"
            low = high = value
        if self.low is not None and low is not None and low < self.low:
            return f"value {low!r} below the declared low bound {self.low}"
        if self.high is not None and high is not None and high > self.high:
            return f"value {high!r} above the declared high bound {self.high}"
        return None


def compatible(producer: PortType, consumer: PortType) -> str | None:
    """Why a producer of one type may not feed a consumer of another, or None."""
    kinds_ok = producer.kind == consumer.kind or (producer.kind, consumer.kind) in {
        ("int", "float"),
        ("bool", "int"),
        ("bool", "float"),
    }
    if not kinds_ok:
        return f"kind {producer.kind} cannot feed {consumer.kind}"
    if consumer.shape is not None and (
        len(producer.shape) != len(consumer.shape)
        or any(c is not None and p != c for p, c in zip(producer.shape, consumer.shape))
    ):
        return f"shape {_shape(producer)} does not match {_shape(consumer)}"
    for end, prod, cons, outside in (
        ("low", producer.low, consumer.low, lambda p, c: p < c),
        ("high", producer.high, consumer.high, lambda p, c: p > c),
    ):
        if cons is not None and prod is not None and outside(prod, cons):
            return f"range {producer.describe()} exceeds {consumer.describe()} at the {end} end"
    return None


def Scalar(low: Bound = None, high: Bound = None) -> PortType:  # noqa: N802
    """A float, optionally within [low, high]."""
    return PortType("float", (), low, high)


def Integer(low: Bound = None, high: Bound = None) -> PortType:  # noqa: N802
    """An int (an index, a level, a count), optionally within [low, high]."""
    return PortType("int", (), low, high)


def Event() -> PortType:  # noqa: N802
    """A bool: something happens on this step or not."""
    return PortType("bool")


def Vector(n: Dim = None, low: Bound = None, high: Bound = None, kind: str = "float") -> PortType:  # noqa: N802
    """A 1-d array of length n (a number, a param name, or None: from the producer)."""
    return PortType(kind, (n,), low, high)


def Array(*shape: Dim, low: Bound = None, high: Bound = None, kind: str = "float") -> PortType:  # noqa: N802
    """An n-d array, e.g. ``Array(160, 3, low=0, high=255, kind="int")`` for a camera row."""
    return PortType(kind, tuple(shape), low, high)


def Signal() -> PortType:  # noqa: N802
    """A float scalar or vector of any length, as the producer gives it."""
    return PortType("float", None)


def Like(port: str) -> PortType:  # noqa: N802
    """The same type as the (resolved) input port ``port``."""
    return PortType(like=port)


NUMPY_DTYPES = {"float": np.float64, "int": np.int64, "bool": np.bool_}
_NUMPY_KINDS = {"float": "fiub", "int": "iub", "bool": "b"}
_PYTHON_TYPES = {
    "float": (float, int, np.floating, np.integer),
    "int": (int, np.integer),
    "bool": (bool, np.bool_),
}


def _shape(t: PortType) -> str:
    if t.shape is None:
        return "[any]"
    if not t.shape:
        return "scalar"
    return "[" + ",".join("*" if d is None else str(d) for d in t.shape) + "]"


def _fmt(x: Any) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)
