"""The cognitive processes of the second model: goal focus and goal decision.

The paper: "There are five goals (default goal (move forward) and secondary goal (turn
left, turn right, follow left wall, follow right wall)). Each goal is defined by a value
in the body representation. Goal focus process chooses a single goal. Goal decision
process merges current actually body representation and expects body representation
(goal)." The goals are a table in the graph (``goal_focus``'s ``goals``): a name, the body
representation the goal expects, and the wheel speeds it drives with when the body is as
expected.
"""

from __future__ import annotations

from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from appraisal_flow.blocks.appraisal import SIDES
from appraisal_flow.blocks.stores import CHECKS
from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Integer, Vector
from appraisal_flow.core.state import State

Pressure = Annotated[float, Field(ge=0, le=1)]
Speed = Annotated[float, Field(ge=-1000, le=1000)]


class Goal(BaseModel):
    """One goal: what it expects the body representation to be, and how it drives."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    expected: tuple[Pressure, Pressure, Pressure, Pressure] = Field(
        description="expected body representation: front, left, right, behind in [0, 1]"
    )
    speed: tuple[Speed, Speed] = Field(description="wheel speeds [left, right] as expected")


@block("goal_focus")
class GoalFocus(Block):
    """Chooses one goal: the one whose expected body representation fits the body best.

    in  body:    float[4: front, left, right, behind] in [0, 1]
    in  state:   float[4: novelty, pleasantness, significance, coping]   the internal state
    in  suggest: int in [-1, goals-1]   a goal proposed from elsewhere (-1: none)
    in  conceptual: float[k] in [-1, 1]  coping of the second appraisal sequence (over
                                         changes of the internal state; default: none)
    out goal:     int in [0, goals-1]   the goal in focus, named by the goal table
    out expected: float[4: front, left, right, behind]   its expected body representation
    out speed:    float[2: left, right]   its wheel speeds
    out switched: bool                   the goal changed on this step

    A suggestion (a control scheme's goal, every step its scheme matches) that is not the
    goal in focus is taken at once: two controllers of one goal, which may fight. Otherwise
    a goal is kept at least ``min_dwell`` steps; then it changes when the internal state's
    coping falls to ``coping`` or the second appraisal cannot cope with how the internal
    state changes (any negative entry: the robot cannot cope, any other goal is better than
    this one), or when another goal's expectation fits the body better by more than
    ``hysteresis`` (a body that contradicts the goal). Fit is the mean absolute difference
    between the body and the expected representation. The paper warns that such a system
    "either always remains on the same goal or it always changes its mind": ``min_dwell``
    and ``hysteresis`` are the two knobs between.
    """

    class Params(BlockParams):
        goals: list[Goal] = Field(min_length=1, max_length=64, description="the goal table")
        default: int = Field(0, ge=0, description="the goal at the start (index)")
        min_dwell: int = Field(20, ge=1, le=1_000_000, description="least steps on a goal")
        hysteresis: float = Field(
            0.1, ge=0, le=1, description="how much better another goal must fit to take over"
        )
        coping: float = Field(
            -0.3, ge=-1, le=0, description="internal coping at or below this changes the goal"
        )

        @model_validator(mode="after")
        def _consistent(self):
            names = [g.name for g in self.goals]
            if len(set(names)) != len(names):
                raise ValueError(f"goal names repeat: {names}")
            if self.default >= len(self.goals):
                raise ValueError(f"default {self.default} is not a goal (0..{len(names) - 1})")
            return self

        @property
        def last(self) -> int:
            return len(self.goals) - 1

        @property
        def names(self) -> list[str]:
            return [g.name for g in self.goals]

    body = In(Vector(fields=SIDES, low=0, high=1))
    state = In(Vector(fields=CHECKS, low=-1, high=1))
    suggest = In(Integer(-1, "last"), default=-1)
    conceptual = In(Vector(None, -1, 1), default=np.zeros(0))
    goal = Out(Integer(0, "last", labels="names"))
    expected = Out(Vector(fields=SIDES, low=0, high=1))
    speed = Out(Vector(fields=("left", "right")))
    switched = Out(Event())
    current = State(Integer(0, "last"), initial="default", doc="the goal in focus")
    dwell = State(Integer(0, None), doc="steps since it was chosen")

    def reset(self, rng):
        p = self.params
        self.expectations = [list(g.expected) for g in p.goals]
        self.speeds = [np.array(g.speed, dtype=np.float64) for g in p.goals]
        self.expected_rows = [np.array(g.expected, dtype=np.float64) for g in p.goals]
        self.hysteresis, self.min_dwell, self.coping = p.hysteresis, p.min_dwell, p.coping

    def step(self, body, state, suggest, conceptual):
        self.dwell += 1
        choice = self.current
        if suggest >= 0 and suggest != choice:
            choice = suggest
        elif self.dwell >= self.min_dwell:
            cannot = state[3] <= self.coping or (conceptual.size and conceptual.min() < 0)
            choice = self._choose(body, cannot)
        switched = choice != self.current
        if switched:
            self.current, self.dwell = choice, 0
        goal = self.current
        return goal, self.expected_rows[goal], self.speeds[goal], switched

    def _choose(self, body, cannot_cope: bool) -> int:
        front, left, right, behind = body.tolist()
        fit = [  # the mean absolute difference, summed left to right
            (abs(ef - front) + abs(el - left) + abs(er - right) + abs(eb - behind)) / 4
            for ef, el, er, eb in self.expectations
        ]
        if cannot_cope:  # with this goal: the best of the others
            fit[self.current] = float("inf")
            return fit.index(min(fit))
        best = fit.index(min(fit))
        return best if fit[self.current] - fit[best] > self.hysteresis else self.current


class Gains(BaseModel):
    """Wheel speeds added per unit of unexpected pressure on each side: [left, right]."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    front: tuple[Speed, Speed] = (-8.0, -8.0)
    left: tuple[Speed, Speed] = (10.0, -10.0)
    right: tuple[Speed, Speed] = (-10.0, 10.0)
    behind: tuple[Speed, Speed] = (6.0, 6.0)


@block("goal_decision")
class GoalDecision(Block):
    """Merges the body representation with the goal's expected one into wheel speeds.

    in  body:     float[4: front, left, right, behind] in [0, 1]
    in  expected: float[4: front, left, right, behind] in [0, 1]
    in  speed:    float[2: left, right]   the goal's own wheel speeds
    in  state:    float[4: novelty, pleasantness, significance, coping]   the internal
                  state (default: calm, all 0)
    out left, right: int in [-limit, limit]
                  speed * (1 + urgency * displeasure) + gains . (body - expected), rounded

    Pressure beyond what the goal expects pushes away from its side (by default a left
    pressure turns right, a front pressure slows down); pressure short of what it expects
    pulls towards it, which is how a wall-following goal keeps its wall.

    The paper: "The state systems can influence directly upon these two processes (goal
    focus and goal decision box)". The body representation reaches goal decision as the
    pressure above; the internal state reaches it as urgency: the state's displeasure (its
    pleasantness below 0) adds ``urgency`` of it to the goal's own speed, so a displeased
    robot moves on, and does not linger where it is displeased, while the body's pressure
    still steers it (a negative urgency slows it instead).
    """

    class Params(BlockParams):
        gains: Gains = Field(default_factory=Gains, description="wheel speeds per side")
        limit: int = Field(20, ge=1, le=1000, description="largest wheel speed either way")
        urgency: float = Field(
            0.0,
            ge=-1,
            le=1,
            description="share of the goal's speed a full displeasure adds (below 0: takes off)",
        )

        @property
        def low(self) -> int:
            return -self.limit

    body = In(Vector(fields=SIDES, low=0, high=1))
    expected = In(Vector(fields=SIDES, low=0, high=1))
    speed = In(Vector(fields=("left", "right")))
    state = In(Vector(fields=CHECKS, low=-1, high=1), default=np.zeros(len(CHECKS)))
    left = Out(Integer("low", "limit"))
    right = Out(Integer("low", "limit"))

    def reset(self, rng):
        g = self.params.gains
        rows = [g.front, g.left, g.right, g.behind]
        self.to_left = [r[0] for r in rows]
        self.to_right = [r[1] for r in rows]
        self.limit, self.urgency = self.params.limit, self.params.urgency

    def step(self, body, expected, speed, state):
        delta = [b - e for b, e in zip(body.tolist(), expected.tolist())]
        base_left, base_right = speed.tolist()
        pleasantness = float(state[1])
        if pleasantness < 0 and self.urgency:
            urged = 1.0 - self.urgency * pleasantness
            base_left, base_right = base_left * urged, base_right * urged
        left = round(base_left + sum(w * d for w, d in zip(self.to_left, delta)))
        right = round(base_right + sum(w * d for w, d in zip(self.to_right, delta)))
        limit = self.limit
        return max(-limit, min(limit, left)), max(-limit, min(limit, right))
