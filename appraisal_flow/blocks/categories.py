"""Categories learned from the readings: the paper's cognitive remedy.

The paper's first model sorts what the IR sensors see into a fixed grid of 5^6 patterns,
and names its own limit: "a more powerful categorization system (like an ART network)".
``fuzzy_art`` makes its categories as it meets the patterns instead, as many as the
vigilance asks for, so the association matrix behind it learns per category, not per cell
of a grid most of which the robot never sees.

Written here rather than taken from ``artlib`` (0.1 on PyPI): that library fits a batch of
samples at a time, while a block steps one reading at a time at the control rate and keeps
its weights in declared state, which the engine saves and restores bit for bit.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from pydantic import Field

from appraisal_flow.blocks.sensing import IR, Sensor, check_ir
from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Array, Event, Integer, Vector
from appraisal_flow.core.state import State


@block("fuzzy_art")
class FuzzyArt(Block):
    """Fuzzy ART (Carpenter, Grossberg and Rosen, 1991): each reading joins the category it
    resonates with, or makes a new one.

    in  ir:       float[*] in [0, top]          raw readings (the chosen sensors are used)
    out category: int in [0, categories-1]      the category of this reading
    out created:  bool                          a new category was made this step
    out count:    int in [0, categories]        categories made so far

    The chosen readings, scaled to [0, 1] by the top reading, are complement coded
    (I = [a, 1 - a]). Each category j has weights w_j; the choice T_j = |I ^ w_j| /
    (choice + |w_j|) orders them, and the first whose match |I ^ w_j| / |I| reaches the
    vigilance takes the reading and learns w_j <- rate (I ^ w_j) + (1 - rate) w_j. When none
    does, a new category starts at w = I; once all ``categories`` are made, the best choice
    takes it. High vigilance: many narrow categories; low: few broad ones.
    """

    class Params(BlockParams):
        sensors: list[Sensor] = Field(
            default_factory=lambda: ["front"], min_length=1, max_length=64,
            description="IR sensors categorised: groups, names or indices",
        )  # fmt: skip
        vigilance: float = Field(
            0.75, gt=0, le=1, description="match a category needs to take a reading (0, 1]"
        )
        rate: float = Field(1.0, gt=0, le=1, description="learning rate (1: fast learning)")
        choice: float = Field(0.001, gt=0, le=1e6, description="choice parameter alpha")
        categories: int = Field(1000, ge=1, le=100_000, description="most categories made")

        @property
        def last_category(self) -> int:
            return self.categories - 1

    ir = In(IR)
    category = Out(Integer(0, "last_category"))
    created = Out(Event())
    count = Out(Integer(0, "categories"))
    weights = State(Array("categories", None, low=0, high=1), doc="one row per category")
    sizes = State(Vector("categories", 0, None), doc="|w_j| of each category, kept with it")
    made = State(Integer(0, "categories"), doc="categories made so far")

    def check_inputs(self, inputs):
        return check_ir(inputs["ir"], sensors=self.params.sensors)

    def resolve_state(self, inputs):
        states = super().resolve_state(inputs)
        picked = inputs["ir"].select(self.params.sensors) if inputs["ir"].shape else []
        width = 2 * len(picked) if isinstance(picked, list) else 0
        shape = Array(self.params.categories, width, low=0, high=1)
        return {**states, "weights": replace(states["weights"], type=shape)}

    def reset(self, rng):
        p = self.params
        self.sensors = np.array(self.inputs["ir"].select(p.sensors))
        self.top = float(self.inputs["ir"].high)
        self.vigilance, self.rate, self.choice = p.vigilance, p.rate, p.choice
        self.needed = p.vigilance * len(self.sensors)  # the overlap a match needs (|I| = s)
        self.ones = np.ones(2 * len(self.sensors))
        self.buffer = np.empty((p.categories, 2 * len(self.sensors)))

    def step(self, ir):
        a = np.clip(ir[self.sensors] / self.top, 0.0, 1.0)
        coded = np.concatenate([a, 1.0 - a])  # |coded| is the number of sensors, never 0
        n = self.made
        if n:
            w = self.weights[:n]
            overlap = np.minimum(coded, w, out=self.buffer[:n]) @ self.ones
            choice = overlap / (self.choice + self.sizes[:n])  # in [0, 1]: overlap <= |w_j|
            choice[overlap < self.needed] -= 2.0  # below every category that matches
            j = int(np.argmax(choice))  # the first best: the best match, else the best choice
            if overlap[j] >= self.needed or n == len(self.weights):
                self.weights[j] = self.rate * np.minimum(coded, w[j]) + (1 - self.rate) * w[j]
                self.sizes[j] = self.weights[j].sum()
                return j, False, n
        self.weights[n] = coded
        self.sizes[n] = coded.sum()
        self.made = n + 1
        return n, True, n + 1
