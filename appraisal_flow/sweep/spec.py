"""What a sweep runs: one graph over seeds and param variants, from a file or the command line.

A sweep file (``graphs/sweeps/*.yaml``)::

    graph: ../exp1_reflex_association.yaml   # a bundled name, or a path relative to this file
    world: arena                             # optional; else the graph's own world
    robot: epuck                             # optional; else the graph's own robot
    steps: 1000000
    seeds: 0-9                               # or [0, 1, 2], or "0-4,8"
    grid:                                    # optional: the cartesian product of these lists
      matrix.threshold: [25, 50, 100]
    variants:                                # optional: named sets of overrides
      - {name: deaf, set: {hits.level: 1023}}
      - {name: wide, robot_set: {ir.rays_per_sensor: 5, ir.aperture_deg: 40}}
    out: sweeps/fig3                         # optional; relative to the working directory
    checkpoint_every: 10000                  # optional: a stopped member resumes from here

A variant's ``robot_set`` sets keys of its robot file (the sweep's ``robot``, else the
graph's), dotted as the file nests them; the robot file it makes is checked as a robot file
is, each problem at its key's line, and each member runs on its own copy of it
(``robot.yaml`` in its run directory, named by its run.json).

Members are (variants x grid points) x seeds. A member's id is readable and stable:
``matrix.threshold=50-s3`` (a short hash is added when the label had to be cleaned).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from appraisal_flow.core.defaults import MAX_SEED, MAX_STEPS, SEED_RANGE, find_robot
from appraisal_flow.core.environment import robot_with
from appraisal_flow.core.errors import COMMAND_LINE, Location, Problem, UserError
from appraisal_flow.core.files import resolve
from appraisal_flow.core.overrides import parse_key, parse_value, split_assignment
from appraisal_flow.core.ports import index_of
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.yamlio import YamlMap, load_yaml, problems_of
from appraisal_flow.reports.figure3 import Claims

HERE = COMMAND_LINE
SAFE = re.compile(r"[^A-Za-z0-9._=,+-]")
DEFAULT_CHECKPOINT_EVERY = 10_000  # steps between a member's checkpoints
MAX_MEMBERS = 10_000  # members of one sweep (variants x seeds), checked before any runs


# -- the sweep file schema ----------------------------------------------------------


class VariantModel(BaseModel):
    model_config = ConfigDict(extra="forbid")

    name: str = Field(
        min_length=1, max_length=200, description="the variant's label in tables and plots"
    )
    graph: str | None = Field(
        None, description="its own graph (bundled name or path), else the sweep's graph"
    )
    set: dict[str, Any] = Field(default_factory=dict, description="block.param -> value")
    robot_set: dict[str, Any] = Field(
        default_factory=dict, description="robot file key (ir.rays_per_sensor) -> value"
    )


class SweepFile(BaseModel):
    """The keys of a sweep file; unknown keys are errors."""

    model_config = ConfigDict(extra="forbid")

    graph: str = Field(description="a bundled graph name or a path relative to the sweep file")
    description: str = ""
    world: str | None = None
    robot: str | None = Field(None, description="a bundled robot or a robot file's path")
    steps: int = Field(ge=1, le=MAX_STEPS)
    seeds: list[int] = Field(default_factory=lambda: [0])
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    variants: list[VariantModel] = Field(default_factory=list, max_length=MAX_MEMBERS)
    out: str | None = None
    checkpoint_every: int = Field(DEFAULT_CHECKPOINT_EVERY, ge=1, le=MAX_STEPS)
    reference: str | None = Field(
        None, description="the variant the others are compared with in the report's tables"
    )
    claims: Claims | None = Field(
        None, description="how the report measures Figure 3's claims (reports/figure3.py)"
    )

    @field_validator("seeds", mode="before")
    @classmethod
    def _seeds(cls, value: Any) -> list[int]:
        return parse_seeds(value)

    @field_validator("grid")
    @classmethod
    def _grid(cls, value: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for key, values in value.items():
            if not values:
                raise ValueError(f"grid {key!r} lists no values")
        return value


# -- the resolved sweep ---------------------------------------------------------------


@dataclass
class Variant:
    """One set of overrides; ``where`` says where each override was written."""

    label: str
    overrides: dict[str, Any]
    where: dict[str, Location] = field(default_factory=dict)
    graph: Path | None = None  # the variant's own graph, else the sweep's
    robot_set: dict[str, Any] = field(default_factory=dict)  # robot file keys it sets
    robot_where: dict[str, Location] = field(default_factory=dict)


@dataclass(frozen=True)
class Member:
    id: str
    variant: str
    overrides: dict[str, Any]
    seed: int
    robot_set: dict[str, Any] = field(default_factory=dict)

    def plain(self) -> dict[str, Any]:
        """What member.json and sweep.json's members hold (robot_set only when it is set)."""
        out = {"id": self.id, "variant": self.variant, "overrides": self.overrides}
        out["seed"] = self.seed
        return {**out, **({"robot_set": self.robot_set} if self.robot_set else {})}


