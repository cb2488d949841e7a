"""A trained agent at the wheels: a learned policy as a block, so it runs inside an
ordinary graph and gets a run directory, metrics, plots and sweeps as the models do."""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from appraisal_flow.blocks.external import CommandRange
from appraisal_flow.core.block import Block, In, Out, block
from appraisal_flow.core.files import data_dir
from appraisal_flow.core.ports import Event, PortType, Scalar, Vector

_LOADED: dict[tuple, Any] = {}  # (file, its size and time, algorithm) -> the loaded model


@block("policy")
class Policy(Block):
    """A trained policy driving the motors: a stable-baselines3 model file, or a callable.

    in  ir:         float[s]      the robot's readings, as the environment gave them to the
    in  camera_row: int[w, 3]     agent (appraisal_flow.gym): wire the ones its model
    in  motion:     float[3]      observes (env.ir -> pilot.ir); the rest may stay
    in  travel:     float[2]      unconnected
    in  commanded:  float[2]
    in  encoders:   float[2]
    in  danger:     bool
    out left, right: float in [low, high]   the commands: the action's -1..1 scaled onto them

    ``model``: a model file saved by stable-baselines3 (``PPO``, or the class ``algorithm``
    names), a relative path found from the working directory, else among the bundled
    graphs (``rl/ppo_task.zip`` is ``graphs/rl/ppo_task.zip``); or ``pkg.module:function``,
    called with the readings (a dict by input name) and returning an action in [-1, 1]
    per wheel. A model gives its most likely action (a drawn one would come from torch's
    own generator, which a run's seed does not set).
    stable-baselines3 and torch are imported only when a block with a model file is built
    (the extra ``rl``), and torch is set to one thread (the block computes one observation
    a step); a file that does not load is an error at the block.
    """

    class Params(CommandRange):  # low, high: the commands of actions -1 and 1
        model: str = Field(
            min_length=1,
            max_length=4096,
            description="a stable-baselines3 model file (.zip), or pkg.module:function",
        )
        algorithm: str = Field(
            "PPO", pattern=r"^[A-Za-z_][A-Za-z0-9_]*$", description="its stable-baselines3 class"
        )

        @model_validator(mode="after")
        def _loads(self):
            loaded(self.model, self.algorithm)  # a file that does not load: said here
            return self

    ir = In(Vector(None, 0, None), default=np.zeros(0))
    camera_row = In(PortType("int", (None, 3), 0, 255), default=np.zeros((0, 3), np.int64))
    motion = In(Vector(None), default=np.zeros(0))
    travel = In(Vector(None), default=np.zeros(0))
    commanded = In(Vector(None), default=np.zeros(0))
    encoders = In(Vector(None), default=np.zeros(0))
    danger = In(Event(), default=False)
    left = Out(Scalar("low", "high"))
    right = Out(Scalar("low", "high"))

    def check_inputs(self, inputs):
        space = getattr(loaded(self.params.model, self.params.algorithm), "observation_space", None)
        for key, entry in getattr(space, "spaces", {}).items():
            if key not in inputs:
                return ("model", f"the model observes {key!r}, which this block has no input for")
            got = tuple(inputs[key].shape) or (1,)
            if int(np.prod(got)) != int(np.prod(entry.shape)):
                return (
                    "model",
                    f"the model observes {key} of shape {entry.shape}; its input has "
                    f"{inputs[key].describe()}: wire env.{key} -> {self.name}.{key}",
                )
        return None

    def reset(self, rng):
        p = self.params
        self.agent = loaded(p.model, p.algorithm)
        space = getattr(self.agent, "observation_space", None)
        self.entries = {k: (e.shape, e.dtype) for k, e in getattr(space, "spaces", {}).items()}
        actions = getattr(self.agent, "action_space", None)
        self.action_low = np.asarray(getattr(actions, "low", -1.0), np.float64)
        self.action_high = np.asarray(getattr(actions, "high", 1.0), np.float64)

    def step(self, ir, camera_row, motion, travel, commanded, encoders, danger):
        readings = {
            "ir": ir,
            "camera_row": camera_row,
            "motion": motion,
            "travel": travel,
            "commanded": commanded,
            "encoders": encoders,
            "danger": danger,
        }
        if self.entries:  # a model: its observation, shaped as its space holds it
            observation = {
                k: np.asarray(readings[k]).reshape(shape).astype(dtype)
                for k, (shape, dtype) in self.entries.items()
            }
            action = self._most_likely(observation)
        else:
            action = self.agent(readings)
        action = np.clip(
            np.asarray(action, np.float64).reshape(-1), self.action_low, self.action_high
        )
        share = (action - self.action_low) / (self.action_high - self.action_low)
        low, high = self.params.low, self.params.high
        commands = low + share * (high - low)
        return float(commands[0]), float(commands[1])

    def _most_likely(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The model's most likely action: what ``predict(deterministic=True)`` gives, by
        the policy's own public steps without predict's checks for batches (half its time
        on one observation)."""
        policy = self.agent.policy
        with self._no_grad():
            tensor, _ = policy.obs_to_tensor(observation)
            actions = policy.get_distribution(tensor).get_actions(deterministic=True)
        return actions.cpu().numpy()

    def _no_grad(self):
        return importlib.import_module("torch").no_grad()


def loaded(model: str, algorithm: str = "PPO") -> Any:
    """The policy ``model`` names, loaded once per file version; a ``ValueError`` saying
    why when it does not load."""
    if ":" in model and not Path(model).exists():
        return _function(model)
    path = Path(model)
    bundled = data_dir("graphs") / path
    if not path.is_absolute() and not path.exists() and bundled.is_file():
        path = bundled
    try:
        stat = path.stat()
    except OSError as exc:
        raise ValueError(f"model file {model!r} cannot be read: {exc.strerror}") from None
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns, algorithm)
    if key not in _LOADED:
        try:
            algorithms = importlib.import_module("stable_baselines3")
            torch = importlib.import_module("torch")
        except ImportError:
            raise ValueError(
                "a model file needs stable-baselines3 and torch: pip install -e '.[rl]'"
            ) from None
        cls = getattr(algorithms, algorithm, None)
        if cls is None or not hasattr(cls, "load"):
            raise ValueError(f"stable-baselines3 has no algorithm {algorithm!r}")
        # one observation a step: torch's threads would only spin on the other cores
        torch.set_num_threads(1)
        try:
            _LOADED[key] = cls.load(path, device="cpu")
        except Exception as exc:  # any fault of the file: not a zip, another class, ...
            why = f"{type(exc).__name__}: {exc}".splitlines()[0][:300]
            raise ValueError(f"model file {model!r} does not load as {algorithm}: {why}") from None
    return _LOADED[key]


def _function(name: str) -> Any:
    module_name, _, attr = name.partition(":")
    try:
        module = importlib.import_module(module_name)
    except (Exception, SystemExit) as exc:  # the user's code failing is theirs to see
        raise ValueError(f"model {name!r}: cannot import {module_name!r}: {exc}") from None
    function = getattr(module, attr, None)
    if not callable(function):
        raise ValueError(f"model {name!r}: {module_name} has no callable {attr!r}")
    return function
