"""Colour patterns a run kept (its schemes): a picture of them, and what they were learned from.

Two kinds of what blocks leave (``reports.left``) meet here:

- ``colour_patterns``: records of a ``pattern`` ({colour class: density}), a ``body``
  pattern ({side: value}), a ``goal`` (its name), the step it was ``created``, its
  ``matches`` and ``strength``; the block's ``match`` param is the share of a pattern the
  features must cover for it to match (the schemes block leaves its kept schemes so);
- ``colour_classes``: a list of classes, each a box in HSV space ({name, hue: [from, to]
  deg, saturation: [lo, hi], value: [lo, hi]}; a colour block leaves its classes so).

``scheme_truth`` sets each kept pattern beside where the robot was when it was created (the
run's pose at that step, from its trace, looked up in its ``map.json``: the element it was
inside or facing) and how much of it the world's bare floor would match (its
``floor_cover``: a scheme of the street's own colour matches almost everywhere, the first
trap on the design page, docs/design.md). ``draw_colour_patterns`` draws each pattern as
swatches beside its body pattern and goal (``plots/<block>_kept.png``). Nothing here knows
what a colour means: classes and the floor's colour are read from what the run left.
"""

from __future__ import annotations

import colorsys
from pathlib import Path
from typing import Any

from appraisal_flow import rundir
from appraisal_flow.core.environment import POSE
from appraisal_flow.reports.left import Left, left_in
from appraisal_flow.reports.maps import place

STREET = "street"  # a scheme created neither inside nor facing an element


def with_places(run: Path, records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The records, each with ``created_place``: the pose at its ``created`` step and what
    was there (``reports.maps.place``), or None (no map, no pose recorded, no such step)."""
    world = rundir.read_json(run / rundir.MAP)
    pose = rundir.Trace(run).read([t.column for t in POSE]) if world else {}
    if len(pose) < len(POSE):
        return [{**r, "created_place": None} for r in records]
    x, y, theta = (pose[t.column] for t in POSE)
    out = []
    for r in records:
        step, where = r.get("created"), None
        if isinstance(step, int) and 0 <= step < len(x):
            at = (float(x[step]), float(y[step]), float(theta[step]))
            where = {"x": round(at[0], 3), "y": round(at[1], 3), **place(world, *at)}
        out.append({**r, "created_place": where})
    return out


def place_kind(record: dict[str, Any]) -> str:
    """The kind of element the scheme was created inside or facing, else ``street``."""
    where = record.get("created_place") or {}
    return where.get("inside_kind") or where.get("ahead_kind") or STREET


def scheme_truth(run: Path) -> list[dict[str, Any]]:
    """Per kept colour pattern of the run: where it was created (``kind``) and how much of
    it the world's bare floor covers (``floor_cover`` in [0, 1], the matching measure of
    the block that kept it), with whether that is a match (``on_floor``)."""
    floor = _floor_features(run)
    out = []
    for left in left_in(run, "colour_patterns"):
        match = left.params.get("match", 1.0)
        for r in with_places(run, left.data):
            pattern = r["pattern"]
            total = sum(pattern.values())
            cover = (
                sum(min(v, floor.get(c, 0.0)) for c, v in pattern.items()) / total if total else 0
            )
            out.append(
                {"kind": place_kind(r), "floor_cover": cover, "on_floor": cover >= match, **r}
            )
    return out


def _floor_features(run: Path) -> dict[str, float]:
    """The colour features of a camera row that sees only the world's floor: its colour's
    class (as the colour block puts a pixel in the one class that contains it) at
    density 1."""
    world = rundir.read_json(run / rundir.MAP)
    classes = next((left.data for left in left_in(run, "colour_classes")), [])
    if not world or not classes:
        return {}
    rgb = [round(255 * c) / 255 for c in world["floor_color"]]
    h, s, v = colorsys.rgb_to_hsv(*rgb)
    found = next((c for c in classes if class_contains(c, h * 360, s, v)), None)
    return {found["name"]: 1.0} if found else {}


def class_contains(c: dict[str, Any], h: float, s: float, v: float) -> bool:
    """Whether a colour (hue deg, saturation and value 0..1) is in the class: lower bounds
    included, upper ones excluded but for 1 and 360, a hue range may wrap ([345, 15])."""
    low, high = c["hue"]
    spans = [(low, high)] if low < high else [(low, 360.0), (0.0, high)]
    hue_in = any(_within(h, a, b, 360.0) for a, b in spans)
    return hue_in and _within(s, *c["saturation"], 1.0) and _within(v, *c["value"], 1.0)


def _within(x: float, low: float, high: float, top: float) -> bool:
    return low <= x < high or (high == top and x == top)


def class_colours(classes: list[dict[str, Any]]) -> dict[str, tuple[float, float, float]]:
    """A colour that stands for each class in a picture: the centre of its hue, saturation
    and value ranges."""
    out = {}
    for c in classes:
        low, high = c["hue"]
        hue = ((low + high + (360.0 if high < low else 0.0)) / 2) % 360.0
        every_hue = (low, high) == (0.0, 360.0)  # grey, light, dark: no hue to show
        saturation = 0.0 if every_hue else sum(c["saturation"]) / 2
        out[c["name"]] = colorsys.hsv_to_rgb(hue / 360.0, saturation, sum(c["value"]) / 2)
    return out


def draw_colour_patterns(run: Path, left: Left, path: Path) -> None:
    """``colour_patterns`` drawn (``save_schemes_plot``), in the colours of the run's classes."""
    colours: dict[str, tuple[float, float, float]] = {}
    for classes in left_in(run, "colour_classes"):
        colours |= class_colours(classes.data)
    save_schemes_plot(with_places(run, left.data), path, colours)


def save_schemes_plot(
    records: list[dict[str, Any]], path: Path, colours: dict[str, tuple[float, float, float]]
) -> None:
    """One row per kept scheme: its colour pattern as swatches (width: density), its body
    pattern (each side) as bars, its goal, when it was made and where."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sides = list(dict.fromkeys(side for r in records for side in r["body"]))
    n = max(len(records), 1)
    fig, (left, right) = plt.subplots(
        1, 2, figsize=(10, 0.45 * n + 1.4), gridspec_kw={"width_ratios": [3, 2]}, sharey=True
    )
    for row, r in enumerate(records):
        x = 0.0
        seen = [(name, value) for name, value in r["pattern"].items() if value > 0]
        for name, value in sorted(seen, key=lambda kv: -kv[1]):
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
        for k, side in enumerate(sides):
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
