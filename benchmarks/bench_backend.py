"""Control steps per second of the bare Khepera backend (no graph), on one core.

Three loads: IR only; IR and the camera's bottom row; IR and the full 160x120 frame.
Each figure is the median of 5 repeats. Run: ``python benchmarks/bench_backend.py``.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from appraisal_flow.sim import make_environment


def steps_per_second(world: str, steps: int, camera: str | None) -> float:
    """One timed run of ``steps`` control steps with a simple wandering controller."""
    env = make_environment(world, 0.032)
    env.reset(np.random.default_rng(0))
    start = time.perf_counter()
    for _ in range(steps):
        env.sense()
        if camera == "row":
            env.camera_row()
        elif camera == "frame":
            env.camera_frame()
        if env.ir[:6].max() > 200 or env.danger:
            env.set_motors(-10, 10)
        else:
            env.set_motors(20, 17)
        env.act()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="city")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    loads = (
        ("IR only", None, args.steps),
        ("IR + camera row", "row", args.steps),
        ("IR + full frame", "frame", args.steps),
    )
    print(f"world {args.world}, median of {args.repeats} repeats")
    for label, camera, steps in loads:
        rates = [steps_per_second(args.world, steps, camera) for _ in range(args.repeats)]
        print(f"{label:18s} {statistics.median(rates):9.0f} steps/s  ({steps} steps per repeat)")


if __name__ == "__main__":
    main()
