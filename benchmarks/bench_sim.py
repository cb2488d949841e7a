"""Simulator speed on one core: the bare backend, then bundled graphs on it.

Backend: control steps/s with IR only, with IR and the camera's bottom row, with IR and
the full 160x120 frame. Graphs (braitenberg, exp1, exp2-no-schemes, and exp2 holding 50
schemes, its capacity): steps/s and the graph's share of a step (time in the graph /
total), then where a step's time goes: PyBullet's calls, the backend's Python glue around
them, the supervisor's recording, the graph's plan (the framework's own share) and the
blocks' steps (the model). Last,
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

from appraisal_flow.blocks.schemes import Schemes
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


def graph_figures(name: str, steps: int, schemes: int = 0) -> tuple[float, float]:
    """Steps/s of a bundled graph on its own world, and the graph's share of the step; a
    graph with a scheme store starts with ``schemes`` kept schemes in it."""
    spec = load_graph(graph_path(name))
    env = make_environment(spec.world, spec.dt)
    runner = Runner(validate(spec), env, record=[], timed=True)
    runner.reset(0)
    fill_schemes(runner, schemes)
    start = time.perf_counter()
    runner.run(steps, chunk=steps)
    elapsed = time.perf_counter() - start
    env_time, graph_time = runner.timing
    env.close()
    return steps / elapsed, graph_time / (env_time + graph_time)


def fill_schemes(runner: Runner, n: int) -> None:
    """Put ``n`` schemes into each scheme store of ``runner``'s graph, their patterns colour
    features the robot saw in a short wander of the same world (so they match as often as
    learned ones would), their body patterns all front."""
    stores = [b for b in runner.blocks.values() if isinstance(b, Schemes)]
    if not stores or n == 0:
        return
    spec = runner.graph.spec
    env = make_environment(spec.world, spec.dt)
    wander = Runner(runner.graph, env, record=["colour.density"])
    wander.reset(1)
    wander.run(4000)
    seen = wander.trace()["colour.density"]
    env.close()
    rng = np.random.default_rng(0)
    for block in stores:
        for row in seen[rng.choice(len(seen), n, replace=False)]:
            block.store.append(
                pattern=np.where(row >= 0.05, row, 0.0),
                body=np.array([1.0, 0, 0, 0]),
                goal=0,
                created=0,
                matches=0,
                strength=1.0,
            )


GRAPHS = (("braitenberg", 0), ("exp1", 0), ("exp2-no-schemes", 0), ("exp2", 50))
PYBULLET_CALLS = ("_ray_batch", "_step", "_motors", "_joint_states", "_contacts")
SPLIT = ("pybullet", "glue", "recording", "plan", "blocks", "timers")


class Timer:
    """Adds up the seconds spent inside the functions it wraps, and counts their calls."""

    def __init__(self):
        self.seconds, self.calls = 0.0, 0

    def wrap(self, function):
        clock = time.perf_counter

        def timed(*args, **kwargs):
            start = clock()
            result = function(*args, **kwargs)
            self.seconds += clock() - start
            self.calls += 1
            return result

        return timed


def timer_cost(calls: int = 200_000) -> tuple[float, float]:
    """Seconds one timed call adds (outside its window, inside it), measured on a no-op, so
    that the split can charge them to the timers instead of the caller and the callee."""

    def noop(*args, **kwargs):
        return None

    timer = Timer()
    timed = timer.wrap(noop)
    clock = time.perf_counter
    start = clock()
    for _ in range(calls):
        noop(1, x=2)
    bare = clock() - start
    start = clock()
    for _ in range(calls):
        timed(1, x=2)
    wrapped = clock() - start
    inside = timer.seconds / calls
    return (wrapped - bare) / calls - inside, inside


def step_split(
    name: str, steps: int, cost: tuple[float, float], schemes: int = 0
) -> dict[str, float]:
    """Shares of a step of a bundled graph, from timers wrapped (here, in the benchmark
    only) around the environment's bound PyBullet functions, the supervisor's ``update``,
    the backend's ``set_motors`` and each block class's ``step``.

    pybullet: PyBullet's calls; glue: the backend's Python around them (``sense`` and
    ``act`` less PyBullet and recording, plus ``set_motors``); recording: the supervisor's
    ``update``; plan: the graph's time less its blocks' steps (the compiled plan itself);
    blocks: the blocks' steps less ``set_motors``; timers: what the timers cost (``cost``
    per call, from ``timer_cost``) and the loop around the runner.
    """
    spec = load_graph(graph_path(name))
    graph = validate(spec)
    env = make_environment(spec.world, spec.dt)
    pybullet, recording, motors, blocks = Timer(), Timer(), Timer(), Timer()
    for attr in PYBULLET_CALLS:
        setattr(env, attr, pybullet.wrap(getattr(env, attr)))
    env.supervisor.update = recording.wrap(env.supervisor.update)
    env.set_motors = motors.wrap(env.set_motors)
    classes = {info.cls for info in graph.blocks.values()}
    steps_of = {cls: vars(cls)["step"] for cls in classes}
    for cls, step in steps_of.items():
        cls.step = blocks.wrap(step)
    try:
        runner = Runner(graph, env, record=[], timed=True)
        runner.reset(0)
        fill_schemes(runner, schemes)
        for timer in (pybullet, recording, motors, blocks):
            timer.seconds, timer.calls = 0.0, 0
        start = time.perf_counter()
        runner.run(steps, chunk=steps)
        total = time.perf_counter() - start
    finally:
        for cls, step in steps_of.items():
            cls.step = step
        env.close()
    outside, inside = cost
    env_time, graph_time = runner.timing

    def own(timer: Timer) -> float:  # time in the wrapped calls, less the timers' share
        return timer.seconds - timer.calls * inside

    def called(timer: Timer) -> float:  # what the wrapped calls cost their caller in all
        return timer.seconds + timer.calls * outside

    parts = {
        "pybullet": own(pybullet),
        "recording": own(recording),
        "glue": env_time - called(pybullet) - called(recording) + own(motors),
        "plan": graph_time - called(blocks),
        "blocks": own(blocks) - called(motors),
    }
    parts["timers"] = total - sum(parts.values())
    return {part: parts[part] / total for part in SPLIT} | {"us_per_step": total / steps * 1e6}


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
    for name, schemes in GRAPHS:
        figures = [graph_figures(name, graph_steps, schemes) for _ in range(args.repeats)]
        rate = statistics.median(f[0] for f in figures)
        share = statistics.median(f[1] for f in figures)
        held = f"  with {schemes} schemes" if schemes else ""
        print(
            f"graph {name:16s} {rate:9.0f} steps/s  graph share {share:5.1%}{held}  "
            f"({graph_steps} steps per repeat, its own world)"
        )
    print("split of a step (timers on PyBullet's calls, the supervisor, the blocks):")
    cost = timer_cost()
    for name, schemes in GRAPHS:
        splits = [step_split(name, graph_steps, cost, schemes) for _ in range(args.repeats)]
        median = {part: statistics.median(s[part] for s in splits) for part in splits[0]}
        overhead = median["glue"] + median["recording"] + median["plan"]
        shares = "  ".join(f"{part} {median[part]:5.1%}" for part in SPLIT)
        print(
            f"  {name:16s} {shares}  -> glue+recording+plan {overhead:5.1%}  "
            f"({median['us_per_step']:.0f} us a timed step)"
        )
    print(f"peak RSS of a 100k-step exp1 run: {peak_rss_mb('exp1', 100_000):.0f} MB")


if __name__ == "__main__":
    main()
