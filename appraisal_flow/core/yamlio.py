"""Safe YAML loading that remembers where every key and item came from.

PyYAML keeps the last of two equal keys without a word; here a duplicate key is an
error, and every mapping and list knows the line and column of each of its entries,
so validation can point at the exact place a user has to fix.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ValidationError

from appraisal_flow.core.errors import Location, Problem, Problems, UserError

# libyaml's loader composes nodes (with their marks) ~6x faster than the pure-Python one
LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class YamlMap(dict):
    """A dict with the location of itself (``where``) and of each key (``at(key)``)."""

    where: Location

    def at(self, key: Any) -> Location:
        return self._locations.get(key, self.where)

    def value_at(self, key: Any) -> Location:
        return self._value_locations.get(key, self.at(key))


def merged(base: dict, override: YamlMap) -> YamlMap:
    """``base`` updated with ``override``, each key keeping the location it came from."""
    out = YamlMap({**base, **override})
    out.where = override.where
    out._locations, out._value_locations = {}, {}
    for source in (base, override):
        for key in source:
            if isinstance(source, YamlMap):
                out._locations[key] = source.at(key)
                out._value_locations[key] = source.value_at(key)
    return out


class YamlList(list):
    """A list with the location of itself and of each item (``at(index)``)."""

    where: Location

    def at(self, index: int) -> Location:
        return self._locations[index] if 0 <= index < len(self._locations) else self.where


def location_of(value: Any, default: Location) -> Location:
    """The location of a loaded mapping or list, else ``default``."""
    return getattr(value, "where", default)


def _mark(file: str, node: yaml.Node) -> Location:
    return Location(file, node.start_mark.line + 1, node.start_mark.column + 1)


def _build(node: yaml.Node, file: str, loader: yaml.SafeLoader, problems: Problems) -> Any:
    if isinstance(node, yaml.MappingNode):
        out = YamlMap()
        out.where = _mark(file, node)
        out._locations, out._value_locations = {}, {}
        for key_node, value_node in node.value:
            key = _build(key_node, file, loader, problems)
            if isinstance(key, (YamlMap, YamlList)):
                problems.add(_mark(file, key_node), "a key must be a plain value")
                continue
            if key in out:
                problems.add(
                    _mark(file, key_node),
                    f"duplicate key {key!r} (first at line {out.at(key).line})",
                )
                continue
            out[key] = _build(value_node, file, loader, problems)
            out._locations[key] = _mark(file, key_node)
            out._value_locations[key] = _mark(file, value_node)
        return out
    if isinstance(node, yaml.SequenceNode):
        out = YamlList(_build(item, file, loader, problems) for item in node.value)
        out.where = _mark(file, node)
        out._locations = [_mark(file, item) for item in node.value]
        return out
    return loader.construct_object(node, deep=True)


def parse_yaml(text: str, file: str) -> Any:
    """Parse one YAML document; raise ``UserError`` naming the place of any fault."""
    problems = Problems()
    loader = None
    try:
        loader = LOADER(text)
        node = loader.get_single_node()
        if node is None:
            return None
        data = _build(node, file, loader, problems)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = Location(file, mark.line + 1, mark.column + 1) if mark else Location(file)
        problems.add(where, f"YAML syntax error: {exc.problem or exc.context}")
        data = None
    except (yaml.YAMLError, ValueError, TypeError, OverflowError) as exc:
        problems.add(Location(file, 1, 1), f"YAML error: {exc}")
        data = None
    finally:
        if loader is not None:
            loader.dispose()
    problems.raise_if_any(UserError)
    return data


def load_yaml(path: Path | str) -> Any:
    """Read and parse a YAML file; a missing or unreadable file is a ``UserError``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserError(Problem(Location(str(path)), "file not found")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(Problem(Location(str(path)), f"cannot read file: {exc}")) from None
    return parse_yaml(text, str(path))


# -- YAML data files as pydantic models ---------------------------------------------------

Model = TypeVar("Model", bound=BaseModel)


def locate(data: Any, path: tuple[Any, ...], default: Location, value: bool = False) -> Location:
    """The place of the deepest entry along a pydantic ``loc`` path that the YAML has: its
    key, or with ``value`` the value written after the key."""
    where = location_of(data, default)
    for part in path:
        if isinstance(data, YamlMap) and part in data:
            where, data = (data.value_at(part) if value else data.at(part)), data[part]
        elif isinstance(data, YamlList) and isinstance(part, int) and 0 <= part < len(data):
            where, data = data.at(part), data[part]
        else:
            break
    return where


class FieldError(ValueError):
    """A model validator's verdict on some of the model's fields, each fault a path inside
    the model (``("starts", 2, "x")``) and a message, so ``load_model`` can point at the
    line of each field at fault rather than at the enclosing mapping.

    Raise it with every fault found, so one pass reports them all.
    """

    def __init__(self, faults: list[tuple[tuple[Any, ...], str]]):
        super().__init__("; ".join(message for _, message in faults))
        self.faults = faults


def problems_of(error: ValidationError, data: Any, file: str) -> list[Problem]:
    """One ``Problem`` per pydantic error (per fault of a ``FieldError``), at the YAML place
    the error's path leads to."""
    problems = []
    for item in error.errors(include_url=False):
        cause = item.get("ctx", {}).get("error")
        faults = cause.faults if isinstance(cause, FieldError) else [((), item["msg"])]
        for path, message in faults:
            path = (*item["loc"], *path)
            message = message.removeprefix("Value error, ")
            where = locate(data, path, Location(file, 1, 1))
            dotted = _dotted(path)
            problems.append(Problem(where, f"{dotted}: {message}" if dotted else message))
    return problems


def _dotted(path: tuple[Any, ...]) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")


def load_model(model: type[Model], path: Path | str) -> Model:
    """Read ``path`` and validate it as ``model``; raise ``UserError`` listing every problem."""
    file = str(path)
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise UserError(Problem(Location(file, 1, 1), "expected a mapping at the top level"))
    try:
        return model.model_validate(data)
    except ValidationError as error:
        raise UserError(problems_of(error, data, file)) from None
