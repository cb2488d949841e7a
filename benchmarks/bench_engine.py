"""Engine overhead: microseconds per block-step for a 20-block chain with one delayed
feedback edge, against the same computation as a hand-written Python loop.

    python benchmarks/bench_engine.py [--steps 100000] [--repeats 7]

Prints medians over the repeats and the ratio measured in the same run.
"""

from __future__ import annotations

import argparse
import statistics
import time

from appraisal_flow.blocks.generic import Constant, Gain, Sum
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.validate import validate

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


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=7)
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


if __name__ == "__main__":
    main()
