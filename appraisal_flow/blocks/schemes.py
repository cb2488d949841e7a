"""The schematic level of the second model: schemes learned from displeasure, matched every step.

The paper: "learning occurs each time the mean state contains a strong displeasure value.
This produces a new scheme containing the newer stimulus as a sensory input. The process
then waits to observe which goal is associated to this stimulus and check whether this goal
allows to come back to a normal state. If this normal state is reached within a small
amount of time, the representation is associated to the scheme, otherwise, the scheme is
destroyed." And: "we used schemes relying on a body representation rather than control.
This way, when a robot faces an obstacle, it associates the presence of an object to the
creation of a pattern representing its body, that is, it creates a illusion of the object
in front of its sensors, so that it can always avoid the obstacle".

One block holds the store (a record list in its declared state) and does both: matching
every kept scheme against the colour features, and the learning rule. A scheme's sensory
pattern is what became visible (the positive novelty of the colour features) just before
the displeasure: the newest novel stimulus, as the paper has it, or (``pick: strongest``)
the most novel of the recent ones, since the newest is sometimes the floor coming back into
view as the robot turns away after a contact. Built from the raw features at the
displeasure instead (``source: raw``, the naive reading), a scheme also learns the street's
grey, the first trap the design page describes (docs/design.md). Extinction (``fade``) is
what keeps either kind from turning the floor into an obstacle: a scheme the floor matches
matches without displeasure, and fades.
"""

from __future__ import annotations

from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from appraisal_flow.blocks.appraisal import SIDES
from appraisal_flow.core.block import Block, BlockParams, In, Out, block
from appraisal_flow.core.ports import Event, Integer, PortType, Vector
from appraisal_flow.core.state import Records, ResolvedState, State, StateType


