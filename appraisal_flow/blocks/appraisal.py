"""The appraisal sequence of the second model: emotional processes and Scherer's checks.

The paper: "We define two different processes: cognition and emotional processes. Each
process is parallel and independent. Each emotion process is defined by an appraisal
sequence". Here the processes are the entries of one stimulus vector, and each stimulus
evaluation check (SEC) is one block, vectorised over the processes, in the order the data
flows: ``emotional_processes`` -> ``novelty`` -> ``pleasantness`` -> ``goal_significance``
-> ``coping``. ``graphs/parts/sec.yaml`` wires the four checks as one subgraph.

Port types carry the checks' meanings: a stimulus in [0, 1], novelty and pleasantness
(valences) in [-1, 1], significance in [0, 1], coping in [-1, 1]; every vector names its
entries by process.
"""

from __future__ import annotations

from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Integer, PortType, Signal, Vector
from appraisal_flow.core.state import ResolvedState, State

SIDES = ("front", "left", "right", "behind")  # the paper's four body representations
Valence = Annotated[float, Field(ge=-1, le=1)]
Unit = Annotated[float, Field(ge=0, le=1)]


class Process(BaseModel):
    """One emotional process: where its stimulus comes from, the body side it is felt on,
    its internal tendency and its novelty threshold."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    name: str = Field(pattern=r"^[A-Za-z_][A-Za-z0-9_]*$")
    source: Literal["ir", "colour", "danger", "movement"] = Field(
        description="ir: the nearest of some IR sensors; colour: a colour class's density "
        "(one process per class); danger: the supervisor's signal; movement: how far the "
        "robot moved short of what its wheels were commanded"
    )
    sensors: list[str] = Field(
        default_factory=list, description="ir: the robot file's groups or sensor names"
    )
    classes: list[str] | Literal["all"] = Field(
        "all", description="colour: the classes it covers (one process each), or all"
    )
    side: Literal["front", "left", "right", "behind", "position"] = Field(
        "front", description="body side; position: a colour class's side by where it is seen"
    )
    tendency: Valence = Field(
        0.0,
        description="internal tendency: -1 an increase displeases, +1 it pleases, 0 neutral",
    )
    threshold: float = Field(0.1, ge=0, le=1, description="smallest novelty that counts")
    memory: int = Field(
        16, ge=1, le=100_000, description="steps a lasting change stays novel (habituation)"
    )
    teaches: bool = Field(
        False, description="the schematic level learns from this process's displeasure"
    )
    band: tuple[Unit, Unit] = Field(
        (0.0, 1.0),
        description="the part of the source's range felt: [low, high] rescaled to [0, 1] "
        "(ir with band [0.6, 1]: only what is near)",
    )

    @model_validator(mode="after")
    def _band(self):
        if self.band[0] >= self.band[1]:
            raise ValueError(f"band [{self.band[0]}, {self.band[1]}] is empty")
        return self


@block("emotional_processes")
class EmotionalProcesses(Block):
    """The stimulus of every emotional process, with its body side, tendency and threshold.

    in  ir:         float[s] in [0, top]   named IR readings (khepera_ir)
    in  density:    float[c] in [0, 1]     colour class densities (colour_features)
    in  position:   float[c] in [-1, 1]    their mean positions
    in  danger:     bool                   the supervisor's danger signal
    in  encoders:   float[2]               what the wheel encoders counted last step (mm)
    in  commanded:  float[2]               wheel travel the motors were commanded (mm)
    out stimulus:   float[p] in [0, 1]     one entry per process, named by process
    out side:       int[p] in [0, 3]       body side of each (front, left, right, behind)
    out tendency:   float[p] in [-1, 1]
    out threshold:  float[p] in [0, 1]
    out memory:     int[p] >= 1            steps each remembers (novelty's habituation)
    out teaches:    bool[p]                whose displeasure the schematic level learns from
                                           (the paper: the danger signal and the movement)

    The paper's processes: IR proximity per body side, the camera's colour features, the
    danger signal, and "an internal appraisal (evaluation of the movement based on the
    motor commands)": the movement stimulus is 1 - counted / commanded, the encoders' count
    (both wheels) short of the commanded travel, so a plate the IR cannot see is felt when
    the robot pushes against it. It reads what a Khepera can know: its wheel encoders
    (robot file ``encoders``, with their noise and ticks), not the simulator's pose. Of the
    two readings of "stuck" from encoders, this one compares command with count: the
    encoders measure the wheels' actual rotation, and a wheel held by a plate turns less
    than it is driven (the Khepera's small motors stall; integrating the counts into a
    pose and comparing it with the commanded pose says the same a step later, with the
    odometry's drift added). A slipping wheel would count as moving: a Khepera cannot feel
    that, nor does this process. While the wheels are commanded less than ``still`` the
    movement says nothing new and its last appraisal holds: a robot that stopped in front
    of a plate it could not push still feels blocked.
    """

    class Params(BlockParams):
        processes: list[Process] = Field(
            min_length=1,
            max_length=256,
            description="the process table: {name, source, sensors | classes, side, "
            "tendency, threshold}",
        )
        position_front: float = Field(
            0.33, ge=0, le=1, description="side 'position': |position| below this is front"
        )
        still: float = Field(
            0.5,
            ge=0,
            le=1000,
            description="commanded wheel travel (mm, both wheels) below "
            "which the movement is not judged (its last appraisal holds)",
        )

    ir = In(Vector(None, 0, None), default=np.zeros(0))
    density = In(Vector(None, 0, 1), default=np.zeros(0))
    position = In(Vector(None, -1, 1), default=np.zeros(0))
    danger = In(Event(), default=False)
    encoders = In(Vector(2), default=np.zeros(2))
    commanded = In(Vector(2), default=np.zeros(2))
    stimulus = Out(Vector(None, 0, 1))
    side = Out(Vector(None, 0, 3, kind="int"))
    tendency = Out(Vector(None, -1, 1))
    threshold = Out(Vector(None, 0, 1))
    memory = Out(Vector(None, 1, None, kind="int"))
    teaches = Out(Vector(None, kind="bool"))
    stuck = State(PortType("float", (), 0, 1), doc="the last movement appraisal, in [0, 1]")

    def expand(self, inputs: dict[str, PortType]) -> list[tuple[Process, str | None]]:
        """The process table with colour entries expanded, one per class: (entry, class)."""
        classes = list(inputs["density"].fields or ())
        out: list[tuple[Process, str | None]] = []
        for p in self.params.processes:
            if p.source == "colour":
                chosen = classes if p.classes == "all" else p.classes
                out += [(p, c) for c in chosen]
            else:
                out.append((p, None))
        return out

    def names(self, inputs: dict[str, PortType]) -> tuple[str, ...]:
        return tuple(p.name if c is None else f"{p.name}_{c}" for p, c in self.expand(inputs))

    def resolve_outputs(self, inputs):
        names = self.names(inputs)
        n = len(names)
        return {
            "stimulus": Vector(n, 0, 1, fields=names),
            "side": Vector(n, 0, 3, kind="int", fields=names),
            "tendency": Vector(n, -1, 1, fields=names),
            "threshold": Vector(n, 0, 1, fields=names),
            "memory": Vector(n, 1, max(p.memory for p, _ in self.expand(inputs)), "int", names),
            "teaches": Vector(n, kind="bool", fields=names),
        }

    def check_inputs(self, inputs):
        sensors = list(inputs["ir"].fields or ())
        classes = list(inputs["density"].fields or ())
        for i, p in enumerate(self.params.processes):
            where = ("processes", i)
            if p.source == "ir":
                if not p.sensors:
                    return (*where, "sensors"), f"process {p.name!r} names no IR sensor"
                picked = inputs["ir"].select(p.sensors) if sensors else "connect ir"
                if isinstance(picked, str):
                    return (*where, "sensors"), f"process {p.name!r}: {picked}"
            if p.source == "colour" and p.classes != "all":
                unknown = [c for c in p.classes if c not in classes]
                if unknown:
                    return (*where, "classes"), (
                        f"process {p.name!r}: no colour class {unknown[0]!r} "
                        f"(classes: {', '.join(classes) or 'none: connect density'})"
                    )
            if p.side == "position" and p.source != "colour":
                return (*where, "side"), f"process {p.name!r}: only colour takes side position"
        names = self.names(inputs)
        if len(set(names)) != len(names):
            twice = sorted({n for n in names if names.count(n) > 1})
            return ("processes",), f"process names repeat: {', '.join(twice)}"
        return None

    def reset(self, rng):
        inputs = self.inputs
        classes = list(inputs["density"].fields or ())
        expanded = self.expand(inputs)
        self.scale = 1.0 / (inputs["ir"].high or 1.0)
        # what each process reads, as a place in one list of what was read this step: the
        # nearest reading of each IR process, the colour densities, danger, the movement
        ir = [k for k, (p, _) in enumerate(expanded) if p.source == "ir"]
        picked = [inputs["ir"].select(expanded[k][0].sensors) for k in ir]
        self.ir_index = np.array([i for indices in picked for i in indices])
        self.ir_groups = np.cumsum([0] + [len(indices) for indices in picked])[:-1]
        read = [("ir", k) for k in ir] + [("colour", c) for c in classes]
        read += [("danger", None), ("movement", None)]
        self.gather = [
            read.index((p.source, k if p.source == "ir" else c))
            for k, (p, c) in enumerate(expanded)
        ]
        self.bands = [
            (k, p.band[0], 1.0 / (p.band[1] - p.band[0]))
            for k, (p, _) in enumerate(expanded)
            if p.band != (0.0, 1.0)
        ]
        self.fixed_side = np.array([_side(p.side) for p, _ in expanded])
        by_position = [k for k, (p, _) in enumerate(expanded) if p.side == "position"]
        self.by_position = _at(by_position)
        self.position_index = np.array([classes.index(expanded[k][1]) for k in by_position], int)
        self.tendencies = np.array([p.tendency for p, _ in expanded])
        self.thresholds = np.array([p.threshold for p, _ in expanded])
        self.memories = np.array([p.memory for p, _ in expanded], dtype=np.int64)
        self.teachers = np.array([p.teaches for p, _ in expanded], dtype=bool)
        self.front, self.still = self.params.position_front, max(self.params.still, 1e-9)

    def step(self, ir, density, position, danger, encoders, commanded):
        wanted = abs(commanded[0]) + abs(commanded[1])
        if wanted > self.still:
            moved = abs(encoders[0]) + abs(encoders[1])
            self.stuck = min(max(1.0 - moved / wanted, 0.0), 1.0)
        read = []
        if len(self.ir_index):  # the nearest of each IR process's sensors
            nearest = np.maximum.reduceat(ir[self.ir_index], self.ir_groups) * self.scale
            read = np.minimum(nearest, 1.0).tolist()
        read += density.tolist()  # then a few dozen values: plain Python from here
        read += (1.0 if danger else 0.0, self.stuck)
        stimulus = [read[i] for i in self.gather]
        for k, low, band in self.bands:  # the part of the range felt, rescaled to [0, 1]
            stimulus[k] = min(max((stimulus[k] - low) * band, 0.0), 1.0)
        side = self.fixed_side
        if len(self.position_index):  # left of the front band 1, right of it 2, else front (0)
            seen, front = position[self.position_index], self.front  # a few: plain Python
            side = self.fixed_side.copy()
            side[self.by_position] = [
                1 if v < -front else 2 if v > front else 0 for v in seen.tolist()
            ]
        return (
            np.array(stimulus),
            side,
            self.tendencies,
            self.thresholds,
            self.memories,
            self.teachers,
        )


def _at(slots: list[int]) -> slice | np.ndarray:
    """Where these entries are in a vector: a slice when they follow each other."""
    if slots and slots == list(range(slots[0], slots[-1] + 1)):
        return slice(slots[0], slots[-1] + 1)
    return np.array(slots, int)


def _side(side: str) -> int:
    return SIDES.index(side) if side in SIDES else 0


@block("novelty")
class Novelty(Block):
    """Scherer's novelty check: how far each stimulus departs from the recent ones.

    in  stimulus:  float[n]             one value per process
    in  threshold: float or float[n]    smallest departure that counts (default 0.1)
    in  memory:    int or int[n]        how many of the last stimuli each process compares
                                        with (default: all the stack holds)
    out novelty:   float[n] in [-1, 1]  stimulus - mean of its remembered stimuli where that
                                        departs by more than the threshold, else 0 (clipped)

    The paper: "Novelty compares the difference between a stimulus and a stack which
    contains previous stimuli (if difference > threshold, return novelty, else return 0)".
    The stack holds the last ``depth`` stimuli; each process remembers the last ``memory``
    of them, which is how long a lasting change stays novel (its habituation: an approaching
    wall is news for a moment, a signal that goes on is news for longer). On the first step
    the stimulus is its own reference (no novelty). The stack keeps running totals, so a
    step costs the same whatever the depth.
    """

    class Params(BlockParams):
        depth: int = Field(16, ge=1, le=100_000, description="stimuli kept on the stack")

    stimulus = In(Vector(None))
    threshold = In(Signal(), default=0.1)
    memory = In(PortType("int", None, 1, None), default=100_000)
    novelty = Out(Vector(None, -1, 1))
    totals = State(Signal(), doc="running totals of the stimuli, the last depth + 1, a ring")
    filled = State(Integer(0, None), doc="stimuli on the stack")
    head = State(Integer(0, None), doc="where the newest total is")

    def resolve_outputs(self, inputs):
        t = inputs["stimulus"]
        return {"novelty": PortType("float", t.shape, -1, 1, fields=t.fields)}

    def resolve_state(self, inputs):
        shape = inputs["stimulus"].shape
        return {
            **super().resolve_state(inputs),
            "totals": ResolvedState(PortType("float", (self.params.depth + 1, *shape))),
        }

    def reset(self, rng):
        t = self.inputs["stimulus"]
        inside = t.low is not None and t.high is not None and t.high - t.low <= 1
        self.clip = not inside  # a departure from [0, 1] values needs no clipping
        self.columns = np.arange(int(np.prod(t.shape)))
        self.ring = self.params.depth + 1

    def step(self, stimulus, threshold, memory):
        ring, head = self.ring, self.head
        total = self.totals[head]
        if self.filled:
            if isinstance(memory, int):  # one memory for all: one row of the ring
                count = min(memory, self.filled)
                past = self.totals[(head - count) % ring]
            else:  # per process; filled <= depth
                count = np.minimum(memory, self.filled)
                past = self.totals[(head - count) % ring, self.columns]
            departure = stimulus - (total - past) / count
            novelty = np.where(np.abs(departure) > threshold, departure, 0.0)
            if self.clip:
                novelty = np.minimum(np.maximum(novelty, -1.0), 1.0)
        else:
            novelty = np.zeros(stimulus.shape)
        self.head = (head + 1) % ring
        self.totals[self.head] = total + stimulus
        self.filled = min(self.filled + 1, ring - 1)
        return novelty


@block("pleasantness")
class Pleasantness(Block):
    """Scherer's intrinsic pleasantness: novelty against each process's internal tendency.

    in  novelty:      float[n] in [-1, 1]
    in  tendency:     float[n] in [-1, 1]   -1: an increase displeases, +1: it pleases
    out pleasantness: float[n] in [-1, 1]   -1 disagreeable, 0, or +1 pleasant:
                                            sign(novelty * tendency) beyond the dead band

    The paper: "Pleasantness compares novelty result with an internal tendency, return -1
    (disagreeable), 0 or 1 (pleasantness)".
    """

    class Params(BlockParams):
        dead_band: float = Field(
            0.0, ge=0, le=1, description="|novelty * tendency| at or below this gives 0"
        )

    novelty = In(Vector(None, -1, 1))
    tendency = In(Signal(), default=-1.0)
    pleasantness = Out(Vector(None, -1, 1))

    def resolve_outputs(self, inputs):
        t = inputs["novelty"]
        return {"pleasantness": PortType("float", t.shape, -1, 1, fields=t.fields)}

    def check_inputs(self, inputs):
        novelty, tendency = inputs["novelty"], inputs.get("tendency")
        if tendency is not None and tendency.shape and tendency.shape != novelty.shape:
            return (
                "tendency",
                f"tendency {tendency.describe()} does not fit novelty {novelty.describe()}: "
                "one tendency per process, or one for all",
            )
        return None

    def reset(self, rng):
        self.dead_band = self.params.dead_band

    def step(self, novelty, tendency):
        band = self.dead_band
        return np.array(
            [1.0 if f > band else -1.0 if f < -band else 0.0 for f in (novelty * tendency).tolist()]
        )


@block("goal_significance")
class GoalSignificance(Block):
    """Scherer's goal significance: how much each process matters to the goal pursued now.

    in  pleasantness: float[n] in [-1, 1]
    in  goal:         int in [0, goals-1]   the current goal (from goal focus, delayed)
    in  side:         int[n] in [0, 3]      each process's body side (default: none)
    in  expected:     float[4: front, left, right, behind]   the goal's expected body
                                            representation (from goal focus, delayed;
                                            default: none, every process may matter)
    out significance: float[n] in [0, 1]    |pleasantness| * relevance[goal, process],
                                            0 for a process the goal does not need

    The paper: "Goal significance accords behavior significance at previous pleasantness,
    return (if significance > 0 make behavior associate with this process)". Our reading,
    in two parts. What matters to a goal comes from its body pattern: "each goal is defined
    by a value in the body representation", and a goal needs free the sides it expects no
    pressure on (at most ``free``). A process felt on a side the goal expects pressure on
    (turning left expects the obstacle ahead and a little on the right) does not matter to
    it and gives 0, however it displeases; with ``side`` and ``expected`` unconnected every
    process may matter. How much a process that may matter does matter is learned, the
    paper's "associate": a table of relevance, goals x processes, in the block's declared
    state; each step the current goal's row moves towards 1 for the processes that are
    significant now and relaxes towards ``base`` for the others.
    """

    class Params(BlockParams):
        goals: int = Field(5, ge=1, le=64, description="number of goals")
        base: float = Field(0.5, ge=0, le=1, description="relevance before any association")
        rate: float = Field(0.05, ge=0, le=1, description="association learning rate")
        relax: float = Field(0.001, ge=0, le=1, description="relaxation towards base per step")
        free: float = Field(
            0.1, ge=0, lt=1, description="expected pressure at or below which a side is needed free"
        )

        @property
        def last_goal(self) -> int:
            return self.goals - 1

    pleasantness = In(Vector(None, -1, 1))
    goal = In(Integer(0, "last_goal"), default=0)
    side = In(Vector(None, 0, 3, kind="int"), default=np.zeros(0, np.int64))
    expected = In(Vector(None, 0, 1), default=np.zeros(0))
    significance = Out(Vector(None, 0, 1))
    relevance = State(Signal(), doc="goals x processes, learned")

    def check_inputs(self, inputs):
        side, expected = inputs["side"].shape != (0,), inputs["expected"].shape != (0,)
        if side != expected:
            return "connect side and expected together (what the goal needs free, by side)"
        if side and inputs["side"].shape != inputs["pleasantness"].shape:
            return ("side", "one side per process: side and pleasantness differ in shape")
        if expected and inputs["expected"].shape != (len(SIDES),):
            return ("expected", f"expected is a body pattern of {len(SIDES)} sides: {SIDES}")
        return None

    def resolve_outputs(self, inputs):
        t = inputs["pleasantness"]
        return {"significance": PortType("float", t.shape, 0, 1, fields=t.fields)}

    def resolve_state(self, inputs):
        shape = (self.params.goals, *inputs["pleasantness"].shape)
        return {"relevance": ResolvedState(PortType("float", shape, 0, 1), self.params.base)}

    def reset(self, rng):
        p = self.params
        self.base, self.rate, self.relax, self.free = p.base, p.rate, p.relax, p.free

    def step(self, pleasantness, goal, side, expected):
        row = self.relevance[goal].tolist()
        significance = [abs(p) * w for p, w in zip(pleasantness.tolist(), row)]
        if len(expected):  # only what the goal needs free matters to it
            needed = [e <= self.free for e in expected.tolist()]
            significance = [s if needed[k] else 0.0 for s, k in zip(significance, side.tolist())]
        rate, relax, base = self.rate, self.relax, self.base
        self.relevance[goal] = [
            w + rate * (1.0 - w) if s > 0 else w + relax * (base - w)
            for s, w in zip(significance, row)
        ]
        return np.array(significance)


@block("coping")
class Coping(Block):
    """Scherer's coping potential: can the robot still react to what displeases it?

    in  significance: float[n] in [0, 1]
    in  pleasantness: float[n] in [-1, 1]
    out coping:       float[n] in [-1, 1]   0 nothing to cope with; +1 coping (possible to
                                            react); -1 past the threshold (cannot react)

    The paper: "if significance > 0 and pleasantness < 0, start a counting (if value >
    threshold, return negative coping (impossible to react), else return positive coping
    (possible to react)). Stop and reset counting if there are a change in significance
    dimension or pleasantness dimension." A change is significance becoming or ceasing to
    be > 0, or pleasantness changing its value (-1, 0, +1).
    """

    class Params(BlockParams):
        threshold: int = Field(
            10, ge=0, le=1_000_000, description="steps counted before coping turns negative"
        )

    significance = In(Vector(None, 0, 1))
    pleasantness = In(Vector(None, -1, 1))
    coping = Out(Vector(None, -1, 1))
    count = State(Signal(), doc="steps of significant displeasure, per process")
    was_significant = State(Signal(), doc="significance > 0 on the last step")
    was_pleasantness = State(Signal(), doc="pleasantness on the last step")

    def resolve_outputs(self, inputs):
        t = inputs["significance"]
        return {"coping": PortType("float", t.shape, -1, 1, fields=t.fields)}

    def resolve_state(self, inputs):
        shape = inputs["significance"].shape
        return {
            "count": ResolvedState(PortType("int", shape, 0, None)),
            "was_significant": ResolvedState(PortType("bool", shape)),
            "was_pleasantness": ResolvedState(PortType("float", shape, -1, 1)),
        }

    def reset(self, rng):
        self.threshold = self.params.threshold

    def step(self, significance, pleasantness):
        sig, pleas = significance.tolist(), pleasantness.tolist()
        if True in [s > 0 and p < 0 for s, p in zip(sig, pleas)]:
            counts, coping = [], []
            for s, p, count, ws, wp in zip(
                sig,
                pleas,
                self.count.tolist(),
                self.was_significant.tolist(),
                self.was_pleasantness.tolist(),
            ):
                if s > 0 and p < 0:
                    count = 1 if (not ws or p != wp) else count + 1
                    coping.append(-1.0 if count > self.threshold else 1.0)
                else:
                    count = 0
                    coping.append(0.0)
                counts.append(count)
            self.count, coping = np.array(counts, dtype=np.int64), np.array(coping)
        else:  # nothing significant displeases: the usual step, no counting
            self.count, coping = np.zeros(len(sig), dtype=np.int64), np.zeros(len(sig))
        self.was_significant = significance > 0
        self.was_pleasantness = pleasantness.astype(np.float64)
        return coping
