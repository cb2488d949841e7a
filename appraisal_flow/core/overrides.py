"""Param overrides from outside a graph file: ``run --set``, ``sweep --set``, sweep files.

A key is parts separated by dots. The longest leading run of parts that names a block is
the block (block names may hold dots: ``seq.novelty``), the next part is the param, and the
rest walk into the param's value, each a key of a mapping or an index into a list:
``focus.goals.2.gain``, ``reflex.motor_table.left``, ``seq.novelty.threshold``.

An override is kept on its block's spec and applied only once the block's class is known
(``apply_overrides``, called by validation), so it can reach into a param the graph leaves
at its default: the walk starts from the param's default in the block's ``Params``.
"""

from __future__ import annotations

import difflib
from collections.abc import Collection
from dataclasses import dataclass, replace
from typing import Annotated, Any

from pydantic import BaseModel, TypeAdapter, ValidationError

from appraisal_flow.core.block import UnknownBlockType, block_class
from appraisal_flow.core.errors import (
    COMMAND_LINE,
    GraphError,
    Location,
    Problem,
    Problems,
    UserError,
)
from appraisal_flow.core.ports import index_of
from appraisal_flow.core.yamlio import parse_yaml

FORM = "expected block.param=value (or block.param.key=value for a nested value)"


@dataclass(frozen=True)
class Override:
    """Set ``param``, or the entry at ``path`` inside it, to ``value``; ``key`` as written."""

    key: str
    param: str
    path: tuple[str, ...]
    value: Any
    where: Location


class OverrideError(ValueError):
    """An override that cannot be applied; the message says why, in the user's terms."""


# -- the key syntax ---------------------------------------------------------------------------


def parse_key(text: str) -> tuple[str, ...]:
    """The parts of ``block.param[.key...]``; ``ValueError`` unless there are two or more,
    none of them empty."""
    parts = _parts(text)
    if parts is None:
        raise ValueError(f"{text!r}: expected block.param (or block.param.key...)")
    return parts


def split_assignment(item: str) -> tuple[str, str]:
    """``key=value`` from the command line to (key, value text), the key's syntax checked."""
    key, sep, text = item.partition("=")
    if not sep or _parts(key) is None:
        raise UserError(Problem(COMMAND_LINE, f"--set {item!r}: {FORM}"))
    return key.strip(), text


def parse_value(text: str, item: str) -> Any:
    """A ``--set`` value, read as YAML (numbers, lists, ...) by the one bounded reader, so a
    value on the command line has the limits and plain tags of a file; ``item`` is the
    whole ``--set`` argument, named in a problem."""
    try:
        return parse_yaml(text, "<value>")
    except UserError as exc:
        reason = exc.problems[0].message
        message = f"--set {item!r}: cannot read the value: {reason}"
        raise UserError(Problem(COMMAND_LINE, message)) from None


def parse_set(items: list[str]) -> list[tuple[str, Any]]:
    """``run --set`` arguments, ``block.param[.key...]=value``, to (key, value) pairs."""
    pairs = []
    for item in items:
        key, text = split_assignment(item)
        pairs.append((key, parse_value(text, item)))
    return pairs


def _parts(text: str) -> tuple[str, ...] | None:
    parts = tuple(part.strip() for part in text.strip().split("."))
    return parts if len(parts) >= 2 and all(parts) else None


def override_for(
    key: str, value: Any, where: Location, blocks: Collection[str], subgraphs: Collection[str]
) -> tuple[str, Override]:
    """The block an override key names (its longest leading run of parts that is a block)
    and the override for it; ``GraphError`` at ``where`` when no block fits."""
    try:
        parts = parse_key(key)
    except ValueError as exc:
        raise GraphError(Problem(where, str(exc))) from None
    for n in range(len(parts), 0, -1):
        block = ".".join(parts[:n])
        if block in blocks:
            if n == len(parts):
                raise GraphError(Problem(where, f"{key}: {block!r} is a block: name a param"))
            return block, Override(key, parts[n], parts[n + 1 :], value, where)
    raise GraphError(Problem(where, f"{key}: {_no_block(parts, list(blocks), subgraphs)}"))


