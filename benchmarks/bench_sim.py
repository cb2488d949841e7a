"""Simulator speed on one core: the bare backend, then bundled graphs on it.

Backend: control steps/s with IR only, with IR and the camera's bottom row, with IR and
the full 160x120 frame. Graphs (braitenberg, exp1): steps/s and the framework's share of
a step (time in the graph / total), then where a step's time goes: PyBullet's calls, the
backend's Python glue around them, the supervisor's recording and the graph's plan. Last,
the peak RSS of a 100k-step ``exp1`` run in its own process. Each figure is the median of
the repeats, all measured in this one run.

    python benchmarks/bench_sim.py [--world city] [--steps 2000] [--repeats 5]
"""

from __future__ import annotations

import argparse
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from appraisal_flow.cli import graph_path
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.sim import make_environment
from appraisal_flow.sim.khepera import KheperaEnvironment
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.world import load_world


def beams_robot(rays: int, aperture_deg: float):
    """The bundled Khepera with wider IR beams (the robot file's rays_per_sensor)."""
    robot = load_robot()
    ir = robot.ir.model_copy(update={"rays_per_sensor": rays, "aperture_deg": aperture_deg})
    return robot.model_copy(update={"ir": ir})


def steps_per_second(world: str, steps: int, camera: str | None, robot=None) -> float:
    """One timed run of ``steps`` control steps with a simple wandering controller."""
    env = KheperaEnvironment(load_world(world), robot or load_robot(), dt=0.032)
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


def graph_figures(name: str, steps: int) -> tuple[float, float]:
    """Steps/s of a bundled graph on its own world, and the graph's share of the step."""
    spec = load_graph(graph_path(name))
    env = make_environment(spec.world, spec.dt)
    runner = Runner(validate(spec), env, record=[], timed=True)
    runner.reset(0)
    start = time.perf_counter()
    runner.run(steps, chunk=steps)
    elapsed = time.perf_counter() - start
    env_time, graph_time = runner.timing
    env.close()
    return steps / elapsed, graph_time / (env_time + graph_time)


PYBULLET_CALLS = ("_ray_batch", "_step", "_motors", "_joint_states", "_contacts")


def _timed(function, total: list[float]):
    """``function``, adding the seconds each call takes to ``total[0]``."""
    clock = time.perf_counter

    def timed(*args, **kwargs):
        start = clock()
        result = function(*args, **kwargs)
        total[0] += clock() - start
        return result

    return timed


def step_split(name: str, steps: int) -> dict[str, float]:
    """Shares of a step of a bundled graph: PyBullet, glue, recording, plan, the rest.

    The environment's bound PyBullet functions, the supervisor's ``update`` and the
    backend's ``set_motors`` (called by the motors block) are wrapped with timers here,
    in the benchmark only. Glue is the environment's time (``sense`` + ``act``) less
    PyBullet and recording, plus ``set_motors``; the plan is the graph's time less
    ``set_motors``; the rest is the loop and the timers themselves.
    """
    spec = load_graph(graph_path(name))
    env = make_environment(spec.world, spec.dt)
    pybullet, recording, motors = [0.0], [0.0], [0.0]
    for attr in PYBULLET_CALLS:
        setattr(env, attr, _timed(getattr(env, attr), pybullet))
    env.supervisor.update = _timed(env.supervisor.update, recording)
    env.set_motors = _timed(env.set_motors, motors)
    runner = Runner(validate(spec), env, record=[], timed=True)
    runner.reset(0)
    pybullet[0] = recording[0] = motors[0] = 0.0
    start = time.perf_counter()
    runner.run(steps, chunk=steps)
    total = time.perf_counter() - start
    env_time, graph_time = runner.timing
    env.close()
    parts = {
        "pybullet": pybullet[0],
        "glue": env_time - pybullet[0] - recording[0] + motors[0],
        "recording": recording[0],
        "plan": graph_time - motors[0],
    }
    parts["rest"] = total - sum(parts.values())
    return {part: seconds / total for part, seconds in parts.items()} | {
        "us_per_step": total / steps * 1e6
    }


def peak_rss_mb(name: str, steps: int) -> float:
    """Peak resident memory of ``appraisal-flow run NAME --steps N`` in a fresh process."""
    with tempfile.TemporaryDirectory() as out:
        subprocess.run(
            [
                sys.executable,
                "-m",
                "appraisal_flow",
                "run",
                name,
                "--steps",
                str(steps),
                "--out",
                out,
                "--quiet",
            ],
            check=True,
            capture_output=True,
        )
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", default="city")
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    loads = (
        ("IR only", None, args.steps, None),
        ("IR, 3-ray beams", None, args.steps, beams_robot(3, 30.0)),
        ("IR + camera row", "row", args.steps, None),
        ("IR + full frame", "frame", args.steps, None),
    )
    print(f"world {args.world}, median of {args.repeats} repeats")
    for label, camera, steps, robot in loads:
        rates = [steps_per_second(args.world, steps, camera, robot) for _ in range(args.repeats)]
        print(f"{label:18s} {statistics.median(rates):9.0f} steps/s  ({steps} steps per repeat)")
    graph_steps = args.steps * 5
    for name in ("braitenberg", "exp1"):
        figures = [graph_figures(name, graph_steps) for _ in range(args.repeats)]
        rate = statistics.median(f[0] for f in figures)
        share = statistics.median(f[1] for f in figures)
        print(
            f"graph {name:12s} {rate:9.0f} steps/s  framework share {share:5.1%}  "
            f"({graph_steps} steps per repeat, its own world)"
        )
    print("split of a step (timers on the PyBullet calls, supervisor and motors):")
    for name in ("braitenberg", "exp1"):
        splits = [step_split(name, graph_steps) for _ in range(args.repeats)]
        median = {part: statistics.median(s[part] for s in splits) for part in splits[0]}
        overhead = median["glue"] + median["recording"] + median["plan"]
        print(
            f"  {name:12s} pybullet {median['pybullet']:5.1%}  glue {median['glue']:5.1%}  "
            f"recording {median['recording']:5.1%}  plan {median['plan']:5.1%}  "
            f"rest {median['rest']:5.1%}  (glue+recording+plan {overhead:5.1%}, "
            f"{median['us_per_step']:.0f} us a timed step)"
        )
    print(f"peak RSS of a 100k-step exp1 run: {peak_rss_mb('exp1', 100_000):.0f} MB")


if __name__ == "__main__":
    main()
