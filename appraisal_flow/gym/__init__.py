"""Gymnasium environments over the robot files and worlds (``appraisal_flow.gym.env``).

Importing this package registers the ids (so does Gymnasium's ``module:id`` form,
``gymnasium.make("appraisal_flow.gym:appraisal_flow/Khepera-v0")``):

- ``appraisal_flow/Khepera-v0``, ``appraisal_flow/EPuck-v0``: the robot alone in a world
  (kwargs ``world``, ``observe``, ``task``, ``dt``, ``render_mode``; ``robot`` selects any
  robot file);
- ``appraisal_flow/Graph-v0``: the robot inside a graph (kwarg ``graph``, by default
  ``gym-exp2-appraisal``: exp2's appraisal with the agent at the wheels), whose outputs can
  be observed and reward the agent.

Episodes end after ``max_episode_steps`` (1000 steps, 32 simulated seconds, unless given).
Needs the extra ``rl`` (or gymnasium alone).
"""

from __future__ import annotations

import gymnasium

from appraisal_flow.gym.env import BadInput, RobotEnv
from appraisal_flow.gym.task import DEFAULT_TASK, load_task

__all__ = ["DEFAULT_TASK", "IDS", "BadInput", "RobotEnv", "load_task", "register"]

ENTRY_POINT = "appraisal_flow.gym.env:RobotEnv"
EPISODE_STEPS = 1000
IDS = {
    "appraisal_flow/Khepera-v0": {"robot": "khepera"},
    "appraisal_flow/EPuck-v0": {"robot": "epuck"},
    "appraisal_flow/Graph-v0": {"graph": "gym-exp2-appraisal"},
}


def register() -> None:
    """Register the ids with Gymnasium (once; also Gymnasium's plugin hook, the entry point
    ``gymnasium.envs`` of older Gymnasium releases)."""
    for env_id, kwargs in IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(
                env_id,
                ENTRY_POINT,
                max_episode_steps=EPISODE_STEPS,
                disable_env_checker=True,  # the tests run check_env on each id; no layer per step
                kwargs=dict(kwargs),
            )


register()
