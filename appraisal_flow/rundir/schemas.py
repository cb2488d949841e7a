"""What a run's and a sweep's JSON files hold (run.json, sweep.json, member.json), as
pydantic models: known keys typed, other keys kept as they are."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field

from appraisal_flow.core.defaults import MAX_STEPS
from appraisal_flow.core.yamlio import MAX_INT

Whole = Annotated[int, Field(strict=True, ge=0, le=MAX_INT)]
Count = Annotated[int, Field(strict=True, ge=1, le=MAX_STEPS)]
Real = Annotated[float, Field(strict=True, allow_inf_nan=False, ge=0)]
Text = Annotated[str, Field(strict=True)]
Name = Annotated[str, Field(strict=True, pattern=r"^[A-Za-z0-9_=,+-][A-Za-z0-9._=,+-]{0,254}$")]


class _Model(BaseModel):
    """A JSON file's content: known keys typed, other keys kept as they are."""

    model_config = ConfigDict(extra="allow")

    def plain(self) -> dict[str, Any]:
        """The content as JSON data again, as it was written (only the keys it had)."""
        return self.model_dump(exclude_unset=True)


class ColumnInfo(_Model):
    of: Text
    agg: Text = "sum"
    label: Text | None = None
    unit: Text | None = None
    names: list[Text] | None = None


class EventInfo(_Model):
    of: Text
    label: Text = ""


class PlotInfo(_Model):
    kind: Text = "window"
    columns: list[Text] = []
    events: list[EventInfo] = []


class MetricsInfo(_Model):
    """What a run keeps of its resolved metrics (``reports.metrics.column_info``)."""

    window: Count = 1000
    columns: dict[Text, ColumnInfo] = {}
    plots: dict[Text, PlotInfo] = {}
    summary: list[Text] = []
    obstacle_radius: Real | None = None  # m: what obstacles_near counts within
    obstacles_uniform: Real | None = None  # the same count over the free floor


class LabelsInfo(_Model):
    low: Annotated[int, Field(strict=True, ge=-MAX_INT - 1, le=MAX_INT)] = 0
    labels: list[Text] = []


class Resumed(_Model):
    from_step: Whole
    at: Text = ""


class Shadow(_Model):
    """A model stepped beside the driver on the same readings, recorded but not driving."""

    graph: Text  # the model's graph, by name
    left: Text  # the endpoints whose values would have driven the motors
    right: Text


class Driver(_Model):
    """Who drove the robot when the graph's own blocks did not: a person (``drive``) or a
    learning agent, through a ``commands`` block whose outputs are ``left`` and ``right``."""

    kind: Literal["person", "agent"]
    view: Literal["robot", "map"] | None = None  # a person's: the robot's senses, or the map too
    left: Text = "driver.left"
    right: Text = "driver.right"
    shadow: Shadow | None = None


class RunInfo(_Model):
    """run.json. Every key is optional (a sweep member that never started has a few);
    ``resume_run`` asks for the ones it needs."""

    graph: Text | None = None
    graph_hash: Text | None = None
    graph_file: Text | None = None
    world: Text | None = None
    robot: Text | None = None
    seed: Whole | None = None
    overrides: dict[Text, Any] = {}
    robot_set: dict[Text, Any] = {}  # robot file keys a sweep variant set (robot names the file)
    record: list[Text] = []
    steps: Count | None = None
    checkpoint_every: Count | None = None
    dt: Annotated[float, Field(strict=True, gt=0, le=10)] | None = None
    started: Text | None = None
    versions: dict[Text, Text] = {}
    identity: dict[Text, Text] | None = None
    status: Literal["running", "completed", "interrupted", "failed"] | None = None
    pid: Annotated[int, Field(strict=True, ge=1, le=2**31 - 1)] | None = None
    host: Text | None = None
    heartbeat: Real | None = None
    steps_done: Whole | None = None
    wall_time_s: Real | None = None
    steps_per_s: Real | None = None
    error: Text | None = None
    resumed: list[Resumed] = []
    metrics: MetricsInfo | None = None
    labels: dict[Text, LabelsInfo] = {}
    trace_ports: dict[Text, list[Text]] = {}
    driver: Driver | None = None  # absent: the graph drove


class Member(_Model):
    """member.json, and one entry of sweep.json's members."""

    id: Name
    variant: Text
    overrides: dict[Text, Any] = {}
    seed: Whole
    robot_set: dict[Text, Any] = {}


class SweepInfo(_Model):
    """sweep.json: the sweep definition and its members."""

    members: list[Member] = []
    reference: Text | None = None
    steps: Count | None = None
