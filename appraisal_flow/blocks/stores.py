"""State stores of the second model: the internal (appraisal) state and the body representation.

The paper: "Two state systems: the first one provides a representation of appraisal while
the second one provides a representation of the physical body (appraisal state and body
representation box)." Both are memories that the engine saves in checkpoints.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from appraisal_flow.blocks.appraisal import SIDES
from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Vector
from appraisal_flow.core.state import State

CHECKS = ("novelty", "pleasantness", "significance", "coping")


@block("internal_state")
class InternalState(Block):
    """The appraisal state: each check's mean over the processes, smoothed, and its moods.

    in  novelty, pleasantness, significance, coping: float[n]   the checks' outputs
    in  second_novelty, second_pleasantness, second_significance, second_coping: float[k]
                            the second appraisal sequence's (over the internal state's
                            changes; default: none)
    out state:              float[4: novelty, pleasantness, significance, coping] in [-1, 1]
    out strong_displeasure: bool   the step the state turns strongly displeased
    out normal:             bool   the step it is back to normal
    out displeased:         bool   strongly displeased, from the first until the second

    The paper: "Internal state contains average value returned by each emotional process."
    The paper's algorithm changes the state after the second sequence as after the first
    ("do second appraisal sequence ... change goal focus, change state"): the second
    sequence (over the state itself) joins each mean as one more emotional process, the
    mean of what its entries say, so its four entries do not outweigh the sensors'.
    Each mean is over the processes with something to say this step (a nonzero value), so
    many neutral processes do not drown one that matters; novelty counts by its size. The
    means are smoothed (an exponential moving average). The state turns strongly displeased
    when smoothed pleasantness falls to ``-displeasure`` and is normal again once it is back
    above ``-normal``: two thresholds, so a state near one of them does not flicker.
    """

    class Params(BlockParams):
        smoothing: float = Field(
            0.1, gt=0, le=1, description="weight of the newest mean (1: no smoothing)"
        )
        displeasure: float = Field(
            0.5, gt=0, le=1, description="pleasantness at or below -this is strong displeasure"
        )
        normal: float = Field(
            0.2, ge=0, le=1, description="pleasantness above -this is normal again"
        )

        @model_validator(mode="after")
        def _hysteresis(self):
            if self.normal >= self.displeasure:
                raise ValueError(
                    f"normal ({self.normal}) must be below displeasure ({self.displeasure})"
                )
            return self

    novelty = In(Vector(None, -1, 1))
    pleasantness = In(Vector(None, -1, 1))
    significance = In(Vector(None, 0, 1))
    coping = In(Vector(None, -1, 1))
    second_novelty = In(Vector(None, -1, 1), default=np.zeros(0))
    second_pleasantness = In(Vector(None, -1, 1), default=np.zeros(0))
    second_significance = In(Vector(None, 0, 1), default=np.zeros(0))
    second_coping = In(Vector(None, -1, 1), default=np.zeros(0))
    state = Out(Vector(fields=CHECKS, low=-1, high=1))
    strong_displeasure = Out(Event())
    normal = Out(Event())
    displeased = Out(Event())
    value = State(Vector(fields=CHECKS, low=-1, high=1), doc="the smoothed means")
    moody = State(Event(), doc="strongly displeased")

    def check_inputs(self, inputs):
        shapes = {inputs[k].shape for k in CHECKS}
        if len(shapes) > 1:
            return f"the four checks must cover the same processes, got shapes {sorted(shapes)}"
        second = {inputs[f"second_{k}"].shape for k in CHECKS} - {(0,)}  # (0,): unconnected
        if len(second) > 1:
            return f"the second checks connected must cover the same processes: {sorted(second)}"
        return None

    def reset(self, rng):
        p = self.params
        self.alpha, self.enter, self.leave = p.smoothing, -p.displeasure, -p.normal

    def step(
        self,
        novelty,
        pleasantness,
        significance,
        coping,
        second_novelty,
        second_pleasantness,
        second_significance,
        second_coping,
    ):
        means = (
            _mean_said(np.abs(novelty).tolist() + _said(np.abs(second_novelty).tolist())),
            _mean_said(pleasantness.tolist() + _said(second_pleasantness.tolist())),
            _mean_said(significance.tolist() + _said(second_significance.tolist())),
            _mean_said(coping.tolist() + _said(second_coping.tolist())),
        )
        alpha = self.alpha
        value = [v + alpha * (m - v) for v, m in zip(self.value.tolist(), means)]
        self.value = np.array(value)
        onset = back = False
        if not self.moody and value[1] <= self.enter:
            self.moody = onset = True
        elif self.moody and value[1] > self.leave:
            self.moody, back = False, True
        return self.value, onset, back, self.moody


def _said(values: list[float]) -> list[float]:
    """The second sequence as one process: the mean of what it says, or nothing."""
    mean = _mean_said(values)
    return [mean] if mean else []


def _mean_said(values: list[float]) -> float:
    """The mean of the nonzero values, 0 when all are 0 (zeros add nothing to the sum)."""
    said = len(values) - values.count(0.0)
    return sum(values) / said if said else 0.0


@block("body_representation")
class BodyRepresentation(Block):
    """The body representation: pressure felt on each side of the body, front to behind.

    in  significance: float[n] in [0, 1]
    in  pleasantness: float[n] in [-1, 1]
    in  side:         int[n] in [0, 3]     each process's side (front, left, right, behind)
    in  schemes:      float[4] in [0, 1]   a pattern written by schemes (default: zeros)
    out pattern:      float[4: front, left, right, behind] in [0, 1]

    The paper: "Body representation contains end of appraisal sequence (goal significance)
    following four body representations (right and left side; front and behind)." Each step
    a side gains ``gain`` times the significance times displeasure of the processes on it
    (pleasure counts as negative displeasure: an obstacle moving away relieves) and loses
    ``decay`` of what it holds. A side holds up to ``capacity``, more than the pattern shows
    (at most 1), so a long approach is not forgotten by the first steps of relief. The
    pattern is that pressure, or a scheme's pattern where it is higher (the schematic
    level's "illusion of the object").
    """

    class Params(BlockParams):
        gain: float = Field(0.3, ge=0, le=10, description="pressure per unit of displeasure")
        decay: float = Field(0.02, ge=0, le=1, description="share of the pressure lost per step")
        capacity: float = Field(1.0, ge=1, le=100, description="most pressure a side holds")
        illusion: Literal["shown", "written"] = Field(
            "shown",
            description="a scheme's pattern is shown where it is higher than the pressure "
            "(shown), or written into the pressure held, which then decays as felt pressure "
            "does (written)",
        )

    significance = In(Vector(None, 0, 1))
    pleasantness = In(Vector(None, -1, 1))
    side = In(Vector(None, 0, 3, kind="int"))
    schemes = In(Vector(fields=SIDES, low=0, high=1), default=np.zeros(len(SIDES)))
    pattern = Out(Vector(fields=SIDES, low=0, high=1))
    pressure = State(Vector(fields=SIDES, low=0, high="capacity"), doc="the pressure held")

    def check_inputs(self, inputs):
        shapes = {inputs[k].shape for k in ("significance", "pleasantness", "side")}
        if len(shapes) > 1:
            return f"significance, pleasantness and side must cover the same processes: {shapes}"
        return None

    def reset(self, rng):
        self.gain, self.keep = self.params.gain, 1.0 - self.params.decay
        self.capacity, self.written = self.params.capacity, self.params.illusion == "written"

    def step(self, significance, pleasantness, side, schemes):
        drive = [0.0] * len(SIDES)
        felt = pleasantness.nonzero()[0]  # most steps: none, or one or two processes
        if len(felt):
            for s, p, k in zip(
                significance[felt].tolist(), pleasantness[felt].tolist(), side[felt].tolist()
            ):
                if s:
                    drive[k] -= s * p
        keep, gain, top = self.keep, self.gain, self.capacity
        pressure = [
            min(max(v * keep + gain * d, 0.0), top) for v, d in zip(self.pressure.tolist(), drive)
        ]
        if self.written:  # the illusion changes the body representation itself
            pressure = [max(v, w) for v, w in zip(pressure, schemes.tolist())]
        self.pressure = np.array(pressure)
        return np.array([max(min(v, 1.0), w) for v, w in zip(pressure, schemes.tolist())])
