"""A user's own block, outside appraisal_flow: graphs name it ``type: "my_blocks:Leaky"``."""

import numpy as np
from pydantic import Field

from appraisal_flow.core.block import Block, BlockParams, In, Out
from appraisal_flow.core.ports import PortType, Signal


class Leaky(Block):
    """Leaky integrator: y <- (1 - leak) * y + x, so old input fades at rate ``leak``.

    in  in:  float or float[n]
    out out: float or float[n]   the integrated signal (unbounded: it grows past in's range)
    """

    class Params(BlockParams):
        leak: float = Field(0.1, ge=0, le=1, description="fraction of y forgotten per step")

    in_ = In(Signal())
    out = Out(Signal())

    def resolve_outputs(self, inputs):
        return {"out": PortType("float", inputs["in"].shape)}  # in's shape, not its bounds

    def reset(self, rng):
        shape = self.inputs["in"].shape
        self.y = np.zeros(shape) if shape else 0.0

    def step(self, x):
        self.y = (1.0 - self.params.leak) * self.y + x  # a new array: never in place
        return self.y

    def state_dict(self):
        return {"y": np.asarray(self.y, dtype=np.float64)}

    def load_state(self, state):
        self.y = state["y"].copy() if state["y"].shape else float(state["y"])
