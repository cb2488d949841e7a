"""Simulator speed on one core: the bare backend, then bundled graphs on it.

Backend: control steps/s with IR only, with IR and the camera's bottom row, with IR and
the full 160x120 frame. Graphs (braitenberg, exp1, exp1-art beside it: its Fuzzy ART
categoriser is held to at least half of exp1's steps/s, exp2-no-schemes, and exp2 holding
50 schemes, its capacity): steps/s and the graph's share of a step (time in the graph /
total), then where a step's time goes: PyBullet's calls, the backend's Python glue around
them, the supervisor's recording, the graph's plan (the framework's own share) and the
blocks' steps (the model), measured by replaying recorded calls (``step_split``). Last,
the peak RSS of a 100k-step ``exp1`` run in its own process. Each figure is the median of
the repeats, all measured in this one run.

    python benchmarks/bench_sim.py [--world city] [--steps 2000] [--repeats 5]
                                   [--graphs exp1,exp1-art]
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
from appraisal_flow.core.environment import open_environment
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import load_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.sim.backend import PyBulletEnvironment
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.sim.world import load_world


def beams_robot(rays: int, aperture_deg: float):
    """The bundled Khepera with wider IR beams (the robot file's rays_per_sensor)."""
    robot = load_robot()
    ir = robot.ir.model_copy(update={"rays_per_sensor": rays, "aperture_deg": aperture_deg})
    return robot.model_copy(update={"ir": ir})


def steps_per_second(world: str, steps: int, camera: str | None, robot=None) -> float:
    """One timed run of ``steps`` control steps with a simple wandering controller."""
    env = PyBulletEnvironment(load_world(world), robot or load_robot(), dt=0.032)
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
    graph = validate(spec)
    env = open_environment(graph.environment.robot, spec.world, spec.dt)
    runner = Runner(graph, env, record=[], timed=True)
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
    seen = wandered(runner.graph)
    rng = np.random.default_rng(0)
    for block in stores:
        for row in seen[rng.choice(len(seen), n, replace=False)]:
            block.store.append(
                pattern=np.where(row >= 0.05, row, 0.0),
                body=np.array([1.0, 0, 0, 0]),
                goal=0,
                position=0.0,
                created=0,
                matches=0,
                strength=1.0,
            )


WANDERS: dict[str, np.ndarray] = {}


def wandered(graph) -> np.ndarray:
    """The colour features the robot saw in a 4,000-step wander of the graph's world (one
    wander per graph a process)."""
    spec = graph.spec
    if spec.name not in WANDERS:
        env = open_environment(graph.environment.robot, spec.world, spec.dt)
        wander = Runner(graph, env, record=["colour.density"])
        wander.reset(1)
        wander.run(4000)
        WANDERS[spec.name] = wander.trace()["colour.density"]
        env.close()
    return WANDERS[spec.name]


GRAPHS = (("braitenberg", 0), ("exp1", 0), ("exp1-art", 0), ("exp2-no-schemes", 0), ("exp2", 50))
BLOCK_TIMED = ("exp1-art", "exp2-no-schemes", "exp2")  # the graphs timed block by block
PYBULLET_CALLS = ("_ray_batch", "_step", "_motors", "_joint_states", "_contacts")
SPLIT = ("pybullet", "glue", "recording", "plan", "blocks")
MODES = ("real", "pybullet replayed", "no recording", "no blocks")


class Tape:
    """What a call returned, in order: recorded in one run, played back in the next."""

    def __init__(self):
        self.items: list = []

    def keep(self, out):
        """Record ``out`` (a copy: a caller may change its arrays later) and pass it on."""
        self.items.append(_copied(out))
        return out

    def recording(self, call):
        return lambda *args, **kwargs: self.keep(call(*args, **kwargs))

    def player(self):
        take = iter(self.items).__next__
        return lambda *args, **kwargs: take()


def _copied(out):
    if isinstance(out, tuple):
        return tuple(_copied(x) for x in out)
    return np.copy(out) if isinstance(out, np.ndarray) else out


def step_split(name: str, steps: int, repeats: int, schemes: int = 0) -> dict[str, float]:
    """Shares of a step of a bundled graph, by replay rather than by timers (a timer
    around each call adds a cost of its own that is hard to take off exactly).

    One run records what the backend's PyBullet calls and every block's ``step``
    returned. The same run is then timed as it is (real), with PyBullet's calls played
    back from the record, then also without the supervisor's recording, then also with
    the blocks' steps played back. (Without its recording the supervisor still sets the
    zone it found, the robot's danger signal, from the record.) The differences are
    PyBullet's, the recording's and the blocks' time; what is left is the backend's glue
    (``sense``/``act`` around PyBullet, calling it included, and ``set_motors``) and the
    plan, told apart by the runner's two clocks a step. A played-back call's own cost is
    measured and taken off. Medians of ``repeats`` runs of each, interleaved.
    """
    spec = load_graph(graph_path(name))
    graph = validate(spec)
    steps_of = {info.cls: vars(info.cls)["step"] for info in graph.blocks.values()}
    pybullet = {call: Tape() for call in PYBULLET_CALLS}
    blocks = {block: Tape() for block in graph.blocks}
    zones: list[int] = []
    if schemes:
        wandered(graph)  # before the blocks' steps are replaced

    def recorded(step):
        return lambda self, *args: blocks[self.name].keep(step(self, *args))

    def run(mode: str) -> tuple[float, float, float]:
        """(seconds, seconds in the environment, seconds in the graph) of one run."""
        env = open_environment(graph.environment.robot, spec.world, spec.dt)
        for cls, step in steps_of.items():  # the plan binds each block's step as it is made
            cls.step = {"record": recorded(step), "no blocks": _played}.get(mode, step)
        for call, tape in pybullet.items():
            if mode == "record":
                setattr(env, call, tape.recording(getattr(env, call)))
            elif mode != "real":
                setattr(env, call, tape.player())
        supervisor = env.supervisor
        if mode == "record":  # the zone it finds is the danger signal the robot senses
            update = supervisor.update

            def update_and_keep_zone(*args):
                update(*args)
                zones.append(supervisor.zone)

            supervisor.update = update_and_keep_zone
        elif mode in ("no recording", "no blocks"):
            zone = iter(zones).__next__
            supervisor.update = lambda *args: setattr(supervisor, "zone", zone())
        try:
            runner = Runner(graph, env, record=[], timed=True)
            runner.reset(0)
            fill_schemes(runner, schemes)
            for block in runner.blocks.values():
                block.play = blocks[block.name].player()
            start = time.perf_counter()
            runner.run(steps, chunk=steps)
            total = time.perf_counter() - start
        finally:
            for cls, step in steps_of.items():
                cls.step = step
            env.close()
        return total, *runner.timing

    run("record")
    times: dict[str, list[tuple[float, float, float]]] = {mode: [] for mode in MODES}
    for _ in range(repeats):
        for mode in MODES:
            times[mode].append(run(mode))
    real, replayed, unrecorded, bare = (
        [statistics.median(t[k] for t in times[mode]) / steps for k in range(3)] for mode in MODES
    )
    played_call, played_step = playback_cost()
    calls = sum(len(t.items) for t in pybullet.values()) / steps
    block_steps = sum(len(t.items) for t in blocks.values()) / steps
    parts = {
        "pybullet": real[0] - replayed[0] + played_call * calls,
        "recording": replayed[0] - unrecorded[0],
        "blocks": unrecorded[0] - bare[0] + played_step * block_steps,
        "plan": bare[2] - played_step * block_steps,
    }
    parts["glue"] = real[0] - sum(parts.values())
    return {part: parts[part] / real[0] for part in SPLIT} | {"us_per_step": real[0] * 1e6}


def block_times(name: str, steps: int, schemes: int = 0) -> dict[str, float]:
    """Microseconds a step each block of a bundled graph takes, by a timer around each
    block's ``step`` in one run (a timer adds about 1 us a block; the split above is the
    exact figure for all blocks together)."""
    spec = load_graph(graph_path(name))
    graph = validate(spec)
    steps_of = {info.cls: vars(info.cls)["step"] for info in graph.blocks.values()}
    spent: dict[str, float] = dict.fromkeys(graph.blocks, 0.0)
    clock = time.perf_counter

    def timed(step):
        def run(self, *args):
            start = clock()
            out = step(self, *args)
            spent[self.name] += clock() - start
            return out

        return run

    if schemes:
        wandered(graph)
    env = open_environment(graph.environment.robot, spec.world, spec.dt)
    for cls, step in steps_of.items():  # the plan binds each block's step as it is made
        cls.step = timed(step)
    try:
        runner = Runner(graph, env, record=[])
        runner.reset(0)
        fill_schemes(runner, schemes)
        runner.run(steps, chunk=steps)
    finally:
        for cls, step in steps_of.items():
            cls.step = step
        env.close()
    return {block: seconds / steps * 1e6 for block, seconds in spent.items()}


def _played(self, *args):
    return self.play()


def playback_cost(calls: int = 200_000) -> tuple[float, float]:
    """Seconds a played-back PyBullet call and a played-back block step cost beyond an
    empty call with the same arguments."""

    class Block:
        play = Tape().player()

    def seconds(call, *args) -> float:
        Block.play = iter([None] * calls).__next__
        start = time.perf_counter()
        for _ in range(calls):
            call(*args)
        return (time.perf_counter() - start) / calls

    tape = Tape()
    tape.items = [None] * calls
    empty = seconds(lambda *args, **kwargs: None, 1, 2)
    played_call = seconds(tape.player(), 1, 2) - empty
    played_step = seconds(_played, Block, 1) - empty
    return max(played_call, 0.0), max(played_step, 0.0)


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
    parser.add_argument(
        "--graphs",
        default=",".join(name for name, _ in GRAPHS),
        help="the bundled graphs measured, comma-separated (default: all of them)",
    )
    args = parser.parse_args()
    graphs = [(name, schemes) for name, schemes in GRAPHS if name in args.graphs.split(",")]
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
    for name, schemes in graphs:
        figures = [graph_figures(name, graph_steps, schemes) for _ in range(args.repeats)]
        rate = statistics.median(f[0] for f in figures)
        share = statistics.median(f[1] for f in figures)
        held = f"  with {schemes} schemes" if schemes else ""
        print(
            f"graph {name:16s} {rate:9.0f} steps/s  graph share {share:5.1%}{held}  "
            f"({graph_steps} steps per repeat, its own world)"
        )
    print("split of a step (by replaying PyBullet's calls, then the blocks' steps):")
    for name, schemes in graphs:
        median = step_split(name, graph_steps, args.repeats, schemes)
        overhead = median["glue"] + median["recording"] + median["plan"]
        shares = "  ".join(f"{part} {median[part]:5.1%}" for part in SPLIT)
        print(
            f"  {name:16s} {shares}  -> glue+recording+plan {overhead:5.1%}  "
            f"({median['us_per_step']:.0f} us a step)"
        )
    for name, schemes in (g for g in graphs if g[0] in BLOCK_TIMED):
        times = sorted(block_times(name, graph_steps, schemes).items(), key=lambda t: -t[1])
        listed = ", ".join(f"{block} {us:.1f}" for block, us in times if us >= 1.0)
        print(f"per block, {name} (us a step, timers around each): {listed}")
    print(f"peak RSS of a 100k-step exp1 run: {peak_rss_mb('exp1', 100_000):.0f} MB")


if __name__ == "__main__":
    main()
