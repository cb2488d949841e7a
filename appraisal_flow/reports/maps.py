"""A world's map from above, and what lies at or ahead of a pose, from its plain data.

A backend gives its world as plain data (``Environment.world_map()``), which a run keeps as
``map.json``: the floor (``name``, ``size`` [x, y] m centred on the origin,
``floor_color`` [r, g, b] in 0..1, ``border`` {thickness, color} or null) and ``shapes``,
each a dict with ``kind``, ``name``, ``color``, ``center`` [x, y] m, ``size`` [x, y] m or
``radius`` m (a cylinder), ``yaw_deg``, ``height`` m (its top), ``solid`` (it stops the
robot; else it colours the floor), ``forbidden`` (a zone the supervisor watches) and
``border`` (one of the walls around the floor, drawn as the floor's outline). Shapes come in
the world's order; floor shapes later in the list lie on top. ``robot_radius`` (m, optional)
is how far the robot's body reaches from its pose.

So the reports draw maps and answer "where was the robot" without building a simulator:
``draw_map`` on a matplotlib axes, ``place`` for a pose (the zone it is in and the nearest
thing straight ahead, by a ray in numpy).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402

from appraisal_flow.core.environment import Truth  # noqa: E402

KIND_NAMES = {"green": "green space"}  # legend names, where not the kind itself
AHEAD = 0.15  # m: how far ahead ``place`` looks (the camera's bottom row sees ~8 cm ahead)
RAY_HEIGHT = 0.005  # m above the floor: plates (9 mm) stop the ray, floor paint does not
FLOOR_STEP = 0.005  # m between the points ahead tested for a floor zone

Shape = dict[str, Any]


# -- drawing -------------------------------------------------------------------------------


def _style(shape: Shape) -> dict:
    return {
        "facecolor": tuple(shape["color"]),
        "edgecolor": "black" if shape["solid"] else "none",
        "linewidth": 0.5,
        "hatch": "...." if shape["kind"] == "plate" else None,
    }


def _patch(shape: Shape) -> Circle | Rectangle:
    if shape["kind"] == "cylinder":
        return Circle(tuple(shape["center"]), shape["radius"], **_style(shape))
    sx, sy = shape["size"]
    corner = (shape["center"][0] - sx / 2, shape["center"][1] - sy / 2)
    return Rectangle(
        corner, sx, sy, angle=shape["yaw_deg"], rotation_point="center", **_style(shape)
    )


def _drawn(world: dict[str, Any]) -> list[Shape]:
    """The shapes drawn as patches: floor zones first, then solids, in the world's order."""
    inner = [s for s in world["shapes"] if not s.get("border")]
    return [s for s in inner if not s["solid"]] + [s for s in inner if s["solid"]]


def legend_entries(world: dict[str, Any]) -> list[tuple[str, Shape]]:
    """One (label, shape) per colour drawn, walls around the floor included: a kind drawn
    in one colour is named by its kind (``river``), a kind drawn in several by each
    colour's first shape (``red tower``, ``yellow hall``), walls as ``outer wall`` (around the
    floor) and ``inner wall`` when they differ."""
    drawn = [s for s in world["shapes"] if s.get("border")][:1] + _drawn(world)
    first: dict[tuple, Shape] = {}
    for shape in drawn:
        first.setdefault((shape["kind"], tuple(shape["color"])), shape)
    colours: dict[str, int] = {}
    for kind, _ in first:
        colours[kind] = colours.get(kind, 0) + 1
    entries = []
    for (kind, _), shape in first.items():
        if colours[kind] == 1:
            label = KIND_NAMES.get(kind, kind)
        elif kind == "wall":
            label = "outer wall" if shape.get("border") else "inner wall"
        else:
            label = shape["name"] or KIND_NAMES.get(kind, kind)
        entries.append((label, shape))
    return entries


def _legend(world: dict[str, Any], ax: Axes) -> None:
    """The legend of ``legend_entries`` beside the map; kept when a later legend is added."""
    handles = [Patch(label=label, **_style(s)) for label, s in legend_entries(world)]
    if handles:
        legend = ax.legend(
            handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1), fontsize=8, frameon=False
        )
        ax.add_artist(legend)


