"""What a mutant must give: accepted, or a clean user error with every line at FILE:LINE:COL.

Each ``check_<kind>`` reads a mutant the way the command line would (``validate`` for a
graph; a world or robot file as ``run`` builds its simulator; a sweep file as ``sweep``
checks it before any member runs) and returns "accepted" or "refused". Anything else, an
exception other than ``UserError`` or a check taking longer than ``LIMIT_S``, fails.
"""

from __future__ import annotations

import re
import shutil
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from appraisal_flow.core.errors import UserError

LIMIT_S = 20.0  # a check slower than this is a hang (the bounds keep real ones under 5 s)
PLACE = re.compile(r"^(?P<file>.+):(?P<line>[1-9]\d*):(?P<col>[1-9]\d*): \S")


class Hang(BaseException):
    """A check ran past ``LIMIT_S`` (a BaseException, so no ``except Exception`` eats it)."""


@contextmanager
def time_limit(seconds: float = LIMIT_S) -> Iterator[None]:
    def expired(signum, frame):
        raise Hang(f"no outcome after {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_clean(error: UserError) -> None:
    """Every line the command line would print reads ``FILE:LINE:COL: message``, the file
    one on disk (not a made-up ``<input>``), and no message runs over several lines."""
    assert error.problems, "a UserError with no problem"
    for problem in error.problems:
        text = str(problem)
        assert "\n" not in text, f"a problem over several lines: {text!r}"
        found = PLACE.match(text)
        assert found, f"a problem without FILE:LINE:COL: {text!r}"
        assert Path(found["file"]).exists(), f"a problem in no file on disk: {text!r}"


def outcome(check: Callable[[], object]) -> str:
    """``accepted`` or ``refused`` (a clean user error); anything else propagates."""
    try:
        with time_limit():
            check()
    except UserError as error:
        assert_clean(error)
        return "refused"
    return "accepted"


# -- a tree to mutate in: a copy of the bundled graphs and sims ------------------------------


class Tree:
    """A copy of ``graphs/`` and ``sims/`` in which one file at a time is a mutant."""

    def __init__(self, root: Path, into: Path):
        self.root = into
        for folder in ("graphs", "sims"):
            shutil.copytree(root / folder, into / folder)

    @contextmanager
    def mutant(self, rel: str, raw: bytes) -> Iterator[Path]:
        path = self.root / rel
        original = path.read_bytes()
        path.write_bytes(raw)
        try:
            yield path
        finally:
            path.write_bytes(original)

    def users_of(self, rel: str) -> list[Path]:
        """The top-level graphs whose text names the file ``rel`` (itself, if top-level)."""
        path = self.root / rel
        if path.parent == self.root / "graphs":
            return [path]
        name = path.name
        return [g for g in sorted((self.root / "graphs").glob("*.yaml")) if name in g.read_text()]


# -- the checks, one per file kind -------------------------------------------------------------


def check_graph(path: Path):
    """``validate PATH``, in this process: the run assembled."""
    from appraisal_flow.cli import check

    return check(str(path))


def check_world(path: Path):
    """A world file as ``run --world PATH`` builds it: loaded, built, the robot placed."""
    from appraisal_flow.sim.backend import PyBulletEnvironment
    from appraisal_flow.sim.robot import load_robot
    from appraisal_flow.sim.world import load_world

    world = load_world(str(path))
    env = PyBulletEnvironment(world, load_robot(), dt=0.032)
    env.close()
    return world


def check_robot(path: Path):
    """A robot file as ``run exp2 --robot PATH`` takes it: its backend named, the graph
    validated against its ports, then the robot built in the arena."""
    from appraisal_flow.core.assembly import assemble

    run = assemble("exp2", str(path), "arena")
    run.open().close()
    return run.graph.environment


def check_sweep(path: Path):
    """A sweep file as ``sweep PATH`` checks it before any member runs."""
    from appraisal_flow.sweep import check_variants
    from appraisal_flow.sweep.spec import load_sweep

    sweep = load_sweep(path)
    sweep.members()
    check_variants(sweep)  # and the robot files its variants' robot_set make
    return sweep


def drive(env, steps: int, seed: int = 0) -> None:
    """Step a simulator with random motor commands, as a wandering controller would."""
    rng = np.random.default_rng(seed)
    low, high = env.spec.motors.command_min, env.spec.motors.command_max
    env.reset(rng)
    for _ in range(steps):
        env.sense()
        env.set_motors(int(rng.integers(low, high + 1)), int(rng.integers(low, high + 1)))
        env.act()
