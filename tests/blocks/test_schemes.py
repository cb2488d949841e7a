"""The schematic level: the learning rule against hand-made displeasure sequences, matching,
extinction, capacity, and the store surviving a checkpoint."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from appraisal_flow import rundir
from appraisal_flow.blocks.schemes import Schemes
from appraisal_flow.core.block import Block, Out
from appraisal_flow.core.ports import Event, Integer, Vector
from appraisal_flow.core.runner import Runner
from appraisal_flow.core.spec import GraphSpec
from appraisal_flow.core.state import State, readable
from appraisal_flow.core.validate import validate
from appraisal_flow.testing import build_block, check_block

CLASSES = ("blue", "grey", "light")
TYPES = {
    "features": Vector(3, 0, 1, fields=CLASSES),
    "position": Vector(3, -1, 1, fields=CLASSES),
    "novelty": Vector(3, -1, 1, fields=CLASSES),
    "pleasantness": Vector(2, -1, 1),
    "teaches": Vector(2, kind="bool"),
}
NONE = np.zeros(3)
BODY = np.array([0.8, 0.0, 0.1, 0.0])
CLEAR = np.zeros(4)


def schemes(**params):
    block = build_block(Schemes, {"window": 10, "recent": 20, **params}, TYPES)
    block.reset(np.random.default_rng(0))
    return block


def kept_schemes(block):
    """The kept schemes as a run leaves them (``schemes.json``)."""
    return readable(block.store, block.state_types["store"])


def seen(pattern):
    """A pattern's classes that are part of it."""
    return {name: value for name, value in pattern.items() if value}


def step(
    block, features=NONE, novelty=NONE, body=CLEAR, goal=0, displeasure=False, normal=False,
    pleasantness=(-1.0, 0.0), teaches=(True, False), position=NONE,
):  # fmt: skip
    names = (
        "pattern", "suggest", "where", "matched", "created", "kept", "destroyed", "extinct",
        "count",
    )  # fmt: skip
    out = block.step(
        np.asarray(features, float), np.asarray(position, float), np.asarray(novelty, float),
        body, goal, displeasure, normal, np.asarray(pleasantness, float),
        np.asarray(teaches, bool),
    )  # fmt: skip

    return dict(zip(names, out))


def episode(block, blue=0.5, normal_after=5, goal=2):
    """Blue appears (the river ahead), the state turns strongly displeased two steps later,
    and normal comes back ``normal_after`` steps after that (None: never)."""
    seen = [blue, 0.5, 0.0]
    events = [step(block, seen, [blue, -0.3, 0.0])]  # blue became visible, grey receded
    events.append(step(block, seen))
    events.append(step(block, seen, body=BODY, displeasure=True))
    for k in range(1, 12):
        events.append(step(block, NONE, goal=goal, normal=normal_after == k))
    return events


def test_a_scheme_is_kept_when_normal_returns_within_the_window():
    block = schemes()
    events = episode(block, normal_after=5)
    assert [e["created"] for e in events].index(True) == 2
    assert [e["kept"] for e in events].index(True) == 7
    assert not any(e["destroyed"] for e in events)
    (kept,) = kept_schemes(block)
    assert seen(kept["pattern"]) == {"blue": 0.5}  # what became visible: not the grey that receded
    assert kept["goal"] == 2 and kept["created"] == 2
    assert kept["body"]["front"] == 0.8


def test_a_scheme_is_destroyed_when_normal_does_not_return_in_time():
    block = schemes()
    events = episode(block, normal_after=None)
    assert [e["destroyed"] for e in events].index(True) == 12  # created at 2, window 10
    assert len(block.store) == 0 and not any(e["kept"] for e in events)


def test_kept_when_gone_a_scheme_whose_colours_are_still_in_view_at_normal_is_destroyed():
    # the goal brought the state back but not away from the colours: they were not its cause
    block = schemes(kept_when="gone")
    step(block, [0.5, 0.5, 0.0], [0.5, -0.3, 0.0])  # blue became visible
    step(block, [0.5, 0.5, 0.0], body=BODY, displeasure=True)
    for _ in range(3):
        step(block, [0.5, 0.5, 0.0])
    events = step(block, [0.5, 0.5, 0.0], normal=True)  # blue still ahead
    assert events["destroyed"] and not events["kept"] and len(block.store) == 0
    # and kept when the goal took the robot away from them, as in the plain rule
    block = schemes(kept_when="gone")
    events = episode(block, normal_after=5)
    assert [e["kept"] for e in events].index(True) == 7 and len(block.store) == 1


