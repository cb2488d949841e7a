"""Top-down maps of a world, and of a run's trajectory over it (matplotlib, Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from appraisal_flow.sim.world import Element, World  # noqa: E402


def _patch(element: Element) -> Circle | Rectangle:
    edge = "black" if element.solid else "none"
    if element.kind == "cylinder":
        return Circle(
            element.center, element.radius, facecolor=element.color, edgecolor=edge, linewidth=0.5
        )
    sx, sy = element.size
    corner = (element.center[0] - sx / 2, element.center[1] - sy / 2)
    hatch = "...." if element.kind == "plate" else None
    return Rectangle(
        corner,
        sx,
        sy,
        angle=element.yaw_deg,
        rotation_point="center",
        facecolor=element.color,
        edgecolor=edge,
        linewidth=0.5,
        hatch=hatch,
    )


def draw_world(world: World, ax: Axes) -> None:
    """Draw the floor, border and every element in its own colour; floor zones first."""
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
