"""Top-down maps of a world, and of a run's trajectory over it (matplotlib, Agg backend).

The simulator draws its own worlds, so the reports never need to know what a world is:
they ask the environment (``draw_map``, ``save_trajectory``).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402

from appraisal_flow.sim.world import Element, World  # noqa: E402

KIND_NAMES = {"green": "green space"}  # legend names, where not the kind itself


def _style(element: Element) -> dict:
    return {
        "facecolor": element.color,
        "edgecolor": "black" if element.solid else "none",
        "linewidth": 0.5,
        "hatch": "...." if element.kind == "plate" else None,
    }


def _patch(element: Element) -> Circle | Rectangle:
    if element.kind == "cylinder":
        return Circle(element.center, element.radius, **_style(element))
    sx, sy = element.size
    corner = (element.center[0] - sx / 2, element.center[1] - sy / 2)
    return Rectangle(
        corner, sx, sy, angle=element.yaw_deg, rotation_point="center", **_style(element)
    )


def _legend(world: World, ax: Axes) -> None:
    """One entry per element kind on the map (the border counts as a wall), in the colour
    of its first element, beside the map; kept when a later legend is added."""
    first: dict[str, Element] = {}
    for element in world.border_walls() + world.floor_zones + world.solids:
        first.setdefault(element.kind, element)
    handles = [Patch(label=KIND_NAMES.get(kind, kind), **_style(e)) for kind, e in first.items()]
    if handles:
        legend = ax.legend(
            handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8, frameon=False
        )
        ax.add_artist(legend)


def draw_world(world: World, ax: Axes) -> None:
    """Draw the floor, border and every element in its own colour, floor zones first, with
    a legend of the element kinds."""
    sx, sy = world.size
    ax.add_patch(Rectangle((-sx / 2, -sy / 2), sx, sy, facecolor=world.floor_color))
    if world.border:
        t = world.border.thickness
        ax.add_patch(
            Rectangle(
                (-sx / 2 - t, -sy / 2 - t),
                sx + 2 * t,
                sy + 2 * t,
                fill=False,
                edgecolor=world.border.color,
                linewidth=2,
            )
        )
    for element in world.floor_zones + world.solids:
        ax.add_patch(_patch(element))
    margin = world.border.thickness if world.border else 0.0
    ax.set_xlim(-sx / 2 - margin, sx / 2 + margin)
    ax.set_ylim(-sy / 2 - margin, sy / 2 + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(world.name)
    _legend(world, ax)


def save_world_map(world: World, path: Path | str) -> None:
    """The world's map as an image file."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_world(world, ax)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def save_trajectory(world: World, ground_truth: dict[str, np.ndarray], path: Path | str) -> None:
    """The robot's path over the map: contacts as red crosses, zone entries in orange."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_world(world, ax)
    x, y = ground_truth["x"], ground_truth["y"]
    ax.plot(x, y, color="black", linewidth=0.8, label="path")
    if len(x):
        ax.plot(x[0], y[0], "o", color="black", markersize=5, label="start")
    onset = ground_truth["contact_onset"].astype(bool)
    ax.plot(x[onset], y[onset], "x", color="red", markersize=7, label="contact")
    entry = ground_truth["zone_entry"].astype(bool)
    ax.plot(
        x[entry],
        y[entry],
        "o",
        color="orange",
        markeredgecolor="black",
        markersize=7,
        label="zone entry",
    )
    ax.legend(loc="upper right", fontsize=8)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