def _no_block(parts: tuple[str, ...], blocks: list[str], subgraphs: Collection[str]) -> str:
    """Which name is missing: parts up to the first that continues no block's name."""
    n = 1
    while n < len(parts) - 1 and any(b.startswith(".".join(parts[:n]) + ".") for b in blocks):
        n += 1
    missing = ".".join(parts[:n])
    if missing in subgraphs:
        inner = [b for b in blocks if b.startswith(missing + ".")]
        return f"{missing!r} is a subgraph: name one of its blocks ({', '.join(inner)})"
    near = difflib.get_close_matches(missing, blocks, n=3)
    hint = f" (did you mean {', '.join(near)}?)" if near else ""
    return f"no block {missing!r}{hint}"


# -- applying ---------------------------------------------------------------------------------


def apply_overrides(block_spec, cls, problems: Problems):
    """A copy of ``block_spec`` with its overrides applied to its params, each overridden
    param then located at its override. One that cannot be applied is left out, with the
    problem added at its location. ``cls`` is the block's class."""
    if not block_spec.overrides:
        return block_spec
    params, where = dict(block_spec.params), dict(block_spec.param_where)
    for override in block_spec.overrides:
        try:
            params[override.param] = _applied(override, params, cls)
        except OverrideError as exc:
            problems.add(override.where, f"{override.key}: {exc}")
            continue
        where[override.param] = override.where
    return replace(block_spec, params=params, param_where=where, overrides=[])


def applied_params(block_spec) -> dict[str, Any]:
    """The block's params with its overrides applied, for dumping; ``GraphError`` if its
    type is unknown or an override does not apply (validation reports the same)."""
    try:
        cls = block_class(block_spec.type)
    except UnknownBlockType as exc:
        raise GraphError(Problem(block_spec.type_where, str(exc))) from None
    problems = Problems()
    applied = apply_overrides(block_spec, cls, problems)
    problems.raise_if_any()
    return applied.params


def _applied(override: Override, params: dict[str, Any], cls) -> Any:
    """The param's new value: the override's, or the current value with one entry changed."""
    fields = cls.Params.model_fields
    if override.param not in fields:
        known = ", ".join(fields) or "none"
        raise OverrideError(f"no param {override.param!r} (params of {cls.type_name}: {known})")
    if not override.path:
        return override.value
    field = fields[override.param]
    if override.param in params:
        current = params[override.param]
    elif field.is_required():
        raise OverrideError(f"param {override.param!r} has no default to change: set it whole")
    else:
        current = field.get_default(call_default_factory=True)
    try:
        typed = TypeAdapter(Annotated[field.annotation, field]).validate_python(current)
    except ValidationError as exc:
        first = exc.errors()[0]["msg"]
        raise OverrideError(
            f"param {override.param!r} is not valid in the graph ({first}): fix it there"
        ) from None
    return _set(typed, override.path, override.value, override.param)


def _set(node: Any, path: tuple[str, ...], value: Any, shown: str) -> Any:
    """A plain copy of ``node`` (a validated param value) with the entry at ``path`` set
    to ``value``; ``shown`` names ``node`` in messages."""
    if not path:
        return value
    part, rest = path[0], path[1:]
    if isinstance(node, (list, tuple)):
        index = _index(node, part, shown)
        out = _plain(node)
        out[index] = _set(node[index], rest, value, f"{shown}.{part}")
        return out
    if not isinstance(node, (dict, BaseModel)):
        raise OverrideError(f"{shown} is {node!r}: it has no entries, so no {part!r}")
    out = _plain(node)
    if part in out:
        inner = getattr(node, part) if isinstance(node, BaseModel) else node[part]
        out[part] = _set(inner, rest, value, f"{shown}.{part}")
    elif isinstance(node, BaseModel) and not rest:
        out[part] = value  # not a field of the model: its own validation reports it
    else:
        raise OverrideError(f"{shown} has no key {part!r} (keys: {', '.join(map(str, out))})")
    return out


def _index(items: list | tuple, part: str, shown: str) -> int:
    span = f"0..{len(items) - 1}" if items else "it is empty"
    index = index_of(part)
    if index is None:
        raise OverrideError(f"{shown} is a list: {part!r} is not an index ({span})")
    if index >= len(items):
        raise OverrideError(f"{shown} has {len(items)} entries: no index {part} ({span})")
    return index


def _plain(value: Any) -> Any:
    """A validated value as plain YAML data: models to dicts, tuples to lists."""
    if isinstance(value, BaseModel):
        return {k: _plain(v) for k, v in value}
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value