@dataclass
class Sweep:
    graph: Path
    steps: int
    seeds: list[int]
    variants: list[Variant]
    world: str | None = None
    out: Path | None = None
    source: str = COMMAND_LINE.file
    name: str = ""  # the sweep file's stem or the graph's: the default DIR is sweeps/<name>
    checkpoint_every: int = DEFAULT_CHECKPOINT_EVERY
    reference: str | None = None  # the variant the report compares the others with
    robot: str | None = None  # a robot file's path (else the graph's robot)
    claims: dict[str, Any] | None = None  # how the report measures Figure 3's claims

    @property
    def where(self) -> Location:
        """Where the sweep was defined: its file, or the command line."""
        return COMMAND_LINE if self.source == COMMAND_LINE.file else Location(self.source, 1, 1)

    def members(self) -> list[Member]:
        """Every (variant, seed); at most ``MAX_MEMBERS``, each id once."""
        count = len(self.variants) * len(self.seeds)
        if count > MAX_MEMBERS:
            raise UserError(Problem(self.where, _too_many(count, "variants x seeds")))
        members = [
            Member(member_id(v, s), v.label, v.overrides, s, v.robot_set)
            for v in self.variants
            for s in self.seeds
        ]
        twice = sorted(i for i, n in Counter(m.id for m in members).items() if n > 1)
        if twice:
            raise UserError(
                Problem(
                    self.where,
                    f"members repeat: {', '.join(twice[:10])} "
                    "(a grid or variant lists the same overrides twice)",
                )
            )
        return members

    def graph_of(self, variant: Variant) -> Path:
        """The graph a variant's members run."""
        return variant.graph or self.graph

    def to_dict(self) -> dict[str, Any]:
        """What ``sweep.json`` records: the definition and its members."""
        return {
            "graph": str(self.graph),
            "world": self.world,
            "robot": self.robot,
            "steps": self.steps,
            "checkpoint_every": self.checkpoint_every,
            "reference": self.reference,
            "seeds": self.seeds,
            "source": self.source,
            "variants": [
                {
                    "label": v.label,
                    "graph": str(self.graph_of(v)),
                    "overrides": v.overrides,
                    **({"robot_set": v.robot_set} if v.robot_set else {}),
                }
                for v in self.variants
            ],
            "members": [m.plain() for m in self.members()],
            **({"claims": self.claims} if self.claims is not None else {}),
        }


def member_id(variant: Variant, seed: int) -> str:
    """``label-sSEED``, the label cleaned for a folder name (plus a hash if it was changed)."""
    label = SAFE.sub("_", variant.label)
    if label != variant.label or len(label) > 80:
        what = [variant.overrides, variant.robot_set] if variant.robot_set else variant.overrides
        digest = hashlib.sha1(json.dumps(what, sort_keys=True, default=str).encode())
        label = f"{label[:60]}-{digest.hexdigest()[:8]}"
    return f"{label}-s{seed}"


