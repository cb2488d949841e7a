"""A robot file's robot in a world as a Gymnasium environment, alone or inside a graph.

Alone (``graph=None``) the agent's action goes straight to the motors and the observation
is the robot's sensor ports. Wrapped in a graph, the graph runs as in ``appraisal-flow run``
each step, the agent's action reaches the motors through the graph's ``commands`` block
(``driver``) and the observation may take any of the graph's outputs beside the sensors: an
appraisal can observe, and reward, the agent. The graph's outputs of a step are the ones it
computed from the readings the action was chosen on (the plan ends each step with the
motors): an appraisal reward credits the previous action's outcome, one step late.
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Mapping, Sequence
from numbers import Real
from operator import itemgetter
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from gymnasium.error import ClosedEnvironmentError, InvalidAction

from appraisal_flow.core.assembly import assemble
from appraisal_flow.core.defaults import DEFAULT_DT, DEFAULT_WORLD, find_robot, find_world
from appraisal_flow.core.environment import (
    ENV,
    SUPERVISOR,
    Environment,
    Watched,
    open_environment,
    robot_ports,
)
from appraisal_flow.core.errors import Location, Problem, UserError
from appraisal_flow.gym.spaces import (
    action_space,
    motor_scales,
    observation_space,
)
from appraisal_flow.gym.task import load_task

WHERE = Location("<make>")


class BadInput(gymnasium.error.Error, UserError):
    """A ``make`` argument, a task or a graph that is wrong: Gymnasium's error type and the
    project's (``UserError``: the command line prints it located, exit code 2)."""


