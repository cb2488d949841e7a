"""Port types: what a value on a connection is (kind, shape, range).

A port type is declared on a block class and may leave parts open: a length or a
bound named after a param (``Vector("processes")``) is filled in from the block's
params, a length of ``None`` is taken from the connected producer, and
``Like("in")`` copies the resolved type of an input port. Validation resolves
every type before the first step and checks each connection's ends against each
other.

A vector may name its entries (``fields``: the IR sensors ``l90, l45, ...``, a body
representation ``front, left, right, behind``) and an int may name its values
(``labels``: the goals ``forward, turn_left, ...`` for 0, 1, ...). Names show in
``appraisal-flow blocks``, in traces (``body.pattern.front``) and in metrics
(``index: front``, ``value: turn_left``); either may name a param that lists them.
A named vector may also carry ``groups``: named sets of its entries, which a robot file
declares for its sensors by role (``front``, ``left``, ...), so a block picks sensors with
``select`` by role rather than by one robot's indices or names.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np


@dataclass(frozen=True)
class ValueKind:
    """How values of one kind are held everywhere (ports, state, traces, checkpoints, the
    supervisor's records): as numpy arrays of ``dtype``, as Python scalars of ``python``,
    taking values whose numpy dtype kind is one of ``accepts`` (an int takes a bool)."""

    dtype: np.dtype
    python: type
    accepts: str


VALUE_KINDS = {
    "float": ValueKind(np.dtype(np.float64), float, "fiub"),
    "int": ValueKind(np.dtype(np.int64), int, "iub"),
    "bool": ValueKind(np.dtype(np.bool_), bool, "b"),
}
KINDS = tuple(VALUE_KINDS)
_KIND_OF = {"f": "float", "i": "int", "u": "int", "b": "bool"}  # dtype kind -> value kind


Dim = int | str | None  # a fixed length, a param name, or None (taken from the producer)
Bound = float | str | None  # a number, a param name, or None (unbounded)
Names = tuple[str, ...] | str | None  # names, a param that lists them, or None


def index_of(text: str) -> int | None:
    """The index ``text`` writes in ASCII digits (``3`` of ``env.ir.3``), else None.
    ``str.isdigit`` takes '²' too, which ``int`` refuses, and ``int`` refuses over 4,300
    digits: neither is an index."""
    if text.isascii() and text.isdigit() and len(text) <= 100:
        return int(text)
    return None


@dataclass(frozen=True)
class PortType:
    """Kind (float, int, bool), shape (() for a scalar) and an optional closed range."""

    kind: str = "float"
    shape: tuple[Dim, ...] | None = ()  # None: any shape, taken from the producer
    low: Bound = None
    high: Bound = None
    like: str | None = None  # copy the resolved type of this input port
    fields: Names = None  # names of a vector's entries
    labels: Names = None  # names of an int's values, from low up
    groups: tuple[tuple[str, tuple[str, ...]], ...] | None = None  # named sets of fields

    @property
    def resolved(self) -> bool:
        if self.like is not None or self.shape is None:
            return False
        dims_known = all(isinstance(d, int) for d in self.shape)
        named = not isinstance(self.fields, str) and not isinstance(self.labels, str)
        return dims_known and named and not any(isinstance(b, str) for b in (self.low, self.high))

    def describe(self) -> str:
        if self.like:
            return f"like {self.like}"
        text = self.kind if self.shape == () else f"{self.kind}{_shape(self)}"
        if isinstance(self.fields, tuple):
            text = text[:-1] + ": " + ", ".join(self.fields) + "]"
        if self.low is not None or self.high is not None:
            low = "-inf" if self.low is None else _fmt(self.low)
            high = "inf" if self.high is None else _fmt(self.high)
            text += f" in [{low}, {high}]"
        if isinstance(self.labels, tuple):
            text += " (" + ", ".join(self.value_names()) + ")"
        return text

    def with_params(self, params: Any) -> PortType:
        """Fill in lengths, bounds and names named after params."""

        def look(value):
            if isinstance(value, str):
                return getattr(params, value)
            return value

        def names(value):
            return tuple(look(value)) if isinstance(value, str) else value

        return replace(
            self,
            shape=None if self.shape is None else tuple(look(d) for d in self.shape),
            low=look(self.low),
            high=look(self.high),
            fields=names(self.fields),
            labels=names(self.labels),
        )

    def field_index(self, name: str | int) -> int | None:
        """The position of entry ``name`` (a field name or an index), or None."""
        if isinstance(name, int) and not isinstance(name, bool):
            return name if self.shape and 0 <= name < self.shape[0] else None
        if isinstance(self.fields, tuple) and name in self.fields:
            return self.fields.index(name)
        return None

    def entry(self, text: str) -> int | None:
        """The position of the entry ``text`` names after its port (``env.ir.3``,
        ``body.pattern.front``): an index (``index_of``), or a field's name."""
        index = index_of(text)
        return self.field_index(text if index is None else index)

    def select(self, names: list[int | str]) -> list[int] | str:
        """The entries ``names`` pick, in order: each an index, a field's name or a group's
        (all its fields, in the group's order); or why they do not fit (a text)."""
        groups = dict(self.groups or ())
        picked: list[int] = []
        for name in names:
            members = groups.get(name, [name]) if isinstance(name, str) else [name]
            for member in members:
                index = self.field_index(member)
                if index is None:
                    return _unknown_entry(self, name)
                picked.append(index)
        repeated = sorted({i for i in picked if picked.count(i) > 1})
        if repeated:
            return f"{names} pick {', '.join(self.entry_name(i) for i in repeated)} twice"
        return picked

    def entry_name(self, index: int) -> str:
        """Entry ``index``'s field name, else the index as text."""
        return self.fields[index] if isinstance(self.fields, tuple) else str(index)

    def value_names(self) -> list[str]:
        """``value=label`` for each labelled value of an int port."""
        first = int(self.low) if isinstance(self.low, (int, float)) else 0
        return [f"{first + k}={label}" for k, label in enumerate(self.labels or ())]

    def label_value(self, name: Any) -> Any:
        """The int a label stands for (``turn_left`` -> 1); anything else as it is."""
        if isinstance(name, str) and isinstance(self.labels, tuple) and name in self.labels:
            first = int(self.low) if isinstance(self.low, (int, float)) else 0
            return first + self.labels.index(name)
        return name

    def column_names(self, endpoint: str) -> list[str]:
        """Trace column names of this port's values: ``endpoint`` for a scalar, then
        ``endpoint.field`` for named entries, else ``endpoint[k]`` (flattened)."""
        if not self.shape:
            return [endpoint]
        if isinstance(self.fields, tuple) and len(self.shape) == 1:
            return [f"{endpoint}.{name}" for name in self.fields]
        size = int(np.prod(self.shape))
        return [f"{endpoint}[{k}]" for k in range(size)]

    def check_names(self) -> str | None:
        """Why the resolved fields or labels do not fit the shape and range, or None."""
        if isinstance(self.fields, tuple):
            if len(self.shape or ()) != 1:
                return (
                    f"fields {list(self.fields)} name the entries of a vector, not {_shape(self)}"
                )
            if len(self.fields) != self.shape[0]:
                return f"{len(self.fields)} fields {list(self.fields)} for length {self.shape[0]}"
            if len(set(self.fields)) != len(self.fields):
                return f"fields {list(self.fields)} repeat a name"
        for group, members in self.groups or ():
            unknown = [m for m in members if m not in (self.fields or ())]
            if unknown:
                return f"group {group!r} names {', '.join(unknown)}, not among the fields"
        if isinstance(self.labels, tuple):
            if self.kind != "int":
                return f"labels {list(self.labels)} name the values of an int, not a {self.kind}"
            if len(set(self.labels)) != len(self.labels):
                return f"labels {list(self.labels)} repeat a name"
        return None

    @property
    def dtype(self) -> np.dtype:
        """The numpy dtype an array of this kind is held in."""
        return VALUE_KINDS[self.kind].dtype

    def scalar(self, value: Any) -> Any:
        """``value`` as the Python scalar of this kind (``int(3.0)``)."""
        return VALUE_KINDS[self.kind].python(value)

    def zero(self) -> Any:
        """The value a delayed connection holds before its producer's first step."""
        return np.zeros(self.shape, self.dtype) if self.shape else self.scalar(0)

    def check_value(self, value: Any) -> str | None:
        """Why a port's value does not fit this type, or None when it does (debug mode): a
        scalar type takes a Python or numpy number, any other a numpy array."""
        if self.shape:
            if not isinstance(value, np.ndarray):
                return f"expected an array {self.describe()}, got {type(value).__name__}"
        elif not isinstance(value, (bool, int, float, np.bool_, np.number)):
            return f"expected a {self.kind}, got {type(value).__name__} {value!r}"
        return self.check_array(np.asarray(value))

    def check_array(
        self, array: np.ndarray, rows: bool = False, dtype: np.dtype | None = None
    ) -> str | None:
        """Why ``array`` does not hold a value of this type, or None: the one check of
        values against a type, for port values and saved state alike.

        ``rows``: the array holds one value per row (a record field); ``dtype``: the
        values are to be stored as this dtype (a state stored compactly) and must fit it.
        """
        target = np.dtype(dtype) if dtype is not None else self.dtype
        shape = array.shape[1:] if rows else array.shape
        if (rows and array.ndim == 0) or shape != tuple(self.shape):
            want = f"(n, {', '.join(map(str, self.shape))})" if rows else str(tuple(self.shape))
            return f"shape {array.shape}, expected {want}"
        if array.dtype.kind not in VALUE_KINDS[_KIND_OF[target.kind]].accepts:
            return f"{array.dtype} values cannot be stored as {target}"
        if not array.size:
            return None
        if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
            return (
                f"value {array.item()!r} is not finite"
                if not array.ndim
                else "values are not all finite"
            )
        low, high = array.min().item(), array.max().item()
        held = np.iinfo(target) if target.kind in "iu" else None
        if held is not None and not (held.min <= low and high <= held.max):
            return f"values outside what {target} holds"
        if self.low is not None and low < self.low:
            return f"value {low!r} below the declared low bound {self.low}"
        if self.high is not None and high > self.high:
            return f"value {high!r} above the declared high bound {self.high}"
        return None


def compatible(producer: PortType, consumer: PortType, relabel: bool = False) -> str | None:
    """Why a producer of one type may not feed a consumer of another, or None.

    Named entries must agree unless the connection says ``relabel: true``."""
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
    named = isinstance(producer.fields, tuple) and isinstance(consumer.fields, tuple)
    if named and producer.fields != consumer.fields and not relabel:
        return (
            f"fields ({', '.join(producer.fields)}) differ from ({', '.join(consumer.fields)}):"
            " add 'relabel: true' to the connection if the order is meant"
        )
    return None


def Scalar(low: Bound = None, high: Bound = None) -> PortType:  # noqa: N802
    """A float, optionally within [low, high]."""
    return PortType("float", (), low, high)


def Integer(low: Bound = None, high: Bound = None, labels: Names = None) -> PortType:  # noqa: N802
    """An int (an index, a level, a count), optionally within [low, high]; ``labels`` name
    the values from ``low`` up (``labels=("forward", "turn_left")``: 0 forward, 1 turn_left)."""
    return PortType("int", (), low, high, labels=labels)


def Event() -> PortType:  # noqa: N802
    """A bool: something happens on this step or not."""
    return PortType("bool")


def Vector(  # noqa: N802
    n: Dim = None,
    low: Bound = None,
    high: Bound = None,
    kind: str = "float",
    fields: Names = None,
    groups: dict[str, list[str]] | None = None,
) -> PortType:
    """A 1-d array of length n (a number, a param name, or None: from the producer).

    ``fields`` names the entries (a tuple, or a param that lists them); with a tuple of
    names the length may be left out: ``Vector(fields=("front", "left", "right", "behind"))``.
    ``groups`` names sets of those entries (``{"ahead": ["l15", "r15"]}``).
    """
    if n is None and isinstance(fields, (tuple, list)):
        n = len(fields)
    return PortType(
        kind,
        (n,),
        low,
        high,
        fields=tuple(fields) if isinstance(fields, list) else fields,
        groups=None if groups is None else tuple((g, tuple(m)) for g, m in groups.items()),
    )


def Array(*shape: Dim, low: Bound = None, high: Bound = None, kind: str = "float") -> PortType:  # noqa: N802
    """An n-d array, e.g. ``Array(160, 3, low=0, high=255, kind="int")`` for a camera row."""
    return PortType(kind, tuple(shape), low, high)


def Signal() -> PortType:  # noqa: N802
    """A float scalar or vector of any length, as the producer gives it."""
    return PortType("float", None)


def Like(port: str) -> PortType:  # noqa: N802
    """The same type as the (resolved) input port ``port``."""
    return PortType(like=port)


def _unknown_entry(t: PortType, name: int | str) -> str:
    if isinstance(name, int):
        return f"no entry {name}: the input has only {t.shape[0] if t.shape else 0}"
    known = [*(g for g, _ in t.groups or ()), *(t.fields or ())]
    return f"no sensor or group {name!r} (known: {', '.join(known) or 'none'})"


def _shape(t: PortType) -> str:
    if t.shape is None:
        return "[any]"
    if not t.shape:
        return "scalar"
    return "[" + ",".join("*" if d is None else str(d) for d in t.shape) + "]"


def _fmt(x: Any) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)