@block("schemes")
class Schemes(Block):
    """Learns schemes (a sensory pattern with a body pattern and a goal) and matches them.

    in  features:    float[c] in [0, 1]    the colour features now (density per class)
    in  position:    float[c] in [-1, 1]   their mean positions in the row (default: none)
    in  novelty:     float[c] in [-1, 1]   their novelty (what changed)
    in  body:        float[4: front, left, right, behind]   the body representation
    in  goal:        int in [0, goals-1]   the goal in focus
    in  displeasure: bool                  the internal state turned strongly displeased
    in  normal:      bool                  the internal state is normal again
    in  pleasantness: float[p] in [-1, 1]  each emotional process's pleasantness now
    in  teaches:     bool[p]               the processes the schematic level learns from
                                           (default: none marked: any displeasure teaches)
    out pattern:     float[4: front, left, right, behind]   the illusion: the body pattern
                                           of the schemes that match now, or matched within
                                           the last hold steps (acts_on: body)
    out suggest:     int in [-1, goals-1]  the goal of the best match (acts_on: goal), or -1
    out where:       float in [-1, 1]      where the best match's colours are in the row now
                                           (-1 left edge .. 1 right edge; 0 without a match)
    out matched, created, kept, destroyed, extinct: bool   what happened this step
    out count:       int in [0, capacity]  schemes kept

    Learning starts only when a teaching process is displeased at the moment of strong
    displeasure. The paper: "The avoidance of obstacles which are not perceived occurs at
    the schematic level ... This change is a consequence of either a danger signal, or an
    internal appraisal (evaluation of the movement based on the motor commands)": what the
    IR sees is avoided at the sensory-motor level and needs no scheme. Matching: a scheme
    matches when the features now cover at least ``match`` of its pattern (the sum of
    min(feature, pattern) over the sum of the pattern), so colours that were not part of
    the pattern (the street) do not matter. Learning: on strong displeasure a tentative
    scheme takes the newest novel stimulus seen within ``recent`` steps (``pick:
    strongest``: the strongest of them; raw: the features now) and the body representation; if
    normal comes back within ``window`` steps it is kept with the goal in focus then (merged
    into a kept one whose pattern is as similar as ``merge``), otherwise destroyed.
    Extinction: each step a kept scheme matches without displeasure it loses ``fade`` of
    its strength, displeasure while it matches gives back ``reinforce``; at
    ``extinct_below`` it is dropped, as is the weakest when a new one finds the store full.
    Ground: every ``ground_window`` steps a scheme that matched more than ``ground`` of
    them is dropped too; reinforced by every displeasure it sees, a scheme of the floor
    would not fade where the robot is displeased all the time (a corner).
    An illusion lasts ``hold`` steps after its colours leave the view: the camera sees only
    ahead, so a turn that ends when the colour is out of sight can leave a side of the body
    on the object.

    Position: a scheme holds where its colours were seen when it was learned (their mean
    position in the row, weighted by the pattern), and its illusion is written where the
    matched colours are now, the object put where it is seen: beyond ``front`` to the left
    (or right) of the row's centre, the pattern's strongest pressure goes on the left (or
    right) side of the body and none on the other, so goal decision turns away from the
    colour; ahead, the pattern is written as it was learned. Without ``position``
    connected every illusion is written as learned.
    """

    class Params(BlockParams):
        source: Literal["novelty", "raw"] = Field(
            "novelty",
            description="a pattern is what became visible last (novelty) or all that is seen "
            "at the displeasure (raw)",
        )
        acts_on: Literal["body", "goal"] = Field(
            "body", description="a match writes the body representation, or suggests its goal"
        )
        match: float = Field(0.6, gt=0, le=1, description="share of a pattern that must be seen")
        window: int = Field(150, ge=1, le=10_000_000, description="steps for normal to return")
        body_of: Literal["waiting", "displeasure"] = Field(
            "waiting",
            description="the body pattern a scheme keeps: the most of each side while it "
            "waits for normal (waiting), or as it was at the displeasure",
        )
        kept_when: Literal["normal", "gone"] = Field(
            "normal",
            description="a tentative scheme is kept when the state is normal again in time "
            "(normal), or only if its colours are out of view by then too (gone)",
        )
        recent: int = Field(100, ge=1, le=10_000, description="how old a novel stimulus may be")
        pick: Literal["newest", "strongest"] = Field(
            "newest", description="which novel stimulus of the recent ones a scheme takes"
        )
        least: float = Field(0.05, gt=0, le=100, description="smallest pattern (sum) learned")
        capacity: int = Field(50, ge=1, le=10_000, description="most schemes kept")
        merge: float = Field(0.9, gt=0, le=1, description="cosine similarity that merges schemes")
        fade: float = Field(
            0.002, ge=0, le=1, description="strength lost per match without displeasure"
        )
        reinforce: float = Field(
            0.5, ge=0, le=1, description="strength regained by displeasure while matching"
        )
        extinct_below: float = Field(0.1, ge=0, lt=1, description="strength at which a scheme goes")
        ground: float = Field(
            1.0,
            gt=0,
            le=1,
            description="most of a ground_window's steps a scheme may match; one that matches "
            "more is of the ground and goes (1: none goes)",
        )
        ground_window: int = Field(
            1000, ge=1, le=1_000_000, description="steps over which a scheme's matches are counted"
        )
        hold: int = Field(0, ge=0, le=10_000, description="steps an illusion outlasts its match")
        front: float = Field(
            0.33, ge=0, le=1, description="|position| below this is ahead: the illusion as learned"
        )
        goals: int = Field(5, ge=1, le=64, description="number of goals")

        @property
        def last_goal(self) -> int:
            return self.goals - 1

    features = In(Vector(None, 0, 1))
    position = In(Vector(None, -1, 1), default=np.zeros(0))
    novelty = In(Vector(None, -1, 1))
    body = In(Vector(fields=SIDES, low=0, high=1))
    goal = In(Integer(0, "last_goal"))
    displeasure = In(Event())
    normal = In(Event())
    pleasantness = In(Vector(None, -1, 1), default=np.zeros(0))
    teaches = In(Vector(None, kind="bool"), default=np.zeros(0, bool))
    pattern = Out(Vector(fields=SIDES, low=0, high=1))
    suggest = Out(Integer(-1, "last_goal"))
    where = Out(PortType("float", (), -1, 1))
    matched = Out(Event())
    created = Out(Event())
    kept = Out(Event())
    destroyed = Out(Event())
    extinct = Out(Event())
    count = Out(Integer(0, "capacity"))

    store = State(Records(), doc="the kept schemes")
    pending = State(Event(), doc="a tentative scheme waits for normal")
    tentative_pattern = State(Vector(None), doc="its sensory pattern")
    tentative_body = State(Vector(fields=SIDES, low=0, high=1), doc="its body pattern so far")
    tentative_created = State(Integer(0, None), doc="when it was made")
    tentative_position = State(PortType("float", (), -1, 1), doc="where its colours were seen")
    recent_seen = State(Vector(None), doc="the novel stimuli of the last recent + 1 steps, a ring")
    recent_where = State(Vector(None), doc="where each of them was seen in the row, a ring")
    t = State(Integer(0, None), doc="steps taken")
    held = State(Vector(fields=SIDES, low=0, high=1), doc="the last illusion")
    held_left = State(Integer(0, None), doc="steps it still lasts")

    # a run leaves the kept schemes (``schemes.json``): colour patterns by class name,
    # each with its body pattern, its goal by name and the step it was ``created``
    leaves: ClassVar[dict[str, str]] = {"store": "colour_patterns"}

    def check_inputs(self, inputs):
        if inputs["features"].shape != inputs["novelty"].shape:
            return "features and novelty must cover the same classes"
        if inputs["pleasantness"].shape != inputs["teaches"].shape:
            return "pleasantness and teaches must cover the same processes"
        position = inputs["position"].shape
        if position != (0,) and position != inputs["features"].shape:
            return ("position", "position and features must cover the same classes")
        return None

    def check_steps(self, steps):
        if self.params.window >= steps:
            return ("window",), (
                f"window {self.params.window} is not shorter than the run ({steps} steps): "
                "no scheme could ever be kept"
            )
        return None

    def resolve_state(self, inputs):
        c = inputs["features"].shape
        state = super().resolve_state(inputs)
        state["store"] = ResolvedState(self.record_type(inputs))
        state["tentative_pattern"] = ResolvedState(PortType("float", c, 0, 1))
        state["recent_seen"] = ResolvedState(PortType("float", (self.params.recent + 1, *c), 0, 1))
        state["recent_where"] = ResolvedState(PortType("float", (self.params.recent + 1,), -1, 1))
        return state

    def record_type(self, inputs: dict[str, PortType]) -> StateType:
        """A kept scheme: its colour pattern and goal named as the features and goal are."""
        features, goal = inputs["features"], inputs["goal"]
        return Records(
            pattern=PortType("float", features.shape, 0, 1, fields=features.fields),
            body=Vector(fields=SIDES, low=0, high=1),
            goal=Integer(0, self.params.last_goal, goal.labels),
            position=PortType("float", (), -1, 1),
            created=Integer(0, None),
            matches=Integer(0, None),
            matches_then=Integer(0, None),
            strength=PortType("float", (), 0, 1),
        )

    def reset(self, rng):
        self.zero_pattern = np.zeros(len(SIDES))
        self.matched_of, self.matched = (None, None), None  # the last match, and of what

    def step(
        self, features, position, novelty, body, goal, displeasure, normal, pleasantness, teaches
    ):
        p, t = self.params, self.t
        self.t = t + 1
        # what this step saw: what became visible, or (raw) everything seen; and where
        if p.source == "raw":
            seen = features
        elif novelty.max() > 0:
            seen = np.maximum(novelty, 0.0)
        else:
            seen = None
        slot = t % (p.recent + 1)
        if seen is not None and seen.sum() >= p.least:
            self.recent_seen[slot] = seen
            self.recent_where[slot] = float(_where(seen, position)) if len(position) else 0.0
        else:
            self.recent_seen[slot], self.recent_where[slot] = 0, 0.0

        matched, illusion, suggest, where, extinct = self._match(features, position, displeasure)
        if matched:
            self.held, self.held_left = illusion, p.hold
        elif self.held_left:  # the colours are out of view: the illusion lasts a little
            self.held_left -= 1
            illusion = self.held

        if p.ground < 1 and (t + 1) % p.ground_window == 0 and len(self.store):
            extinct = self._forget_ground(t) or extinct

        created = kept = destroyed = False
        if self.pending:
            if p.body_of == "waiting":
                self.tentative_body = np.maximum(self.tentative_body, body)
            if normal and (p.kept_when == "normal" or not self._seen(features)):
                self._keep(goal)
                self.pending, kept = False, True
            elif normal or t - self.tentative_created >= p.window:
                self.pending, destroyed = False, True
        elif displeasure and (not teaches.any() or (pleasantness[teaches] < 0).any()):
            picked = self._recent_pattern(t)
            if picked is not None:
                self.pending, created = True, True
                self.tentative_pattern, self.tentative_position = picked
                self.tentative_body = np.array(body, dtype=np.float64)
                self.tentative_created = t
        if len(self.store) > p.capacity:  # full: the weakest makes room
            self.store.remove(int(np.argmin(self.store["strength"])))
            extinct = True
        count = len(self.store)
        return illusion, suggest, where, matched, created, kept, destroyed, extinct, count

    def _forget_ground(self, t: int) -> bool:
        """Drops the schemes that matched more than ``ground`` of the last window's steps:
        what is seen almost all the time is the ground, not an object (a scheme of the floor,
        kept where walls filled the view). A scheme younger than the window is not judged."""
        store, n = self.store, self.params.ground_window
        share = (store["matches"] - store["matches_then"]) / n
        ground = (store["created"] <= t - n) & (share > self.params.ground)
        store.set_many(np.ones(len(store), bool), matches_then=store["matches"])
        if ground.any():
            store.keep(~ground)
        return bool(ground.any())

    def _seen(self, features: np.ndarray) -> bool:
        """The tentative scheme's colours are in view now (they would match)."""
        pattern = self.tentative_pattern
        return float(np.minimum(pattern, features).sum()) >= self.params.match * pattern.sum()

    def _recent_pattern(self, t: int) -> tuple[np.ndarray, float] | None:
        """The stimulus a new scheme takes from the last ``recent`` steps, and where it was
        seen (None: none seen)."""
        p = self.params
        ring = p.recent + 1  # a stimulus may be ``recent`` steps old
        newest_first = (t - np.arange(min(t + 1, ring))) % ring
        sums = self.recent_seen[newest_first].sum(axis=1)
        if not sums.any():
            return None
        pick = "newest" if p.source == "raw" else p.pick
        k = int(np.argmax(sums > 0) if pick == "newest" else np.argmax(sums))
        slot = newest_first[k]
        return self.recent_seen[slot].copy(), float(self.recent_where[slot])

    def _match(self, features, position, displeasure):
        """(any matched, the illusion, the suggested goal, where the best match's colours
        are, whether one went extinct)."""
        p, store = self.params, self.store
        if not len(store):
            return False, self.zero_pattern, -1, 0.0, False
        patterns, seen = store["pattern"], features.tobytes()
        if patterns is not self.matched_of[0] or seen != self.matched_of[1]:
            # most steps see what the last one saw, against the same schemes: not again
            overlap = np.minimum(patterns, features)
            cover = overlap.sum(axis=1) / patterns.sum(axis=1)
            hits = cover >= p.match
            self.matched_of, self.matched = (patterns, seen), (overlap, cover, hits, hits.any())
        overlap, cover, hits, any_hit = self.matched
        if not any_hit:
            return False, self.zero_pattern, -1, 0.0, False
        strength = store["strength"][hits]
        if displeasure:
            strength = np.minimum(strength + p.reinforce, 1.0)
        else:
            strength = strength - p.fade
        illusion, suggest, where = self.zero_pattern, -1, 0.0
        best = int(np.argmax(np.where(hits, cover, -1.0)))
        if len(position):  # where each scheme's colours are now
            wheres = _where(overlap, position)
            where = float(wheres[best])
        if p.acts_on == "body":
            bodies = store["body"][hits]
            if len(position):
                bodies = _placed(bodies, wheres[hits], p.front)
            illusion = bodies.max(axis=0)
        else:
            suggest = int(store["goal"][best])
        store.set_many(hits, strength=strength, matches=store["matches"][hits] + 1)
        strength = store["strength"]
        extinct = strength.min() <= p.extinct_below
        if extinct:
            store.keep(strength > p.extinct_below)
        return True, illusion, suggest, where, extinct

    def _keep(self, goal: int) -> None:
        """The tentative scheme is kept with ``goal``, or merged into one just like it."""
        p, store = self.params, self.store
        pattern = self.tentative_pattern
        if len(store):
            kept = store["pattern"]
            similarity = (
                kept @ pattern / (np.linalg.norm(kept, axis=1) * np.linalg.norm(pattern) + 1e-12)
            )
            twin = int(np.argmax(similarity))
            if similarity[twin] >= p.merge:
                store.set(
                    twin,
                    pattern=(kept[twin] + pattern) / 2,
                    body=np.maximum(store["body"][twin], self.tentative_body),
                    position=(store["position"][twin] + self.tentative_position) / 2,
                    goal=goal,
                    strength=1.0,
                )
                return
        store.append(
            pattern=pattern,
            body=self.tentative_body,
            goal=goal,
            position=self.tentative_position,
            created=self.tentative_created,
            matches=0,
            matches_then=0,
            strength=1.0,
        )


def _where(patterns: np.ndarray, position: np.ndarray) -> np.ndarray:
    """Where colour patterns are in the row (one pattern, or one per row): their classes'
    positions weighted by them."""
    return np.clip(patterns @ position / np.maximum(patterns.sum(axis=-1), 1e-12), -1.0, 1.0)


def _placed(bodies: np.ndarray, wheres: np.ndarray, front: float) -> np.ndarray:
    """Body patterns (one per row) with the object put on the side where its colours are
    seen now: the strongest of front, left and right on that side, none on the other;
    a pattern whose colours are ahead stays as it was learned."""
    placed = bodies.copy()
    strongest = bodies[:, :3].max(axis=1)
    for side, other, at in ((1, 2, wheres < -front), (2, 1, wheres > front)):
        placed[at, side], placed[at, other] = strongest[at], 0.0
    return placed