def robot_text(graph_file: Path, variant: Variant, robot: str | None = None) -> str:
    """The text of the robot file a variant with ``robot_set`` runs on: ``robot`` (else the
    graph's robot) with its keys set, checked; each problem at its key in the sweep file."""
    base = find_robot(robot, None if robot is not None else load_graph(graph_file))
    return robot_with(base, variant.robot_set, variant.robot_where)


# -- parsing values ---------------------------------------------------------------------


def parse_seeds(value: Any) -> list[int]:
    """``3``, ``[0, 1, 2]``, ``"0-9"`` or ``"0-4,8"`` to a list of distinct seeds in
    0..2**63-1, at most ``MAX_MEMBERS`` of them (counted before any range is expanded)."""
    if isinstance(value, str):
        ranges = []
        for part in value.split(","):
            low, sep, high = part.strip().partition("-")
            if index_of(low) is None or (sep and index_of(high) is None) or len(part) > 50:
                raise ValueError(f"seeds {value!r}: expected a range like 0-9 or a list 0,3,7")
            ranges.append((int(low), int(high if sep else low)))
        for low, high in ranges:
            if high > MAX_SEED:
                raise ValueError(f"seed {high} is out of range ({SEED_RANGE})")
            if high < low:
                raise ValueError(f"seeds {low}-{high}: a range runs from low to high")
        count = sum(high - low + 1 for low, high in ranges)
        if count > MAX_MEMBERS:
            raise ValueError(_too_many(count, "seeds"))
        seeds = [seed for low, high in ranges for seed in range(low, high + 1)]
    elif isinstance(value, int) and not isinstance(value, bool):
        seeds = [value]
    elif isinstance(value, list):
        if len(value) > MAX_MEMBERS:
            raise ValueError(_too_many(len(value), "seeds"))
        seeds = list(value)
    else:
        raise ValueError("seeds must be a list of whole numbers or a range like 0-9")
    if not seeds:
        raise ValueError("seeds names no seed")
    for seed in seeds:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
            raise ValueError(f"seed {seed!r} must be a whole number in {SEED_RANGE}")
    if len(set(seeds)) != len(seeds):
        raise ValueError("seeds repeat a seed")
    return seeds


def _too_many(count: int, what: str) -> str:
    return f"{count:,} members ({what}): a sweep has at most {MAX_MEMBERS:,}"


def parse_set_values(items: list[str]) -> dict[str, list[Any]]:
    """``--set block.param=v1,v2`` to grid axes; a YAML list ``[1,2]`` stays one value.
    Keys as ``run --set`` reads them (``appraisal_flow.core.overrides``)."""
    grid: dict[str, list[Any]] = {}
    for item in items:
        key, text = split_assignment(item)
        if key in grid:
            raise UserError(
                Problem(
                    HERE, f"--set {key} is given twice: list its values once, separated by commas"
                )
            )
        values = []
        for piece in split_values(text):
            if not piece.strip():
                raise UserError(Problem(HERE, f"--set {item!r}: an empty value"))
            values.append(parse_value(piece, item))
        grid[key] = values
    return grid


def split_values(text: str) -> list[str]:
    """Split at commas outside brackets, braces and quotes."""
    pieces, depth, quote, start = [], 0, "", 0
    for i, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
        elif char == "," and depth == 0:
            pieces.append(text[start:i])
            start = i + 1
    return [*pieces, text[start:]]


# -- loading ----------------------------------------------------------------------------


def is_sweep_file(path: Path) -> bool:
    """A YAML file whose top level has ``graph:`` and ``seeds:``, ``grid:`` or ``variants:``."""
    data = load_yaml(path, what="graph or sweep file")
    return (
        isinstance(data, dict)
        and "graph" in data
        and bool({"seeds", "grid", "variants"} & set(data))
    )


def resolve_target(name: str) -> Path:
    """A file path, or the name of a bundled graph or sweep (``demo``, ``sweeps/fig3``)."""
    return resolve(name, ("graph", "sweep"))