def draw_map(world: dict[str, Any], ax: Axes) -> None:
    """Draw the floor, border and every shape in its own colour, floor zones first, with a
    legend of the kinds."""
    sx, sy = world["size"]
    ax.add_patch(Rectangle((-sx / 2, -sy / 2), sx, sy, facecolor=tuple(world["floor_color"])))
    border = world.get("border")
    if border:
        t = border["thickness"]
        ax.add_patch(
            Rectangle(
                (-sx / 2 - t, -sy / 2 - t),
                sx + 2 * t,
                sy + 2 * t,
                fill=False,
                edgecolor=tuple(border["color"]),
                linewidth=2,
            )
        )
    for shape in _drawn(world):
        ax.add_patch(_patch(shape))
    margin = border["thickness"] if border else 0.0
    ax.set_xlim(-sx / 2 - margin, sx / 2 + margin)
    ax.set_ylim(-sy / 2 - margin, sy / 2 + margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(world["name"])
    _legend(world, ax)


def save_map(world: dict[str, Any], path: Path | str) -> None:
    """The world's map as an image file."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_map(world, ax)
    extra = [*ax.artists, *([ax.get_legend()] if ax.get_legend() else [])]
    fig.savefig(path, dpi=120, bbox_inches="tight", bbox_extra_artists=extra)  # the key too
    plt.close(fig)


def save_trajectory(
    world: dict[str, Any], ground_truth: dict[str, np.ndarray], path: Path | str
) -> None:
    """The robot's path over the map (``x``, ``y``): contacts (``contact_onset``) as red
    crosses, zone entries (``zone_entry``) in orange."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_map(world, ax)
    x, y = ground_truth[Truth.X.key], ground_truth[Truth.Y.key]
    ax.plot(x, y, color="black", linewidth=0.8, label="path")
    if len(x):
        ax.plot(x[0], y[0], "o", color="black", markersize=5, label="start")
    onset = ground_truth[Truth.CONTACT_ONSET.key].astype(bool)
    ax.plot(x[onset], y[onset], "x", color="red", markersize=7, label="contact")
    entry = ground_truth[Truth.ZONE_ENTRY.key].astype(bool)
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
    extra = [*ax.artists, *([ax.get_legend()] if ax.get_legend() else [])]
    fig.savefig(path, dpi=120, bbox_inches="tight", bbox_extra_artists=extra)  # the key too
    plt.close(fig)


# -- places --------------------------------------------------------------------------------


def _local(shape: Shape, x: float, y: float) -> tuple[float, float]:
    """A point in the shape's own frame (centre at the origin, axes along its sides)."""
    yaw = math.radians(shape["yaw_deg"])
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = x - shape["center"][0], y - shape["center"][1]
    return c * dx + s * dy, -s * dx + c * dy


def contains(shape: Shape, x: float, y: float) -> bool:
    """Whether the point lies inside the shape's footprint."""
    u, v = _local(shape, x, y)
    if shape["kind"] == "cylinder":
        return u * u + v * v <= shape["radius"] ** 2
    return abs(u) <= shape["size"][0] / 2 and abs(v) <= shape["size"][1] / 2


def _ray_distance(shape: Shape, x: float, y: float, c: float, s: float) -> float:
    """How far along the ray from (x, y) in direction (c, s) it meets the shape's
    footprint (0 from inside it), or inf."""
    u, v = _local(shape, x, y)
    yaw = math.radians(shape["yaw_deg"])
    du, dv = math.cos(yaw) * c + math.sin(yaw) * s, -math.sin(yaw) * c + math.cos(yaw) * s
    if shape["kind"] == "cylinder":
        b, q = u * du + v * dv, u * u + v * v - shape["radius"] ** 2
        disc = b * b - q
        if disc < 0:
            return math.inf
        near, far = -b - math.sqrt(disc), -b + math.sqrt(disc)
    else:
        near, far = -math.inf, math.inf
        for start, step, half in ((u, du, shape["size"][0] / 2), (v, dv, shape["size"][1] / 2)):
            if abs(step) < 1e-12:
                if abs(start) > half:
                    return math.inf
                continue
            t1, t2 = (-half - start) / step, (half - start) / step
            near, far = max(near, min(t1, t2)), min(far, max(t1, t2))
    return max(near, 0.0) if near <= far and far >= 0 else math.inf


def _name(shape: Shape | None) -> str | None:
    return None if shape is None else shape["name"] or shape["kind"]


def place(world: dict[str, Any], x: float, y: float, theta: float) -> dict[str, Any]:
    """What was at the pose (x m, y m, heading theta rad): the floor zone it is in
    (``inside``, ``inside_kind``) and the nearest solid or other floor zone straight ahead
    within ``AHEAD`` (``ahead``, ``ahead_kind``, ``ahead_m``), None where there is none.
    The ray runs ``RAY_HEIGHT`` above the floor, so plates count."""
    zones = [s for s in world["shapes"] if not s["solid"]]
    solids = [s for s in world["shapes"] if s["solid"] and s["height"] > RAY_HEIGHT]

    def zone_at(px: float, py: float) -> Shape | None:
        return next((z for z in reversed(zones) if contains(z, px, py)), None)

    inside = zone_at(x, y)
    c, s = math.cos(theta), math.sin(theta)
    ahead, ahead_m = None, None
    hits = [(_ray_distance(solid, x, y, c, s), k) for k, solid in enumerate(solids)]
    distance, k = min(hits, default=(math.inf, -1))
    if distance <= AHEAD:
        ahead, ahead_m = solids[k], distance
    for step in range(1, int(AHEAD / FLOOR_STEP) + 1):  # the floor ahead
        d = FLOOR_STEP * step
        if ahead_m is not None and d >= ahead_m:
            break
        zone = zone_at(x + c * d, y + s * d)
        if zone is not None and zone is not inside:
            ahead, ahead_m = zone, d
            break
    return {
        "inside": _name(inside),
        "inside_kind": inside["kind"] if inside else None,
        "ahead": _name(ahead),
        "ahead_kind": ahead["kind"] if ahead else None,
        "ahead_m": None if ahead_m is None else round(ahead_m, 3),
    }
