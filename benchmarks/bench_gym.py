"""The Gymnasium adapter's cost: one environment step against the same backend step inside
a graph's run and against the backend alone, side by side in one run; then AsyncVectorEnv
with 2 environments against 1.

Triples (city, a constant command, the same ports read each step):

- ``ir``: ``gymnasium.make("appraisal_flow/Khepera-v0", observe=["ir"])`` stepped by hand,
  against a runner (as ``appraisal-flow run`` steps it, in chunks) of a graph whose
  ``commands`` block drives the motors and a probe reads ``env.ir``, and against the
  backend stepped alone (``step`` and the reading: PyBullet's calls and the supervisor);
- ``all ports``: the same with every sensor port observed (the camera's row too) and a
  probe on each in the graph.

Single-process figures are CPU time (``time.process_time``): on a machine shared with other
work, wall time counts the waits for a core, CPU time only this process's work. Each is the
median of the repeats, the three sides alternating; the ratios are medians of the ratios
within a repeat. Then the steps/s of ``AsyncVectorEnv`` with 1 and 2 environments (wall
time, total steps of all environments per second: it needs both cores free).

    python benchmarks/bench_gym.py [--steps 2000] [--repeats 5] [--no-vector] [--vector-parts]
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import appraisal_flow.gym  # noqa: F401  (registers the ids)
from appraisal_flow.core.environment import open_environment
from appraisal_flow.core.files import resolve
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import parse_graph
from appraisal_flow.core.validate import validate

PORTS = ["ir", "camera_row", "motion", "travel", "commanded", "danger"]
ACTION = np.array([0.5, 0.45], np.float32)  # 10, 9 on the Khepera's -20..20


def graph_text(ports: list[str]) -> str:
    probes = "\n".join(f"  probe_{p}: {{type: probe, params: {{depth: 1}}}}" for p in ports)
    wires = "\n".join(f"  - env.{p} -> probe_{p}.in" for p in ports)
    return f"""
name: driven
dt: 0.032
world: city
blocks:
  driver: {{type: commands}}
{probes}
connections:
  - driver.left -> env.left
  - driver.right -> env.right
{wires}
"""


def cpu_rate(step, steps: int) -> float:
    """Steps per CPU second of ``step`` called ``steps`` times."""
    start = time.process_time()
    for _ in range(steps):
        step()
    return steps / (time.process_time() - start)


def gym_rate(ports: list[str], steps: int) -> float:
    env = gym.make("appraisal_flow/Khepera-v0", world="city", observe=ports)
    env.reset(seed=0)
    rate = cpu_rate(lambda: env.step(ACTION), steps)
    env.close()
    return rate


def run_rate(ports: list[str], steps: int) -> float:
    graph = validate(parse_graph(graph_text(ports)))
    env = open_environment(resolve("khepera", "robot"), resolve("city", "world"), 0.032)
    runner = Runner(graph, env, record=[])
    runner.reset(0)
    runner.blocks["driver"].set(10, 9)
    start = time.process_time()
    runner.run(steps)
    rate = steps / (time.process_time() - start)
    env.close()
    return rate


def backend_rate(ports: list[str], steps: int) -> float:
    env = open_environment(resolve("khepera", "robot"), resolve("city", "world"), 0.032)
    env.reset(np.random.SeedSequence(0).spawn(1)[0])
    command = {"left": 10, "right": 9}

    def step():
        readings, _ = env.step(command)
        for port in ports:
            readings[port]

    rate = cpu_rate(step, steps)
    env.close()
    return rate


class NoInfo(gym.Wrapper):
    """The environment with an empty ``info``: what the vector's merging of infos costs."""

    def step(self, action):
        observation, reward, terminated, truncated, _ = self.env.step(action)
        return observation, reward, terminated, truncated, {}


def vector_rate(
    count: int, steps: int, info: bool = True, copy: bool = True
) -> tuple[float, float]:
    """Steps/s of all ``count`` environments in all (wall time), and the CPU time this
    process (AsyncVectorEnv's side: sending actions, receiving results, merging the infos,
    copying the observations) spends per vector step, in microseconds. ``info=False``: each
    environment gives ``{}``; ``copy=False``: the vector hands out its own arrays."""

    def make():
        env = gym.make("appraisal_flow/Khepera-v0", world="city")
        return env if info else NoInfo(env)

    envs = gym.vector.AsyncVectorEnv([make for _ in range(count)], copy=copy)
    envs.reset(seed=list(range(count)))
    actions = np.stack([ACTION] * count)
    start, cpu = time.perf_counter(), time.process_time()
    for _ in range(steps):
        envs.step(actions)
    rate = count * steps / (time.perf_counter() - start)
    parent = (time.process_time() - cpu) / steps * 1e6
    envs.close()
    return rate, parent


def vector_parts(steps: int, repeats: int) -> None:
    """2 envs / 1 env with the vector's per-step work on its own side removed piece by piece."""
    for info, copy in ((True, True), (False, True), (True, False), (False, False)):
        ratios = []
        for _ in range(repeats):
            one, two = vector_rate(1, steps, info, copy), vector_rate(2, steps, info, copy)
            ratios.append(two[0] / one[0])
        shown = ", ".join(f"{r:.2f}" for r in ratios)
        label = f"info {'the ground truth' if info else 'empty'}, copy={copy}"
        print(f"  {label:<34} 2 envs / 1 env {statistics.median(ratios):.2f}x ({shown})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--no-vector", action="store_true", help="skip AsyncVectorEnv")
    parser.add_argument(
        "--vector-parts",
        action="store_true",
        help="also 2 envs / 1 env without the info merge and without the observation copy",
    )
    args = parser.parse_args()
    print(f"medians of {args.repeats} repeats of {args.steps} steps, city; steps per CPU second")
    header = ("reads", "gym env", "run", "backend", "gym / run", "gym / backend")
    print("{:<10} {:>9} {:>9} {:>9} {:>10} {:>14}".format(*header))
    for name, ports in (("ir", ["ir"]), ("all ports", PORTS)):
        rates = {"gym": [], "run": [], "backend": []}
        for _ in range(args.repeats):
            rates["gym"].append(gym_rate(ports, args.steps))
            rates["run"].append(run_rate(ports, args.steps))
            rates["backend"].append(backend_rate(ports, args.steps))
        g, r, b = (statistics.median(rates[k]) for k in ("gym", "run", "backend"))
        to_run = statistics.median(r_ / g_ for g_, r_ in zip(rates["gym"], rates["run"]))
        to_backend = statistics.median(b_ / g_ for g_, b_ in zip(rates["gym"], rates["backend"]))
        print(f"{name:<10} {g:>9,.0f} {r:>9,.0f} {b:>9,.0f} {to_run:>9.3f}x {to_backend:>13.3f}x")
    if args.no_vector:
        return
    runs = {1: [], 2: []}
    for _ in range(args.repeats):
        for count in runs:
            runs[count].append(vector_rate(count, args.steps))
    ratio = statistics.median(two[0] / one[0] for one, two in zip(runs[1], runs[2]))
    for count, measured in runs.items():
        rate = statistics.median(r for r, _ in measured)
        parent = statistics.median(p for _, p in measured)
        print(f"AsyncVectorEnv, {count} env(s): {rate:,.0f} steps/s in all (wall time); ", end="")
        print(f"its own process {parent:.0f} us CPU per vector step")
    print(f"2 envs / 1 env: {ratio:.2f}x")
    if args.vector_parts:
        print(f"AsyncVectorEnv's own work removed (medians of {args.repeats} pairs):")
        vector_parts(args.steps, args.repeats)


if __name__ == "__main__":
    main()
