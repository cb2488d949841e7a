"""Sensing blocks: from raw Khepera IR readings to the first model's discrete signals.

The IR readings' length and top value are not retyped here: each block takes its input's
range from the producer (the simulator's ``khepera_ir``, whose type comes from the robot
file) and checks its sensor indices against the input's length. The IR response is linear
in this simulator (``sims/khepera.yaml``: 1023 at 0 mm, 0 at 50 mm), so evenly spaced
level edges are evenly spaced distance bands of 10 mm.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field, model_validator

from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Integer, PortType, Scalar, Vector
from appraisal_flow.core.state import State

FRONT = [0, 1, 2, 3, 4, 5]  # the first model's sensors: a Khepera's six front ones, left to right
SensorIndex = Annotated[int, Field(ge=0, description="position in the IR input")]
IR = Vector(None, 0, None)  # IR readings from 0 up; length and top reading from the producer


def _check_sensors(sensors: list[int]) -> None:
    if len(set(sensors)) != len(sensors):
        raise ValueError(f"sensors {sensors} name a sensor twice")


def check_ir(ir: PortType, top: bool = True, **sensor_lists: list[int]) -> str | None:
    """Why an IR input does not fit: no top reading (when ``top``), or a sensor index of
    one of the named lists beyond its length; None when it fits."""
    if len(ir.shape or ()) != 1:
        return None  # not a vector (or not fed): the connection's own check says why
    if top and ir.high is None:
        return f"ir ({ir.describe()}) needs a top reading: connect IR readings with an upper bound"
    for name, sensors in sensor_lists.items():
        beyond = [i for i in sensors if i >= ir.shape[0]]
        if beyond:
            return f"{name} {beyond}: the ir input has only {ir.shape[0]} readings"
    return None


@block("ir_quantizer")
class IrQuantizer(Block):
    """Quantize IR readings to levels and number the pattern they make (the paper's 5^6).

    in  ir:     float[*] in [0, top]     raw readings, 0 far .. top touching (Khepera: 1023)
    out levels: int[n] in [0, levels-1]  one level per chosen sensor, monotone in ir
    out config: int in [0, levels^n-1]   sum(level_i * levels**i), a bijection on levels
    """

    class Params(BlockParams):
        sensors: list[SensorIndex] = Field(
            default_factory=lambda: list(FRONT), min_length=1, max_length=8,
            description="IR sensors quantized, in this order (level i weighs levels**i)",
        )  # fmt: skip
        levels: int = Field(5, ge=2, le=16, description="levels per sensor")
        edges: list[Annotated[int, Field(ge=1)]] | None = Field(
            None,
            description="levels-1 strictly increasing IR values, up to the top reading; a "
            "reading >= edges[k] is at least level k+1 (default: evenly spaced up to the "
            "top, 205/410/614/819 for 5 levels of a 0..1023 IR, i.e. 10 mm bands: level 4 "
            "within 10 mm, level 0 beyond 40 mm)",
        )

        @model_validator(mode="after")
        def _consistent(self):
            _check_sensors(self.sensors)
            if self.edges is not None:
                if len(self.edges) != self.levels - 1:
                    raise ValueError(f"edges needs levels-1 = {self.levels - 1} values")
                if any(b <= a for a, b in zip(self.edges[:-1], self.edges[1:], strict=True)):
                    raise ValueError(f"edges {self.edges} are not strictly increasing")
            return self

        @property
        def count(self) -> int:
            return len(self.sensors)

        @property
        def top_level(self) -> int:
            return self.levels - 1

        @property
        def top_config(self) -> int:
            return self.levels ** len(self.sensors) - 1

        def level_edges(self, top: float) -> list[int]:
            """The edges for readings from 0 to ``top``: as given, else evenly spaced."""
            if self.edges is not None:
                return list(self.edges)
            return [math.ceil(top * k / self.levels) for k in range(1, self.levels)]

    ir = In(IR)
    levels = Out(Vector("count", 0, "top_level", kind="int"))
    config = Out(Integer(0, "top_config"))

    def check_inputs(self, inputs):
        ir, edges = inputs["ir"], self.params.edges
        why = check_ir(ir, sensors=self.params.sensors)
        if why is None and edges is not None and ir.high is not None and edges[-1] > ir.high:
            why = f"edges {edges} go beyond the top reading {ir.high:g} of the ir input"
        return why

    def reset(self, rng):
        p = self.params
        top = self.inputs["ir"].high
        edges = p.level_edges(top)
        # level of every integer reading; a float reading x has the level of int(x)
        # because the edges are integers
        level_of = [sum(v >= e for e in edges) for v in range(math.floor(top) + 1)]
        self.tables = [
            (i, [level * p.levels**k for level in level_of]) for k, i in enumerate(p.sensors)
        ]
        self.rows: dict[int, np.ndarray] = {}  # config -> its (read-only) levels array

    def step(self, ir):
        v = ir.tolist()
        config = 0
        for i, table in self.tables:
            config += table[int(v[i])]
        row = self.rows.get(config)
        if row is None:
            row = self._levels(config)
        return row, config

    def _levels(self, config: int) -> np.ndarray:
        n, base = self.params.count, self.params.levels
        row = np.array([config // base**k % base for k in range(n)], dtype=np.int64)
        row.flags.writeable = False
        self.rows[config] = row
        return row


@block("hit_detector")
class HitDetector(Block):
    """A hit: a front IR reading above a near-contact threshold; its onset, strength, side.

    in  ir:       float[*] in [0, top]
    out hit:      bool                 some chosen sensor reads above threshold
    out onset:    bool                 hit now and not on the previous step
    out strength: float in [0, 1]      (max - threshold) / (top - threshold), 0 if no hit
    out side:     int in [-1, 1]       side of the strongest reading: +1 left, 0 front,
                                       -1 right; 0 if no hit
    """

    class Params(BlockParams):
        threshold: float = Field(
            900.0, ge=0,
            description="IR value above which a sensor is hit, below the top reading "
            "(900 of a Khepera's 1023: within about 6 mm)",
        )  # fmt: skip
        sensors: list[SensorIndex] = Field(
            default_factory=lambda: list(FRONT), min_length=1, max_length=8,
            description="IR sensors that can be hit",
        )  # fmt: skip
        sides: list[Annotated[int, Field(ge=-1, le=1)]] | None = Field(
            None,
            description="side of each sensor (+1 left, 0 front, -1 right); default for the "
            "six front sensors: 0,1 left, 2,3 front, 4,5 right",
        )

        @model_validator(mode="after")
        def _consistent(self):
            _check_sensors(self.sensors)
            if self.sides is not None and len(self.sides) != len(self.sensors):
                raise ValueError("sides needs one value per sensor")
            if self.sides is None and not set(self.sensors) <= set(FRONT):
                raise ValueError("give sides for sensors outside the front six")
            return self

        def sensor_sides(self) -> list[int]:
            if self.sides is not None:
                return list(self.sides)
            default = [1, 1, 0, 0, -1, -1]
            return [default[i] for i in self.sensors]

    ir = In(IR)
    hit = Out(Event())
    onset = Out(Event())
    strength = Out(Scalar(0, 1))
    side = Out(Integer(-1, 1))
    was_hit = State(Event(), doc="a hit on the previous step")

    def check_inputs(self, inputs):
        ir = inputs["ir"]
        why = check_ir(ir, sensors=self.params.sensors)
        if why is None and ir.high is not None and not self.params.threshold < ir.high:
            why = f"threshold {self.params.threshold:g} is not below the top reading {ir.high:g}"
        return why

    def reset(self, rng):
        p = self.params
        self.threshold = p.threshold
        self.scale = 1.0 / (self.inputs["ir"].high - p.threshold)
        self.sides = p.sensor_sides()
        n = len(p.sensors)
        contiguous = p.sensors == list(range(p.sensors[0], p.sensors[0] + n))
        self.window = slice(p.sensors[0], p.sensors[0] + n) if contiguous else None
        self.sensors = list(p.sensors)

    def step(self, ir):
        v = ir.tolist()
        values = v[self.window] if self.window is not None else [v[i] for i in self.sensors]
        top = max(values)
        if top > self.threshold:
            onset = not self.was_hit
            self.was_hit = True
            strength = min((top - self.threshold) * self.scale, 1.0)
            return True, onset, strength, self.sides[values.index(top)]
        self.was_hit = False
        return False, False, 0.0, 0