def test_a_scheme_keeps_the_body_of_its_displeasure_or_the_most_of_each_side_while_waiting():
    def kept_body(**params):
        block = schemes(**params)
        step(block, [0.5, 0.5, 0.0], [0.5, -0.3, 0.0])  # blue became visible
        step(block, [0.5, 0.5, 0.0], body=BODY, displeasure=True)  # pressed ahead
        step(block, body=np.array([0.2, 0.9, 0.9, 0.0]))  # turning out: both sides pressed
        step(block, normal=True)
        return list(kept_schemes(block)[0]["body"].values())

    assert kept_body() == [0.8, 0.9, 0.9, 0.0]  # the most of each side while it waited
    assert kept_body(body_of="displeasure") == [0.8, 0.0, 0.1, 0.0]  # as it was then


def test_raw_schemes_also_learn_what_did_not_change():
    block = schemes(source="raw")
    episode(block)
    assert seen(kept_schemes(block)[0]["pattern"]) == {
        "blue": 0.5,
        "grey": 0.5,
    }  # the street's grey too


def test_raw_schemes_take_what_is_seen_at_the_displeasure_not_at_the_novelty():
    block = schemes(source="raw")
    step(block, [0.5, 0.5, 0.0], [0.5, 0.0, 0.0])  # blue became visible
    step(block, [0.2, 0.8, 0.0])  # then the robot turned: mostly grey now
    step(block, [0.2, 0.8, 0.0], body=BODY, displeasure=True)
    for _ in range(3):
        step(block, normal=True)
    assert seen(kept_schemes(block)[0]["pattern"]) == {"blue": 0.2, "grey": 0.8}
    novelty = schemes()
    step(novelty, [0.5, 0.5, 0.0], [0.5, 0.0, 0.0])
    step(novelty, [0.2, 0.8, 0.0])
    step(novelty, [0.2, 0.8, 0.0], body=BODY, displeasure=True)
    step(novelty, normal=True)
    assert seen(kept_schemes(novelty)[0]["pattern"]) == {"blue": 0.5}  # what had become visible


def turned_away_after_touching(block):
    """A light plate came into view, the robot touched it and turned away: the street's
    grey came back into view, newer than the plate, just before the state turned."""
    step(block, [0.0, 0.4, 0.6], [0.0, -0.4, 0.6])  # the plate appears
    step(block, [0.0, 0.4, 0.6])
    step(block, [0.0, 0.9, 0.1], [0.0, 0.2, 0.0])  # turned away: the grey is back
    step(block, [0.0, 0.9, 0.1], body=BODY, displeasure=True)
    step(block, normal=True)
    return seen(kept_schemes(block)[0]["pattern"])


def test_a_scheme_takes_the_newest_of_the_recent_novel_stimuli():
    assert turned_away_after_touching(schemes()) == {"grey": 0.2}  # the floor, come back


def test_a_scheme_can_take_the_strongest_novel_stimulus_instead():
    assert turned_away_after_touching(schemes(pick="strongest")) == {"light": 0.6}


def test_only_a_teaching_process_displeasure_starts_a_scheme():
    block = schemes()
    step(block, [0.5, 0.5, 0], [0.5, 0, 0])
    ir_only = step(block, body=BODY, displeasure=True, pleasantness=(0.0, -1.0))
    assert not ir_only["created"]  # the IR (not teaching) is displeased: no scheme
    assert step(block, body=BODY, displeasure=True, pleasantness=(-1.0, -1.0))["created"]


def test_no_scheme_without_a_recent_novel_stimulus():
    block = schemes(recent=3)
    step(block, [0.5, 0.5, 0], [0.5, 0, 0])
    for _ in range(5):
        step(block)
    assert not step(block, body=BODY, displeasure=True)["created"]


def test_a_similar_scheme_merges_into_the_kept_one():
    block = schemes(merge=0.9)
    episode(block, blue=0.5)
    episode(block, blue=0.7)
    assert len(block.store) == 1
    assert seen(kept_schemes(block)[0]["pattern"]) == {"blue": 0.6}


def test_a_matching_scheme_writes_its_body_pattern_and_only_then():
    block = schemes(match=0.6)
    episode(block, blue=0.5)
    seen = step(block, [0.4, 0.6, 0.0])  # 0.4 of the 0.5 blue: 80 % of the pattern
    assert seen["matched"] and seen["pattern"].tolist() == BODY.tolist()
    unseen = step(block, [0.1, 0.9, 0.0])  # 20 %: no match, whatever the grey
    assert not unseen["matched"] and unseen["pattern"].tolist() == [0, 0, 0, 0]


