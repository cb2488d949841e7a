"""Fuzzing: mutants of every bundled graph, world, robot and sweep file are each accepted or
refused cleanly (every line at FILE:LINE:COL), never a traceback, never a hang; whatever is
accepted runs 50 steps; and the failures found so far stay fixed (``corpus/``).

A few thousand examples run with the suite (``derandomize``: the same ones every time);
``python -m pytest -m fuzz`` runs 100,000 new ones (``-s`` prints the outcomes).
"""

from __future__ import annotations

import itertools
import re
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, note, settings

from appraisal_flow.core.errors import GraphError
from appraisal_flow.core.validate import check_steps
from appraisal_flow.run import RunSettings, run_graph
from tests.fuzz.checks import (
    Tree,
    check_graph,
    check_robot,
    check_sweep,
    check_world,
    drive,
    outcome,
    time_limit,
)
from tests.fuzz.mutants import ROOT, mutants

CI_EXAMPLES = {"graph": 1000, "world": 400, "robot": 300, "sweep": 500}
FUZZ_EXAMPLES = {"graph": 50_000, "world": 20_000, "robot": 10_000, "sweep": 20_000}
RUN_EXAMPLES = {"graph": 20, "world": 10, "robot": 10}  # mutants drawn / 4, per CI test
CORPUS = Path(__file__).parent / "corpus"
CHECKS = {"world": check_world, "robot": check_robot, "sweep": check_sweep}


@pytest.fixture(scope="module")
def tree(tmp_path_factory) -> Tree:
    return Tree(ROOT, tmp_path_factory.mktemp("fuzz"))


@pytest.fixture
def quick_environments(monkeypatch):
    """One simulator per bundled world for ``validate``'s checks (building one costs more
    than validating a graph); other worlds are built as usual."""
    import appraisal_flow.core.assembly as assembly
    from appraisal_flow.core.files import bundled_of

    built: dict = {}
    make = assembly.open_environment
    bundled = {str(p) for p in bundled_of("world").values()}  # run passes worlds as paths
    robots = {str(p) for p in bundled_of("robot").values()}

    def cached(robot, world, dt, gui=False):
        if str(world) not in bundled or str(robot) not in robots:
            return make(robot, world, dt=dt, gui=gui)
        key = (str(robot), str(world), dt)
        if key not in built:
            env = make(robot, world, dt=dt, gui=gui)
            built[key] = env
            env.close, env.real_close = (lambda: None), env.close
        return built[key]

    monkeypatch.setattr(assembly, "open_environment", cached)
    yield
    for env in built.values():
        env.real_close()


def outcome_of(kind: str, tree: Tree, rel: str, raw: bytes) -> list[str]:
    """The outcome of each check a mutant of ``rel`` takes."""
    with tree.mutant(rel, raw) as path:
        if kind == "graph":
            return [outcome(lambda t=t: check_graph(t)) for t in tree.users_of(rel)]
        return [outcome(lambda: CHECKS[kind](path))]


def campaign(kind: str, tree: Tree, examples: int, derandomize: bool) -> Counter:
    seen: Counter = Counter()

    @settings(
        max_examples=examples,
        deadline=None,
        derandomize=derandomize,
        database=None if derandomize else settings.default.database,
        suppress_health_check=list(HealthCheck),
    )
    @given(mutants(kind))
    def one(case):
        source, raw = case
        note(f"{source.rel}:\n{raw[:3000]!r}")
        seen.update(outcome_of(kind, tree, source.rel, raw))

    one()
    print(f"\n{kind}: {sum(seen.values()):,} checks, {dict(seen)}")
    return seen


@pytest.mark.parametrize("kind", list(CI_EXAMPLES))
def test_mutants_are_accepted_or_refused_at_a_line(kind, tree, quick_environments):
    seen = campaign(kind, tree, CI_EXAMPLES[kind], derandomize=True)
    assert seen["refused"] > 0  # the mutants reach the checks


@pytest.mark.fuzz
@pytest.mark.parametrize("kind", list(FUZZ_EXAMPLES))
def test_many_mutants_are_accepted_or_refused_at_a_line(kind, tree, quick_environments):
    campaign(kind, tree, FUZZ_EXAMPLES[kind], derandomize=False)


# -- what validate accepts, runs ---------------------------------------------------------------


def runs_50_steps(kind: str, path: Path, out: Path) -> None:
    """A mutant that the checks accepted, run for 50 steps: it must complete."""
    from appraisal_flow.cli import check
    from appraisal_flow.sim.backend import PyBulletEnvironment
    from appraisal_flow.sim.robot import load_robot
    from appraisal_flow.sim.world import load_world

    if kind == "robot":
        env = PyBulletEnvironment(load_world("arena"), load_robot(path), dt=0.032)
        try:
            drive(env, 50)
        finally:
            env.close()
        run = check("exp1", robot=str(path))  # and a graph runs on it
    elif kind == "graph":
        run = check(str(path))
    else:
        run = check("braitenberg", str(path))
    try:  # a graph may need more steps than 50 (a scheme window of 150): refused at its line
        check_steps(run.graph, 50)
    except GraphError as error:
        assert re.match(r"\S+\.yaml:\d+:\d+: block '", str(error)), str(error)
        return
    settings_ = RunSettings(steps=50, out=out, progress=False, report=False)
    result = run_graph(run, settings_)
    assert result.status == "completed", result.summary


@pytest.mark.parametrize("kind", list(RUN_EXAMPLES))
def test_what_the_checks_accept_runs_50_steps(kind, tree, tmp_path):
    count = itertools.count()

    @settings(
        max_examples=RUN_EXAMPLES[kind] * 4,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(mutants(kind))
    def one(case):
        source, raw = case
        note(f"{source.rel}:\n{raw[:3000]!r}")
        with tree.mutant(source.rel, raw) as path:
            targets = tree.users_of(source.rel) if kind == "graph" else [path]
            for target in targets:
                if outcome(lambda t=target: CHECKS.get(kind, check_graph)(t)) == "accepted":
                    with time_limit(120):
                        runs_50_steps(kind, target, tmp_path / f"run{next(count)}")

    one()


# -- the failures found so far, kept as regression cases ---------------------------------------


def corpus_cases() -> list[tuple[str, Path]]:
    return [(p.parent.name, p) for p in sorted(CORPUS.glob("*/*.yaml"))]


@pytest.mark.parametrize("kind, case", corpus_cases(), ids=[p.stem for _, p in corpus_cases()])
def test_each_failure_found_by_fuzzing_stays_fixed(kind, case, tree, quick_environments):
    """Each corpus file names the bundled file it replaces on its first line
    (``# replaces: graphs/demo.yaml``) and what was wrong."""
    first = case.read_bytes().split(b"\n", 1)[0].decode()
    assert first.startswith("# replaces: "), f"{case.name}: no '# replaces:' line"
    rel = first.removeprefix("# replaces: ").strip()
    outcome_of(kind, tree, rel, case.read_bytes())
