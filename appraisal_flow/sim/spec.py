"""Load a YAML data file into a pydantic model, every problem pinned to its file:line:col."""

from __future__ import annotations

from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.core.yamlio import YamlList, YamlMap, load_yaml, location_of

Model = TypeVar("Model", bound=BaseModel)


def locate(data: Any, path: tuple[Any, ...], default: Location) -> Location:
    """The location of the deepest entry along a pydantic ``loc`` path that the YAML has."""
    where = location_of(data, default)
    for part in path:
        if isinstance(data, YamlMap) and part in data:
            where, data = data.at(part), data[part]
        elif isinstance(data, YamlList) and isinstance(part, int) and 0 <= part < len(data):
            where, data = data.at(part), data[part]
        else:
            break
    return where


def problems_of(error: ValidationError, data: Any, file: str) -> list[Problem]:
    """One ``Problem`` per pydantic error, at the YAML place the error's path leads to."""
    problems = []
    for item in error.errors(include_url=False):
        path = tuple(item["loc"])
        dotted = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")
        message = item["msg"].removeprefix("Value error, ")
        where = locate(data, path, Location(file, 1, 1))
        problems.append(Problem(where, f"{dotted}: {message}" if dotted else message))
    return problems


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
