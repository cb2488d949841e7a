"""Where IR hit onsets happen: in narrow passages (the two solid shapes nearest the robot lie
on opposite sides of it, less than WIDTH apart: a building a few centimetres from the
border) or in the open.

    python benchmarks/hit_places.py RUN_DIR [RUN_DIR ...]

Each run's map.json gives the shapes and its trace the supervisor's pose and hits.onset.
Runs are grouped by their sweep variant (member.json), else by directory name. For the
whole run and its last quarter: the share of steps spent in narrow passages, the hit onsets,
and how many of them were there.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from appraisal_flow import rundir

WIDTH = 0.10  # m: two shapes closer than this on opposite sides leave a 5.5 cm robot little room


def towards(shape: dict, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """From each point to the nearest point of a shape's edge, as (2, N) vectors (0 inside)."""
    dx, dy = x - shape["center"][0], y - shape["center"][1]
    if shape.get("radius"):
        distance = np.hypot(dx, dy)
        gap = np.maximum(distance - shape["radius"], 0.0) / np.maximum(distance, 1e-9)
        return -np.stack([dx, dy]) * gap
    yaw = np.radians(shape.get("yaw_deg") or 0.0)
    c, s = np.cos(yaw), np.sin(yaw)
    u, v = dx * c + dy * s, -dx * s + dy * c
    half_u, half_v = shape["size"][0] / 2, shape["size"][1] / 2
    du, dv = np.clip(u, -half_u, half_u) - u, np.clip(v, -half_v, half_v) - v
    return np.stack([du * c - dv * s, du * s + dv * c])


def places(run: Path) -> np.ndarray:
    """[share of steps in passages, hit onsets, of them in passages]: all, last quarter."""
    shapes = [s for s in json.loads((run / "map.json").read_text())["shapes"] if s["solid"]]
    columns = rundir.Trace(run).read(["supervisor.x", "supervisor.y", "hits.onset"])
    x, y = columns["supervisor.x"], columns["supervisor.y"]
    hits = columns["hits.onset"] > 0
    vectors = np.stack([towards(s, x, y) for s in shapes])  # (shapes, 2, N)
    distance = np.hypot(vectors[:, 0], vectors[:, 1])
    first, second = np.argsort(distance, axis=0)[:2]
    steps = np.arange(len(x))
    a, b = vectors[first, :, steps], vectors[second, :, steps]
    opposite = (a * b).sum(axis=1) < 0  # the two nearest shapes lie on opposite sides
    narrow = opposite & (distance[first, steps] + distance[second, steps] < WIDTH)
    late = steps >= len(x) * 3 // 4
    return np.array(
        [
            [narrow[part].mean(), hits[part].sum(), (hits & narrow)[part].sum()]
            for part in (slice(None), late)
        ]
    )


def variant(run: Path) -> str:
    member = run / "member.json"
    return json.loads(member.read_text())["variant"] if member.exists() else run.name


def main(runs: list[str]) -> None:
    groups: dict[str, list[np.ndarray]] = {}
    for run in map(Path, runs):
        groups.setdefault(variant(run), []).append(places(run))
    for name, rows in groups.items():
        total = np.stack(rows)
        share, hits, narrow = total[..., 0].mean(axis=0), *total[..., 1:].sum(axis=0).T
        print(
            f"{name} ({len(rows)} runs): in narrow passages {share[0]:.1%} of steps, "
            f"{narrow[0]:.0f} of {hits[0]:.0f} hit onsets; last quarter {share[1]:.1%}, "
            f"{narrow[1]:.0f} of {hits[1]:.0f}"
        )


if __name__ == "__main__":
    main(sys.argv[1:])
