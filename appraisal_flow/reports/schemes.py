"""What a run's kept schemes are: a picture of them, and what they were learned from.

A scheme block (``schemes``) leaves its kept schemes in ``<block>.json``, each with the
place the supervisor saw when it was created (``created_place``: the element the robot was
inside or facing). ``scheme_truth`` sets that ground truth beside how much of the scheme the
world's bare floor would match (its ``floor_cover``: a scheme of the street's own colour
matches almost everywhere, the first trap of DESIGN.md). ``save_schemes_plot`` draws each
scheme's colour pattern as swatches beside its body pattern and goal (``plots/schemes.png``).
Nothing here knows what a colour means: classes are read from the run's graph, the floor's
colour from its world.
"""

from __future__ import annotations

import colorsys
import json
from pathlib import Path
from typing import Any

import numpy as np

from appraisal_flow.blocks.appraisal import SIDES
from appraisal_flow.blocks.colour import ColourClass, ColourFeatures
from appraisal_flow.blocks.schemes import Schemes

STREET = "street"  # a scheme created neither inside nor facing an element


def scheme_records(run: Path) -> list[dict[str, Any]]:
    """The kept schemes of every scheme block of the run (``<block>.json``), in order."""
    out = []
    for path in sorted(run.glob("*.json")):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue
        records = data.get("records") if isinstance(data, dict) else None
        if isinstance(records, list) and all(is_scheme(r) for r in records):
            out += records
    return out


def is_scheme(record: Any) -> bool:
    """Whether an exported record is a scheme: a pattern, a body pattern and a goal."""
    return isinstance(record, dict) and {"pattern", "body", "goal"} <= set(record)


def place_kind(record: dict[str, Any]) -> str:
    """The kind of element the scheme was created inside or facing, else ``street``."""
    place = record.get("created_place") or {}
    return place.get("inside_kind") or place.get("ahead_kind") or STREET


def scheme_truth(run: Path) -> list[dict[str, Any]]:
    """Per kept scheme: where it was created (``kind``) and how much of its pattern the
    world's bare floor covers (``floor_cover`` in [0, 1], the scheme block's own matching
    measure), with whether that is a match (``on_floor``)."""
    records = scheme_records(run)
    if not records:
        return []
    floor, match = _floor_features(run)
    out = []
    for r in records:
        pattern = r["pattern"]
        total = sum(pattern.values())
        cover = sum(min(v, floor.get(c, 0.0)) for c, v in pattern.items()) / total if total else 0
        out.append({"kind": place_kind(r), "floor_cover": cover, "on_floor": cover >= match, **r})
    return out


def _floor_features(run: Path) -> tuple[dict[str, float], float]:
    """The colour features of a camera row that sees only the world's floor, through the
    run's own colour block, and the scheme block's ``match`` share."""
    from appraisal_flow.core.spec import load_graph
    from appraisal_flow.core.validate import validate
    from appraisal_flow.sim.world import load_world

    info = json.loads((run / "run.json").read_text(encoding="utf-8"))
    graph = validate(load_graph(run / "graph.yaml"))
    world = load_world(info.get("world") or graph.spec.world)
    rgb = np.array([round(255 * c) for c in world.floor_color], dtype=np.int64)
    floor: dict[str, float] = {}
    match = 1.0
    for info_ in graph.blocks.values():
        if info_.cls is ColourFeatures:
            block = info_.build()
            block.reset(np.random.default_rng(0))
            width = block.inputs["rgb"].shape[0]
            density, _ = block.step(np.tile(rgb, (width, 1)))
            floor = {c: float(d) for c, d in zip(block.params.names, density)}
        if info_.cls is Schemes:
            match = info_.build().params.match
    return floor, match


def class_colours(classes: list[ColourClass]) -> dict[str, tuple[float, float, float]]:
    """A colour that stands for each class in a picture: the centre of its hue, saturation
    and value ranges."""
    out = {}
    for c in classes:
        low, high = c.hue
        hue = ((low + high + (360.0 if high < low else 0.0)) / 2) % 360.0
        every_hue = (low, high) == (0.0, 360.0)  # grey, light, dark: no hue to show
        saturation = 0.0 if every_hue else sum(c.saturation) / 2
        out[c.name] = colorsys.hsv_to_rgb(hue / 360.0, saturation, sum(c.value) / 2)
    return out


def graph_colours(blocks: list[Any]) -> dict[str, tuple[float, float, float]]:
    """``class_colours`` of the colour blocks among ``blocks`` (a runner's)."""
    out: dict[str, tuple[float, float, float]] = {}
    for block in blocks:
        if isinstance(block, ColourFeatures):
            out |= class_colours(block.params.classes)
    return out


def save_schemes_plot(
    records: list[dict[str, Any]], path: Path, colours: dict[str, tuple[float, float, float]]
) -> None:
    """One row per kept scheme: its colour pattern as swatches (width: density), its body
    pattern (front, left, right, behind) as bars, its goal, when it was made and where."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = max(len(records), 1)
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(10, 0.45 * n + 1.4), gridspec_kw={"width_ratios": [3, 2]}, sharey=True
    )
    for row, r in enumerate(records):
        x = 0.0
        for name, value in sorted(r["pattern"].items(), key=lambda kv: -kv[1]):
            left.barh(
                row,
                value,
                left=x,
                color=colours.get(name, (0.5, 0.5, 0.5)),
                edgecolor="black",
                lw=0.5,
            )
            if value > 0.06:
                left.text(x + value / 2, row, name, ha="center", va="center", fontsize=7)
            x += value
        for k, side in enumerate(SIDES):
            right.barh(row + (k - 1.5) * 0.18, r["body"].get(side, 0.0), height=0.16,
                       color=f"C{k}", label=side if row == 0 else None)  # fmt: skip
        where = place_kind(r)
        right.text(1.05, row, f"{r['goal']}  (step {r['created']:,}, {where})", va="center",
                   fontsize=8)  # fmt: skip
    left.set_yticks(range(len(records)), [f"#{i}" for i in range(len(records))])
    left.invert_yaxis()
    left.set_xlabel("colour pattern (density of each class)")
    right.set_xlim(0, 2.2)
    right.set_xticks([0, 0.5, 1])
    right.set_xlabel("body pattern")
    if records:
        right.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=7, ncols=4)
    else:
        left.text(0.5, 0, "no scheme kept", ha="center")
    fig.suptitle(f"Kept schemes ({len(records)}): what they see, the body they write, the goal")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
