"""Gymnasium spaces from port types.

Each port becomes one entry of a ``Dict`` observation space with the port's own bounds:
a float port a float32 ``Box`` (a scalar as shape ``(1,)``; an unbounded side spans
float32's finite range, so that samplers and Gymnasium's checker have a number), an int
port within 0..255 (the camera's row) a ``uint8`` ``Box``, another int port an ``int64``
``Box``, a bool port a ``MultiBinary``. The motors become one ``Box`` in [-1, 1] per motor,
in the order the robot file declares them, mapped linearly onto each motor's range (-1 the
lowest command, 1 the highest): the normalized action space Gymnasium's checker and
stable-baselines3 ask for.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from gymnasium import spaces

from appraisal_flow.core.ports import PortType


def _bound(value: Any, default: float) -> float:
    return default if value is None else float(value)


def port_space(t: PortType) -> spaces.Space:
    """The space of one port's values."""
    shape = tuple(t.shape) or (1,)
    if t.kind == "bool":
        return spaces.MultiBinary(list(shape))
    low, high = _bound(t.low, -np.inf), _bound(t.high, np.inf)
    if t.kind == "int":
        small = low >= 0 and high <= 255
        dtype = np.uint8 if small else np.int64
        info = np.iinfo(dtype)
        low, high = max(low, info.min), min(high, info.max)
        return spaces.Box(int(low), int(high), shape, dtype)
    widest = float(np.finfo(np.float32).max)
    return spaces.Box(max(low, -widest), min(high, widest), shape, np.float32)


def observation_space(ports: Mapping[str, PortType]) -> spaces.Dict:
    """A ``Dict`` space of these ports, keyed by their names, in their order."""
    return spaces.Dict({name: port_space(t) for name, t in ports.items()})


def action_space(motors: Mapping[str, PortType]) -> spaces.Box:
    """One ``Box`` in [-1, 1] per motor, in the motors' order (``motor_scales`` maps it)."""
    return spaces.Box(-1.0, 1.0, (len(motors),), np.float32)


def motor_scales(motors: Mapping[str, PortType]) -> list[tuple[str, float, float]]:
    """Each motor's name, lowest command and span: the action -1 is the lowest command,
    1 the highest."""
    for name, t in motors.items():
        if t.low is None or t.high is None:
            raise ValueError(f"motor {name!r} ({t.describe()}) has no range to scale onto")
    return [(name, float(t.low), float(t.high) - float(t.low)) for name, t in motors.items()]
