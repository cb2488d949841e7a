"""Figure 3's claims, measured per member of an exp1 sweep.

The paper's Figure 3 says three things of the first model's hits: (a) obstacles at the
sides are learned before front and corner ones, (b) the curve falls in three plateaux,
(c) then slowly approaches zero (and never reaches it). Each is measured here per member,
by a method stated in the sweep file's ``claims`` section (checked where the sweep file is
read: an unknown method or key is an error at its line):

    claims:
      changepoint: piecewise-constant   # the only method: least squares, a penalty per change
      penalty: 3.0

Beside them, two measures of the paper's failures: the step from which the robot is
pinned for good (every later window fully stuck, with no hit) and the share of steps it
moves along a wall on one side (the non-uniform signal's "follows the walls").
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

CHANGEPOINT_METHODS = ("piecewise-constant",)


class Claims(BaseModel):
    """A sweep file's ``claims`` section: how Figure 3's claims are measured."""

    model_config = ConfigDict(extra="forbid")

    changepoint: Literal["piecewise-constant"] = Field(
        "piecewise-constant",
        description="how plateaux are found in the hits per window: a least-squares fit of "
        "constant segments, each change costing penalty * noise variance * log(windows)",
    )
    penalty: float = Field(3.0, gt=0, le=1000, description="the cost of one more plateau")
    min_windows: int = Field(3, ge=1, le=1000, description="the shortest plateau, in windows")
    tail: float = Field(
        0.3, gt=0, lt=1, description="the share of the run, at its end, whose slope is the tail's"
    )
    near_zero: float = Field(
        0.1, ge=0, le=1, description="last block's share of the first that is near zero"
    )
    wall_mm: float = Field(
        30.0, gt=0, le=500, description="a wall this near the body's edge is followed"
    )
