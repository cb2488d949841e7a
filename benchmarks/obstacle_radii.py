"""How many obstacles lie near the robot at several radii: the paper's task ("to move towards
areas in which the number of obstacles is minimum") measured beyond the one radius a run
records (``obstacles_near``, the graph's ``metrics.obstacle_radius``).

    python benchmarks/obstacle_radii.py RUN_DIR [RUN_DIR ...] [--radii 0.05,0.1,0.15,0.25]

For the last quarter of each run (its trace's pose; its world from run.json), the mean number
of obstacles (solids and forbidden zones) within each radius of the robot's centre, by the
supervisor's own counter; runs are grouped by their sweep variant, and beside them the same
count over the free floor (a uniformly placed robot).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pandas as pd

from appraisal_flow.sim import load_world
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.supervisor import Nearby


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--radii", default="0.05,0.1,0.15,0.25")
    args = parser.parse_args()
    radii = [float(r) for r in args.radii.split(",")]
    groups: dict[tuple[str, str], list[Path]] = {}
    for run in args.runs:
        info = json.loads((run / "run.json").read_text())
        member = run / "member.json"
        variant = json.loads(member.read_text())["variant"] if member.is_file() else run.name
        groups.setdefault((info["world"], variant), []).append(run)
    clearance = load_robot().radius
    for (world_name, variant), runs in groups.items():
        world = load_world(world_name)
        counters = {r: Nearby(world.border_walls() + world.solids, world.forbidden_zones,
                              world.size, r) for r in radii}  # fmt: skip
        means = {r: [] for r in radii}
        for run in runs:
            trace = pd.read_parquet(run / "trace.parquet", columns=["supervisor.x", "supervisor.y"])
            late = trace.iloc[len(trace) * 3 // 4 :]
            for r, counter in counters.items():
                counts = [counter.count(x, y) for x, y in late.itertuples(index=False)]
                means[r].append(float(np.mean(counts)))
        cells = ", ".join(
            f"{r:g} m: {np.mean(means[r]):.2f} (uniform {counters[r].uniform(clearance):.2f})"
            for r in radii
        )
        print(f"{world_name} {variant} ({len(runs)} runs): {cells}")


if __name__ == "__main__":
    main()
