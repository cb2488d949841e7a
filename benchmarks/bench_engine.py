"""Engine costs, all measured in one run and printed as medians over the repeats:

1. overhead: microseconds per block-step for a 20-block chain with one delayed feedback
   edge, against the same computation as a hand-written Python loop (and their ratio);
2. validation: loading, validating and compiling a chain of 100, 1,000 and 5,000 blocks;
3. checkpoints (exp1 on the arena): the time to take and write one checkpoint, its size,
   the time to read and restore it, and what checkpointing every 10,000 steps costs a run.

    python benchmarks/bench_engine.py [--steps 100000] [--repeats 7] [--run-steps 50000]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from appraisal_flow import rundir
from appraisal_flow.blocks.generic import Constant, Gain, Sum
from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.compile import compile_graph
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import GraphSpec, parse_graph
from appraisal_flow.core.validate import validate
from appraisal_flow.run import RunSettings, run_graph

GAINS = 18  # + a constant and a sum = 20 blocks


def chain_spec() -> GraphSpec:
    spec = GraphSpec(name="chain20")
    spec.add("src", "constant", value=1.0).add("sum", "sum", wa=1.0, wb=0.5)
    spec.connect("src.out", "sum.a")
    previous = "sum.out"
    for i in range(GAINS):
        spec.add(f"g{i}", "gain", k=0.99)
        spec.connect(previous, f"g{i}.in")
        previous = f"g{i}.out"
    spec.connect(previous, "sum.b", delay=1)
    return spec


def engine_seconds(steps: int) -> float:
    runner = Runner(validate(chain_spec()), record=[])
    runner.reset(0)
    start = time.perf_counter()
    runner.run(steps, chunk=steps)
    return time.perf_counter() - start


def hand_loop_seconds(steps: int) -> float:
    """The same blocks, stepped by the loop a researcher would write by hand."""
    src, summer = Constant(value=1.0), Sum(wa=1.0, wb=0.5)
    gains = [Gain(k=0.99) for _ in range(GAINS)]
    for b in (src, summer, *gains):
        b.reset(None)
    feedback = 0.0
    start = time.perf_counter()
    for _ in range(steps):
        x = summer.step(src.step(), feedback)
        for g in gains:
            x = g.step(x)
        feedback = x
    return time.perf_counter() - start


def chain_yaml(n: int) -> str:
    """A graph file of ``n`` blocks in a chain: a constant and n-1 gains."""
    lines = ["name: chain", "blocks:", "  src: {type: constant, params: {value: 1.0}}"]
    lines += [f"  g{i}: {{type: gain, params: {{k: 0.99}}}}" for i in range(n - 1)]
    lines += ["connections:", "  - src.out -> g0.in"]
    lines += [f"  - g{i}.out -> g{i + 1}.in" for i in range(n - 2)]
    return "\n".join(lines) + "\n"


def validation_seconds(n: int) -> tuple[float, float, float]:
    """(load, validate, compile) seconds for a chain of n blocks."""
    text = chain_yaml(n)
    t0 = time.perf_counter()
    spec = parse_graph(text, "chain.yaml")
    t1 = time.perf_counter()
    graph = validate(spec)
    t2 = time.perf_counter()
    compile_graph(graph, [], False).build({f"f{i}": None for i in range(n)})
    return t1 - t0, t2 - t1, time.perf_counter() - t2


def checkpoint_figures(steps: int = 10_000) -> tuple[float, float, float]:
    """exp1 after ``steps`` steps: (seconds to take and write a checkpoint, its size in
    kB, seconds to read and restore it into a fresh runner)."""
    run = assemble("exp1")
    graph, env = run.graph, run.open()
    runner = Runner(graph, env, record=[])
    runner.reset(0)
    runner.run(steps, chunk=steps)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "checkpoint.npz"
        t0 = time.perf_counter()
        arrays, meta = runner.checkpoint()
        rundir.write_arrays(path, arrays, meta)
        t1 = time.perf_counter()
        size = path.stat().st_size / 1000
        other_env = run.open()
        other = Runner(graph, other_env, record=[])
        other.reset(0)
        t2 = time.perf_counter()
        other.restore(*rundir.read_arrays(path))
        t3 = time.perf_counter()
        other_env.close()
    env.close()
    return t1 - t0, size, t3 - t2


def run_seconds(steps: int, every: int | None) -> float:
    """Wall time of a whole exp1 run (``run_graph``, as the CLI runs it)."""
    run = assemble("exp1")
    with tempfile.TemporaryDirectory() as folder:
        settings = RunSettings(
            steps=steps, out=Path(folder) / "run", progress=False, checkpoint_every=every
        )
        start = time.perf_counter()
        run_graph(run, settings)
        return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--run-steps", type=int, default=50_000)
    args = parser.parse_args()
    blocks = GAINS + 2
    engine, hand = [], []
    for _ in range(args.repeats):  # interleaved, so both see the same machine load
        engine.append(engine_seconds(args.steps))
        hand.append(hand_loop_seconds(args.steps))
    per = lambda s: statistics.median(s) / (args.steps * blocks) * 1e6  # noqa: E731
    ratios = [e / h for e, h in zip(engine, hand)]
    print(
        f"chain of {blocks} blocks, 1 delayed feedback edge, {args.steps:,} steps x {args.repeats}"
    )
    print(f"engine:    {per(engine):.3f} us per block-step (median)")
    print(f"hand loop: {per(hand):.3f} us per block-step (median)")
    print(f"ratio engine/hand: {statistics.median(ratios):.2f} (median of paired runs)")

    print("\nvalidation (load + validate + compile), a chain of n blocks:")
    for n in (100, 1000, 5000):
        figures = [validation_seconds(n) for _ in range(max(1, args.repeats // 2))]
        load, check, build = (statistics.median(f[k] for f in figures) for k in range(3))
        print(
            f"  {n:5d} blocks: {load + check + build:6.3f} s  "
            f"(load {load:.3f}, validate {check:.3f}, compile {build:.3f})"
        )

    print("\ncheckpoints of exp1 (arena, after 10,000 steps):")
    figures = [checkpoint_figures() for _ in range(args.repeats)]
    write, size, read = (statistics.median(f[k] for f in figures) for k in range(3))
    print(
        f"  take + write {write * 1000:.1f} ms, {size:.0f} kB; read + restore {read * 1000:.1f} ms"
    )
    plain, checked = [], []
    for _ in range(max(3, args.repeats // 2)):  # interleaved: both see the same load
        plain.append(run_seconds(args.run_steps, None))
        checked.append(run_seconds(args.run_steps, 10_000))
    cost = statistics.median(c / p - 1 for c, p in zip(checked, plain))
    print(
        f"  a {args.run_steps:,}-step run: {statistics.median(plain):.2f} s without, "
        f"{statistics.median(checked):.2f} s with a checkpoint every 10,000 steps "
        f"(cost {cost:+.1%}, median of paired runs)"
    )


if __name__ == "__main__":
    main()