def test_a_scheme_holds_where_its_colours_were_seen():
    block = schemes()
    at = [-0.6, 0.2, 0.0]  # blue seen on the left when it became visible
    step(block, [0.5, 0.5, 0.0], [0.5, -0.3, 0.0], position=at)
    step(block, [0.5, 0.5, 0.0], body=BODY, displeasure=True, position=at)
    step(block, normal=True)
    assert kept_schemes(block)[0]["position"] == -0.6


@pytest.mark.parametrize(
    "blue_at, illusion",
    [
        (-0.7, [0.8, 0.8, 0.0, 0.0]),  # on the left: the object's pressure on the left
        (0.7, [0.8, 0.0, 0.8, 0.0]),  # on the right: on the right, none on the left
        (0.1, BODY.tolist()),  # ahead: as learned
    ],
)
def test_an_illusion_is_written_on_the_side_where_its_colour_is_now(blue_at, illusion):
    block = schemes(match=0.6)
    episode(block, blue=0.5)
    now = step(block, [0.4, 0.6, 0.0], position=[blue_at, 0.0, 0.0])
    assert now["matched"] and now["pattern"].tolist() == illusion
    assert now["where"] == pytest.approx(blue_at)


def test_an_illusion_is_written_as_learned_without_positions():
    block = build_block(Schemes, {"window": 10}, {**TYPES, "position": Vector(0, -1, 1)})
    block.reset(np.random.default_rng(0))
    episode(block, blue=0.5)
    now = step(block, [0.4, 0.6, 0.0], position=np.zeros(0))
    assert now["pattern"].tolist() == BODY.tolist() and now["where"] == 0.0


def test_an_illusion_outlasts_its_match_by_hold_steps():
    block = schemes(match=0.6, hold=2)
    episode(block, blue=0.5)
    assert step(block, [0.4, 0.6, 0.0])["matched"]
    after = [step(block, [0.0, 1.0, 0.0]) for _ in range(3)]  # the blue is out of view
    assert [a["matched"] for a in after] == [False, False, False]
    assert [a["pattern"].tolist() for a in after] == [BODY.tolist(), BODY.tolist(), [0, 0, 0, 0]]
    assert step(block, [0.4, 0.6, 0.0])["matched"]  # seen again: held anew
    assert step(block, [0.0, 1.0, 0.0])["pattern"].tolist() == BODY.tolist()


def test_a_changed_pattern_changes_what_the_same_colours_match():
    """The matcher keeps its last match while neither the colours nor the patterns change."""
    block = schemes(match=0.6)
    episode(block, blue=0.5)
    seen = [0.4, 0.6, 0.0]  # 80 % of the 0.5 blue
    assert step(block, seen)["matched"] and step(block, seen)["matched"]
    block.store.set(0, pattern=np.array([0.75, 0.0, 0.0]))  # as a merge does
    assert not step(block, seen)["matched"]  # 53 %


def test_a_control_scheme_suggests_its_goal_instead():
    block = schemes(acts_on="goal")
    episode(block, goal=3)
    seen = step(block, [0.5, 0.5, 0.0])
    assert seen["suggest"] == 3 and seen["pattern"].tolist() == [0, 0, 0, 0]


def test_a_scheme_that_keeps_matching_without_displeasure_goes_extinct():
    block = schemes(fade=0.3, extinct_below=0.1)
    episode(block)
    results = [step(block, [0.5, 0.5, 0.0]) for _ in range(4)]  # strength 0.7, 0.4, 0.1
    assert [r["extinct"] for r in results] == [False, False, True, False]
    assert results[-1]["count"] == 0


def test_displeasure_while_a_scheme_matches_keeps_it_alive():
    block = schemes(fade=0.3, reinforce=0.5)
    episode(block)
    step(block, [0.5, 0.5, 0.0])
    step(block, [0.5, 0.5, 0.0])  # strength 0.4
    step(block, [0.5, 0.5, 0.0], displeasure=True)
    assert block.store.record(0)["strength"] == pytest.approx(0.9)