class RobotEnv(gymnasium.Env):
    """The robot in a world, stepped every ``dt`` seconds; see the module docstring.

    ``robot``, ``world``, ``graph``: bundled names or files. ``observe``: the sensor ports
    (alone) or endpoints (``env.ir``, ``state.state``: in a graph) the observation holds,
    each keyed by its name (a graph output's dot made ``_``). ``task``: the reward and the
    end of an episode (``appraisal_flow.gym.task``). ``info`` is the step's ground truth.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": round(1 / DEFAULT_DT)}

    def __init__(
        self,
        robot: str | None = None,
        world: str | None = None,
        graph: str | None = None,
        driver: str = "driver",
        observe: Sequence[str] | None = None,
        task: Mapping | str | Path | None = None,
        dt: float | None = None,
        render_mode: str | None = None,
    ):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise BadInput(Problem(WHERE, f"render_mode {render_mode!r}: only 'rgb_array'"))
        self.render_mode = render_mode
        self.backend: Environment | None = None
        self.runner = None
        self.closed = False
        try:
            self._build(robot, world, graph, driver, observe, task, dt)
        except UserError as exc:
            self.close()
            raise BadInput(exc.problems) from None
        self._picture = None
        self._pose: tuple[float, float, float] | None = None

    def _build(self, robot, world, graph, driver, observe, task, dt) -> None:
        if graph is None:
            robot_path = find_robot(robot, where=WHERE)
            world_path = find_world(world, where=WHERE, default=DEFAULT_WORLD)
            self.backend = open_environment(robot_path, world_path, _seconds(dt))
            ports = {f"{ENV}.{p}": t for p, t in robot_ports(robot_path).observations.items()}
            motors = self.backend.actions()
            self._readings, self._outputs = {}, {}
        else:
            ports, motors = self._wrap(graph, robot, world, driver, dt)
        columns = ports | {f"{SUPERVISOR}.{c}": t for c, t in self.backend.records().items()}
        if observe is None:
            observe = list(self.backend.observations())
        known = ", ".join(sorted(ports))
        if isinstance(observe, (str, bytes)) or not isinstance(observe, Iterable):
            message = f"observe: expected a list of port names, got {_shown(observe)}"
            raise UserError(Problem(WHERE, f"{message} (known: {known})"))
        observe = list(observe)
        for name in observe:
            if not isinstance(name, str):
                message = f"observe: a port is named by text, got {_shown(name)}"
                raise UserError(Problem(WHERE, f"{message} (known: {known})"))
        chosen = [e if "." in e else f"{ENV}.{e}" for e in observe]  # a bare name: a sensor
        unknown = [e for e in chosen if e not in ports]
        if unknown:
            raise UserError(Problem(WHERE, f"observe: no port {unknown[0]!r} (known: {known})"))
        self.observation_space = observation_space({_key(e): ports[e] for e in chosen})
        self.action_space = action_space(motors)
        self._scales = motor_scales(motors)
        self.columns = columns  # what a task may name
        self.task = load_task(task, columns)
        endpoints = {_key(e): e for e in chosen}
        self._observed = [  # a port's values have its entry's shape, a scalar's is (1,)
            (key, self._reader(endpoints[key]), entry.dtype)
            for key, entry in self.observation_space.spaces.items()
        ]
        self._rewarded = [(self._reader(t.column), t.index, t.weight) for t in self.task.reward]
        self._ending = [(self._reader(t.column), t.index) for t in self.task.terminate]

    def _wrap(self, graph, robot, world, driver, dt):
        """The graph around the backend: its runner, with the commands block ``driver``."""
        from appraisal_flow.core.runner import Runner

        if dt is not None:
            raise UserError(Problem(WHERE, "dt: a graph steps at its own dt (its file's dt:)"))
        run = assemble(graph, robot, world, where=WHERE)
        info = run.graph.blocks.get(driver)
        if info is None or info.type_name != "commands":
            message = f"driver {driver!r}: the graph has no commands block of that name"
            raise UserError(Problem(Location(run.spec.source, 1, 1), message))
        self.backend = Watched(run.open())
        self.runner = Runner(run.graph, self.backend, record=[])
        self._driver = self.runner.blocks[driver]
        self._outputs = _Outputs(self.runner)
        motors = {m: info.outputs[m] for m in ("left", "right")}
        return dict(run.graph.port_types), motors

    # -- the Gymnasium API --------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """The world back to its start; every random draw from ``seed`` (None: from the
        environment's own generator, seeded by the first seed given). A seed gives the
        start and the draws ``appraisal-flow run --seed`` gives: the backend's seed is the
        first child of ``SeedSequence(seed)``, as a runner's."""
        self._check_open("reset")
        super().reset(seed=seed)
        start = seed if seed is not None else int(self.np_random.integers(2**63))
        if self.runner is None:
            backend_seed = np.random.SeedSequence(start).spawn(1)[0]
            self._readings = self.backend.reset(backend_seed)
        else:
            self.runner.reset(start)
            self._readings = self.backend.readings
        pose = getattr(self.backend, "pose", None)
        self._pose = pose() if callable(pose) else None
        return self._observation(({}, self._readings, self._outputs)), {}

    def step(self, action):
        self._check_open("step")
        wheels = self._commands(action)
        if self.runner is None:
            self._readings, truth = self.backend.step(wheels)
        else:
            self._driver.set(wheels["left"], wheels["right"])
            self.runner.step()
            self._readings, truth = self.backend.readings, self.backend.truth
        truth = truth.copy()  # the info: the caller's to keep
        self._pose = (truth["x"], truth["y"], truth["theta"]) if "x" in truth else None
        sources = (truth, self._readings, self._outputs)
        reward, terminated = self._score(sources)
        return self._observation(sources), reward, terminated, False, truth

    def render(self):
        """The world from above with the robot, an RGB array (``render_mode="rgb_array"``)."""
        self._check_open("render")
        if self.render_mode != "rgb_array":
            return None
        if self._picture is None:
            from appraisal_flow.gym.render import TopView

            self._picture = TopView(self.backend.world_map())
        return self._picture.frame(self._pose)

    def close(self):
        self.closed = True
        if self.backend is not None:
            self.backend.close()
            self.backend = None

    def _check_open(self, call: str) -> None:
        """``ClosedEnvironmentError`` for ``call`` after ``close()``: its robot and world
        are gone (its physics disconnected)."""
        if self.closed:
            raise ClosedEnvironmentError(
                f"{call}() after close(): the environment is closed (make a new one)"
            )

    # -- inside ------------------------------------------------------------------------

    def _commands(self, action) -> dict[str, float]:
        """The motor commands an action in the action space stands for (-1 a motor's
        lowest command, 1 its highest; in plain floats: on two numbers numpy costs more than
        the arithmetic), else ``InvalidAction`` saying why."""
        if (
            type(action) is np.ndarray
            and action.dtype.kind == "f"
            and action.shape == self.action_space.shape
        ):
            numbers = action.tolist()  # the usual case: floats in the space's shape
        else:
            try:
                values = np.asarray(action, dtype=np.float64)
            except OverflowError:  # an integer beyond float64's range
                message = f"action {_shown(action)} is outside [-1, 1] ({self._motors()})"
                raise InvalidAction(message) from None
            except (TypeError, ValueError):
                message = f"action {_shown(action)} is not numbers ({self._motors()})"
                raise InvalidAction(message) from None
            if values.shape != self.action_space.shape:
                raise InvalidAction(
                    f"action of shape {values.shape}, expected {self.action_space.shape} "
                    f"({self._motors()})"
                )
            numbers = values.tolist()
        wheels = {}
        for a, (name, low, span) in zip(numbers, self._scales):
            if not -1.0 <= a <= 1.0:  # NaN is refused too
                raise InvalidAction(f"action {numbers} is outside [-1, 1] ({self._motors()})")
            wheels[name] = low + (a + 1.0) * 0.5 * span  # the policy block's, term for term
        return wheels

    def _motors(self) -> str:
        return ", ".join(f"{m}: -1..1 is {lo:g}..{lo + span:g}" for m, lo, span in self._scales)

    def _score(self, sources: tuple) -> tuple[float, bool]:
        """The step's reward (the sum of each term's weight x value) and whether the task
        ends the episode (a terminate column true), from (truth, readings, outputs)."""
        reward, ended = 0.0, False
        for (source, read), index, weight in self._rewarded:
            value = read(sources[source])
            reward += weight * float(value if index is None else value[index])
        for (source, read), index in self._ending:
            value = read(sources[source])
            ended = ended or bool(value if index is None else value[index])
        return reward, ended

    def _observation(self, sources: tuple) -> dict[str, np.ndarray]:
        """The observation of a step from (truth, readings, outputs), each entry as its
        space holds it (a copy)."""
        return {
            key: np.array(read(sources[source]), dtype, ndmin=1)
            for key, (source, read), dtype in self._observed
        }

    def _reader(self, column: str) -> tuple[int, Callable[[Mapping], Any]]:
        """Where a column of a step (``supervisor.x``, ``env.ir``, ``state.state``) is read:
        its source's place in (ground truth, readings, graph outputs) and the getter of its
        name there; chosen once, not every step."""
        source, _, name = column.partition(".")
        if source == SUPERVISOR:
            return 0, itemgetter(name)
        if source == ENV:
            return 1, itemgetter(name)
        return 2, itemgetter(column)


class _Outputs:
    """A graph's outputs by endpoint (``outputs["state.state"]``), read from the runner."""

    def __init__(self, runner):
        self._runner = runner

    def __getitem__(self, endpoint: str) -> Any:
        return self._runner.value(endpoint)


def _seconds(dt: Any) -> float:
    """``make``'s ``dt``: a positive finite number of seconds (None: ``DEFAULT_DT``), else a located
    error (a bool is no number of seconds, nor is 0: they were taken as 1 s and as 32 ms)."""
    if dt is None:
        return DEFAULT_DT
    if isinstance(dt, Real) and not isinstance(dt, bool) and 0 < dt <= sys.float_info.max:
        return float(dt)
    raise UserError(Problem(WHERE, f"dt: {_shown(dt)} is not a positive finite number of seconds"))


def _shown(value: Any) -> str:
    """A value in a message: its repr, cut to 80 characters."""
    try:
        text = repr(value)
    except ValueError:  # an integer of over 4,300 digits has none
        return f"<a {type(value).__name__}>"
    return text if len(text) <= 80 else text[:77] + "..."


def _key(endpoint: str) -> str:
    """An observation's key: a sensor port's name, a graph output's endpoint with ``_``
    for its dot (torch's module dicts, which stable-baselines3 keys by it, refuse dots)."""
    source, _, port = endpoint.partition(".")
    return port if source == ENV else f"{source}_{port}"