def load_sweep(path: Path, cli_grid: dict[str, list[Any]] | None = None) -> Sweep:
    """Read and check a sweep file; ``cli_grid`` (from ``--set``) adds or replaces grid axes."""
    file = str(path)
    data = load_yaml(path, what="sweep file")
    if not isinstance(data, YamlMap):
        raise UserError(
            Problem(
                Location(file, 1, 1), "a sweep file must be a mapping with graph, steps and seeds"
            )
        )
    try:
        model = SweepFile.model_validate(dict(data))
    except ValidationError as exc:
        raise UserError(problems_of(exc, data, Location(file, 1, 1), SweepFile)) from None
    graph = resolve(model.graph, "graph", data.at("graph"), beside=path)
    named = [
        Variant(
            v.name,
            dict(v.set),
            _locations(data["variants"][i].get("set")),
            None
            if v.graph is None
            else resolve(v.graph, "graph", data["variants"][i].at("graph"), beside=path),
            dict(v.robot_set),
            _locations(data["variants"][i].get("robot_set")),
        )
        for i, v in enumerate(model.variants)
    ]
    grid = {**model.grid, **(cli_grid or {})}
    where = _locations(data.get("grid"))
    _check_keys(named, grid, where, data)
    out = Path(model.out) if model.out else None
    variants = combine(named, grid, where, Location(file, 1, 1))
    if model.world is not None:  # a world the file names is looked up at its line
        resolve(model.world, "world", data.at("world"))
    robot = None
    if model.robot is not None:
        robot = str(resolve(model.robot, "robot", data.at("robot"), beside=path).resolve())
    labels = [v.label for v in variants]
    if model.reference is not None and model.reference not in labels:
        raise UserError(
            Problem(
                data.at("reference"),
                f"reference {model.reference!r} is not a variant (variants: {', '.join(labels)})",
            )
        )
    return Sweep(
        graph,
        model.steps,
        model.seeds,
        variants,
        model.world,
        out,
        file,
        path.stem,
        model.checkpoint_every,
        model.reference,
        robot,
        None if model.claims is None else model.claims.model_dump(),
    )


def combine(
    named: list[Variant],
    grid: dict[str, list[Any]],
    where: dict[str, Location] | None = None,
    source: Location = COMMAND_LINE,
) -> list[Variant]:
    """Each named variant (or none) with each point of the grid's cartesian product; at most
    ``MAX_MEMBERS`` of them (counted before any is made), else a ``UserError`` at ``source``."""
    where = where or {}
    count = max(len(named), 1) * math.prod(len(values) for values in grid.values())
    if count > MAX_MEMBERS:
        raise UserError(Problem(source, _too_many(count, "variants x grid points")))
    variants = []
    for base in named or [Variant("", {})]:
        for point in itertools.product(*grid.values()):
            values = dict(zip(grid, point))
            parts = [base.label] if base.label else []
            parts += [f"{k}={_text(v)}" for k, v in values.items()]
            variants.append(
                Variant(
                    ",".join(parts) or "base",
                    {**base.overrides, **values},
                    {**base.where, **{k: where.get(k, HERE) for k in values}},
                    base.graph,
                    base.robot_set,
                    base.robot_where,
                )
            )
    return variants


def _check_keys(named, grid, where, data) -> None:
    problems = []
    names = [v.label for v in named]
    for i, v in enumerate(named):
        if v.label in names[:i]:
            problems.append(
                Problem(data["variants"].at(i), f"variant name {v.label!r} is used twice")
            )
        problems += _bad_keys(v.overrides, v.where, "set")
    problems += _bad_keys(grid, where, "grid")
    if problems:
        raise UserError(problems)


def _bad_keys(keys, where: dict[str, Location], section: str) -> list[Problem]:
    """A problem for each key that does not read ``block.param[.key...]``."""
    problems = []
    for key in keys:
        try:
            parse_key(key)
        except ValueError as exc:
            problems.append(Problem(where.get(key, HERE), f"{section} {exc}"))
    return problems


def _locations(mapping: Any) -> dict[str, Location]:
    return {k: mapping.at(k) for k in mapping} if isinstance(mapping, YamlMap) else {}


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json.dumps(value, default=str)
