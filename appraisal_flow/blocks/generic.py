"""Generic signal blocks: sources, arithmetic, memory and probes, for any graph."""

from __future__ import annotations

import numpy as np
from pydantic import Field

from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Integer, Like, PortType, Scalar, Signal, Vector
from appraisal_flow.core.state import ResolvedState, State


@block("constant")
class Constant(Block):
    """A fixed value, scalar or vector.

    out out: float or float[n]   the value
    """

    class Params(BlockParams):
        value: float | list[float] = Field(0.0, description="the value (a list makes a vector)")

    out = Out(Signal())

    def resolve_outputs(self, inputs):
        """The value's own range travels with it, so a consumer's bounds check it."""
        value = self.params.value
        if isinstance(value, float):
            return {"out": Scalar(value, value)}
        low, high = (min(value), max(value)) if value else (None, None)
        return {"out": Vector(len(value), low, high)}

    def reset(self, rng):
        value = self.params.value
        self.value = value if isinstance(value, float) else np.array(value, dtype=np.float64)

    def step(self):
        return self.value


@block("noise")
class Noise(Block):
    """Gaussian noise from the block's own random stream (seeded by the run's seed).

    out out: float, or float[size]   mean + sd * a standard normal draw per entry
    """

    class Params(BlockParams):
        mean: float = Field(0.0, ge=-1e9, le=1e9, description="mean of the draws")
        sd: float = Field(1.0, ge=0, le=1e9, description="standard deviation of the draws")
        size: int | None = Field(None, ge=1, le=100_000, description="a vector of this length")

    out = Out(Signal())

    def resolve_outputs(self, inputs):
        size = self.params.size
        return {"out": Scalar() if size is None else Vector(size)}

    def reset(self, rng):
        self.rng = rng

    def step(self):
        p = self.params
        if p.size is None:
            return p.mean + p.sd * float(self.rng.standard_normal())
        return p.mean + p.sd * self.rng.standard_normal(p.size)


@block("gain")
class Gain(Block):
    """Multiply a signal by a constant.

    in  in:  float or float[n]
    out out: like in            k * in
    """

    class Params(BlockParams):
        k: float = Field(1.0, description="the factor")

    in_ = In(Signal())
    out = Out(Like("in"))

    def reset(self, rng):
        self.k = self.params.k

    def step(self, in_):
        return self.k * in_


@block("sum")
class Sum(Block):
    """Weighted sum of two signals of one shape.

    in  a, b: float or float[n]
    out out:  like a            wa * a + wb * b
    """

    class Params(BlockParams):
        wa: float = Field(1.0, description="weight of a")
        wb: float = Field(1.0, description="weight of b")

    a = In(Signal())
    b = In(Signal())
    out = Out(Like("a"))

    def check_inputs(self, inputs):
        if inputs["a"].shape != inputs["b"].shape:
            return f"a {inputs['a'].describe()} and b {inputs['b'].describe()} differ in shape"
        return None

    def reset(self, rng):
        self.wa, self.wb = self.params.wa, self.params.wb

    def step(self, a, b):
        return self.wa * a + self.wb * b


@block("largest")
class Largest(Block):
    """The largest entry of a vector, never below ``floor``: a vector's strongest part as one
    number (the most displeasing of several processes, say).

    in  in:  float[n]
    out out: float in [floor, max(floor, in's high)]   max(floor, max of in)
    """

    class Params(BlockParams):
        floor: float = Field(0.0, ge=-1e12, le=1e12, description="the least it gives")

    in_ = In(Vector(None))
    out = Out(Scalar())

    def resolve_outputs(self, inputs):
        floor, high = self.params.floor, inputs["in"].high
        return {"out": Scalar(floor, None if high is None else max(floor, high))}

    def reset(self, rng):
        self.floor = self.params.floor

    def step(self, in_):
        return max(float(in_.max()), self.floor) if in_.size else self.floor


@block("hold")
class Hold(Block):
    """Sample and hold: take the input when ``when`` is true, else keep the last sample.

    in  in:   float or float[n]
    in  when: bool              sample on this step (default: always)
    out out:  like in           the held sample (initial until the first sample)
    """

    class Params(BlockParams):
        initial: float = Field(0.0, description="output before the first sample")

    in_ = In(Signal())
    when = In(Event(), default=True)
    out = Out(Like("in"))
    held = State(Like("in"), initial="initial")

    def step(self, in_, when):
        if when:
            self.held = in_
        return self.held


@block("threshold")
class Threshold(Block):
    """True where the signal is above (or, with ``above: false``, below) a level.

    in  in:  float or float[n]
    out out: bool or bool[n]
    """

    class Params(BlockParams):
        level: float = Field(0.0, description="the level compared with")
        above: bool = Field(True, description="true: in > level; false: in < level")

    in_ = In(Signal())
    out = Out(Event())

    def resolve_outputs(self, inputs):
        shape = inputs["in"].shape
        return {"out": PortType("bool", shape)}

    def reset(self, rng):
        self.level, self.above = self.params.level, self.params.above

    def step(self, in_):
        result = in_ > self.level if self.above else in_ < self.level
        return bool(result) if isinstance(result, (bool, np.bool_)) else result


@block("probe")
class Probe(Block):
    """Keep the last ``depth`` values of a signal, to inspect from Python or a checkpoint.

    in in: float or float[n]
    """

    class Params(BlockParams):
        depth: int = Field(1000, ge=1, le=10_000_000, description="values kept")

    in_ = In(Signal())
    values = State(Signal(), doc="a ring of the last depth values")
    count = State(Integer(0, None), doc="values seen")

    def resolve_state(self, inputs):
        ring = PortType("float", (self.params.depth, *inputs["in"].shape))
        return {**super().resolve_state(inputs), "values": ResolvedState(ring)}

    def step(self, in_):
        self.values[self.count % self.params.depth] = in_
        self.count += 1

    def history(self) -> np.ndarray:
        """The kept values, oldest first."""
        n, depth = self.count, self.params.depth
        if n <= depth:
            return self.values[:n].copy()
        return np.roll(self.values, -(n % depth), axis=0)