def test_a_scheme_that_matches_most_of_a_window_is_of_the_ground_and_goes():
    # reinforced by a displeasure at every step it is seen, it never fades: only the ground
    # rule drops it, at the first full window in which it matched more than its share
    def run(**params):
        block = schemes(fade=0.3, reinforce=0.5, **params)
        episode(block)  # kept at step 7
        events = []
        for t in range(14, 40):
            blue_ahead = t < 33 or t % 2  # seen at every step, then at every other one
            events.append(step(block, [0.5 * blue_ahead, 0.5, 0.0], displeasure=True))
        return block, events

    block, events = run(ground=0.5, ground_window=10)
    # windows end at steps 9, 19, 29, 39; created at 2, it is judged from the second on
    assert [t for t, e in zip(range(14, 40), events) if e["extinct"]] == [19]
    assert len(block.store) == 0
    block, events = run()  # the block's default: none goes
    assert not any(e["extinct"] for e in events) and len(block.store) == 1
    block, events = run(ground=0.9, ground_window=10)  # matched 10 of 10: more than 0.9
    assert len(block.store) == 0


def test_a_scheme_seen_at_half_the_steps_is_not_of_the_ground():
    block = schemes(fade=0.0, ground=0.6, ground_window=10)
    episode(block)
    events = [step(block, [0.5 * (t % 2), 0.5, 0.0]) for t in range(14, 60)]
    assert not any(e["extinct"] for e in events) and len(block.store) == 1
    assert kept_schemes(block)[0]["matches"] == 23


def test_a_full_store_drops_its_weakest_scheme():
    block = schemes(capacity=1, merge=0.99)
    episode(block, blue=0.5)
    step(block, [0.5, 0.5, 0.0])  # the blue scheme matches once: it weakens
    events = [step(block, [0, 0.5, 0.4], [0, 0, 0.4])]  # a light plate appears
    events.append(step(block, [0, 0.5, 0.4], body=BODY, displeasure=True))
    events += [step(block, normal=k == 3) for k in range(1, 5)]
    assert any(e["extinct"] for e in events)
    assert [seen(s["pattern"]) for s in kept_schemes(block)] == [{"light": 0.4}]


@pytest.mark.parametrize(
    "bad",
    [
        {"capacity": 0},
        {"match": 0},
        {"window": 0},
        {"recent": 0},
        {"pick": "oldest"},
        {"hold": -1},
        {"ground": 0},
        {"ground": 1.5},
        {"ground_window": 0},
    ],  # fmt: skip
)
def test_bad_learning_params_are_refused(bad):
    with pytest.raises(ValidationError):
        Schemes.Params(**bad)


def test_schemes_keep_the_contract():
    check_block(Schemes, input_types=TYPES, steps=30, max_examples=20)


class Stimulus(Block):
    """A camera that sees blue now and then, and a state that turns displeased after it."""

    features = Out(Vector(fields=CLASSES, low=0, high=1))
    novelty = Out(Vector(fields=CLASSES, low=-1, high=1))
    displeasure = Out(Event())
    normal = Out(Event())
    t = State(Integer(0, None))

    def step(self):
        phase, self.t = self.t % 40, self.t + 1
        blue = 0.5 if phase < 10 else 0.0
        novelty = np.array([0.5 if phase == 0 else 0.0, 0.0, 0.0])
        return np.array([blue, 0.5, 0.0]), novelty, phase == 3, phase == 9


class Goal(Block):
    """Always the same goal."""

    goal = Out(Integer(0, 4))

    def step(self):
        return 2


def test_the_scheme_store_round_trips_through_a_checkpoint(tmp_path):
    spec = GraphSpec(name="learn").add("world", f"{__name__}:Stimulus")
    spec.add("schemes", "schemes", hold=5)  # an illusion held across the checkpoint too
    for port in ("features", "novelty", "displeasure", "normal"):
        spec.connect(f"world.{port}", f"schemes.{port}")
    spec.add("body", "constant", value=[0.8, 0.0, 0.0, 0.0])
    spec.connect("body.out", "schemes.body")
    spec.add("focus", f"{__name__}:Goal")
    spec.connect("focus.goal", "schemes.goal")
    spec.record = ["schemes.count", "schemes.matched", "schemes.pattern"]
    graph = validate(spec)
    whole = Runner(graph)
    whole.run(500)
    first = Runner(graph)
    first.run(230)
    path = tmp_path / "checkpoint.npz"
    rundir.write_arrays(path, *first.checkpoint())
    second = Runner(graph)
    second.restore(*rundir.read_arrays(path))
    second.run(270)
    assert len(first.blocks["schemes"].store) >= 1
    assert kept_schemes(second.blocks["schemes"]) == kept_schemes(whole.blocks["schemes"])
    for column in ("schemes.matched", "schemes.pattern"):
        assert np.array_equal(second.trace()[column], whole.trace()[column][230:])
