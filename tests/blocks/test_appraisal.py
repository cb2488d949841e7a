"""The second model's appraisal blocks, each against cases worked out by hand from the
paper's definitions, and each keeping the block contract for any input in range."""

from __future__ import annotations

import colorsys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from appraisal_flow.blocks.appraisal import (
    SIDES,
    Coping,
    EmotionalProcesses,
    GoalSignificance,
    Novelty,
    Pleasantness,
)
from appraisal_flow.blocks.colour import ColourFeatures, default_classes
from appraisal_flow.blocks.goals import GoalDecision, GoalFocus
from appraisal_flow.blocks.stores import BodyRepresentation, InternalState
from appraisal_flow.core.files import resolve
from appraisal_flow.core.ports import Array, Vector
from appraisal_flow.core.spec import load_graph
from appraisal_flow.testing import InputsMismatch, build_block, check_block

FAST = {"steps": 12, "max_examples": 12}
P = Vector(5, 0, 1)  # five processes: stimulus, significance
V = Vector(5, -1, 1)  # valences
SENSORS = ("l90", "l45", "l15", "r15", "r45", "r90", "rear_r", "rear_l")
CLASSES = ("red", "blue", "grey")


def started(cls, params=None, **input_types):
    block = build_block(cls, params, input_types or None)
    block.reset(np.random.default_rng(0))
    return block


def steps(block, *sequences):
    return [block.step(*inputs) for inputs in zip(*sequences)]


def hex_rgb(text: str) -> list[int]:
    return [int(text[i : i + 2], 16) for i in (1, 3, 5)]


# -- colour features -----------------------------------------------------------------------


def test_density_and_position_of_each_class_in_a_row():
    row = np.array([hex_rgb(c) for c in ("#d62728", "#d62728", "#1f4fd1", "#808080")])
    block = started(ColourFeatures, rgb=Array(4, 3, low=0, high=255, kind="int"))
    density, position = block.step(row)
    fields = block.outputs["density"].fields
    got = dict(zip(fields, density))
    assert got["hue_000"] == 0.5 and got["hue_210"] == 0.25 and got["grey"] == 0.25
    assert sum(density) == 1.0
    where = dict(zip(fields, position))  # pixel centres at -0.75, -0.25, 0.25, 0.75
    assert where["hue_000"] == -0.5 and where["hue_210"] == 0.25 and where["grey"] == 0.75
    assert where["hue_120"] == 0.0  # absent


def test_a_colour_in_no_class_is_counted_nowhere():
    params = {"classes": [{"name": "reds", "hue": [345, 15], "saturation": [0.5, 1]}]}
    row = np.array([hex_rgb("#d62728"), hex_rgb("#808080")])
    block = started(ColourFeatures, params, rgb=Array(2, 3, low=0, high=255, kind="int"))
    density, position = block.step(row)
    assert density.tolist() == [0.5] and position.tolist() == [-0.5]


def test_a_row_seen_again_gives_the_features_it_gave_and_they_cannot_be_changed():
    block = started(ColourFeatures, rgb=Array(3, 3, low=0, high=255, kind="int"))
    street, river = np.full((3, 3), 128), np.array([hex_rgb("#1f4fd1")] * 3)
    first = block.step(street)
    again = block.step(street.copy())
    assert all(a is b for a, b in zip(first, again))  # not worked out twice
    assert not any(f.flags.writeable for f in first)  # so no reader can spoil them
    other = block.step(river)
    assert other[0].tolist() != first[0].tolist()
    assert [f.tolist() for f in block.step(street)] == [f.tolist() for f in first]


def test_overlapping_classes_are_refused():
    classes = [{"name": "a", "hue": [0, 90]}, {"name": "b", "hue": [80, 180]}]
    with pytest.raises(ValidationError, match="classes a and b overlap"):
        ColourFeatures.Params(classes=classes)


def test_an_empty_class_list_is_refused():
    with pytest.raises(ValidationError, match="at least 1"):
        ColourFeatures.Params(classes=[])


@given(st.tuples(*[st.integers(0, 255)] * 3))
def test_the_default_classes_give_every_colour_exactly_one_class(rgb):
    h, s, v = colorsys.rgb_to_hsv(*(c / 255 for c in rgb))
    owners = [c.name for c in default_classes() if c.contains(h * 360, s, v)]
    assert len(owners) == 1, (rgb, owners)


def test_colour_features_keep_the_contract():
    check_block(
        ColourFeatures, input_types={"rgb": Array(8, 3, low=0, high=255, kind="int")}, **FAST
    )


# -- emotional processes -------------------------------------------------------------------

TABLE = [
    {"name": "ir_front", "source": "ir", "sensors": ["l15", "r15"], "tendency": -1},
    {"name": "ir_left", "source": "ir", "sensors": ["l90", "l45"], "side": "left", "tendency": -1},
    {"name": "colour", "source": "colour", "side": "position", "threshold": 0.2},
    {"name": "danger", "source": "danger", "tendency": -1, "threshold": 0.5},
    {"name": "movement", "source": "movement", "tendency": -1},
]
PROCESS_INPUTS = {
    "ir": Vector(8, 0, 1023, fields=SENSORS),
    "density": Vector(3, 0, 1, fields=CLASSES),
    "position": Vector(3, -1, 1, fields=CLASSES),
}


def processes():
    return started(EmotionalProcesses, {"processes": TABLE}, **PROCESS_INPUTS)


def test_the_process_table_names_one_process_per_entry_and_per_colour_class():
    block = processes()
    assert block.outputs["stimulus"].fields == (
        "ir_front",
        "ir_left",
        "colour_red",
        "colour_blue",
        "colour_grey",
        "danger",
        "movement",
    )


def test_each_stimulus_comes_from_its_source():
    ir = np.array([0, 511.5, 1023, 0, 0, 0, 0, 0])
    density = np.array([0.25, 0.5, 0.25])
    position = np.array([-0.8, 0.1, 0.9])
    counted, commanded = np.array([1.0, 1.0]), np.array([4.0, 4.0])
    stimulus, side, tendency, threshold, memory, teaches = processes().step(
        ir, density, position, True, counted, commanded
    )
    assert stimulus.tolist() == [1.0, 0.5, 0.25, 0.5, 0.25, 1.0, 0.75]
    assert side.tolist() == [0, 1, 1, 0, 2, 0, 0]  # red seen left, grey right
    assert tendency.tolist() == [-1, -1, 0, 0, 0, -1, -1]
    assert threshold.tolist() == [0.1, 0.1, 0.2, 0.2, 0.2, 0.5, 0.1]
    assert memory.tolist() == [16] * 7


def test_movement_is_felt_only_while_the_wheels_are_commanded():
    block = processes()
    zeros = np.zeros(8), np.zeros(3), np.zeros(3), False
    still = block.step(*zeros, np.zeros(2), np.zeros(2))[0]
    pushing = block.step(*zeros, np.zeros(2), np.array([2.5, 2.5]))[0]
    assert still[-1] == 0.0 and pushing[-1] == 1.0


def test_an_unknown_sensor_or_class_is_reported_at_its_entry():
    table = [{"name": "x", "source": "ir", "sensors": ["l16"]}]
    with pytest.raises(InputsMismatch, match="no sensor or group 'l16'") as caught:
        build_block(EmotionalProcesses, {"processes": table}, PROCESS_INPUTS)
    assert caught.value.path == ("processes", 0, "sensors")
    table = [{"name": "c", "source": "colour", "classes": ["green"]}]
    with pytest.raises(InputsMismatch, match="no colour class 'green'") as caught:
        build_block(EmotionalProcesses, {"processes": table}, PROCESS_INPUTS)
    assert caught.value.path == ("processes", 0, "classes")


@pytest.mark.parametrize(
    "entry, words",
    [
        ({"name": "x", "source": "ir", "side": "above"}, "side"),
        ({"name": "x", "source": "smell"}, "source"),
        ({"name": "x", "source": "danger", "tendency": 2}, "tendency"),
    ],
)
def test_a_bad_process_entry_is_refused(entry, words):
    with pytest.raises(ValidationError, match=words):
        EmotionalProcesses.Params(processes=[entry])


def test_emotional_processes_keep_the_contract():
    check_block(EmotionalProcesses, params={"processes": TABLE}, input_types=PROCESS_INPUTS, **FAST)


# -- novelty -------------------------------------------------------------------------------


def test_novelty_is_the_departure_from_the_mean_of_the_stack():
    block = started(Novelty, {"depth": 3}, stimulus=Vector(1, 0, 1))
    stimuli = [np.array([x]) for x in (0, 0, 0, 1, 1, 1, 1)]
    got = [round(float(v[0]), 6) for v in steps(block, stimuli, [0.1] * 7, [3] * 7)]
    assert got == [0, 0, 0, 1, 0.666667, 0.333333, 0]


def test_novelty_below_the_threshold_is_zero_and_a_decrease_is_negative():
    block = started(Novelty, {"depth": 2}, stimulus=Vector(2, 0, 1))
    steps(block, [np.array([0.5, 0.5])] * 2, [0.1] * 2, [2] * 2)
    novelty = block.step(np.array([0.55, 0.2]), np.array([0.1, 0.1]), 2)
    assert novelty.tolist() == [0.0, pytest.approx(-0.3)]


def test_each_process_habituates_over_its_own_memory():
    block = started(Novelty, {"depth": 8}, stimulus=Vector(2, 0, 1))
    memory = np.array([2, 4])
    stimuli = [np.array([x, x]) for x in (0, 0, 0, 0, 1, 1, 1, 1, 1)]
    got = [v.round(3).tolist() for v in steps(block, stimuli, [0.1] * 9, [memory] * 9)]
    assert [g[0] for g in got[4:]] == [1.0, 0.5, 0.0, 0.0, 0.0]  # news for 2 steps
    assert [g[1] for g in got[4:]] == [1.0, 0.75, 0.5, 0.25, 0.0]  # news for 4


@given(
    st.lists(st.lists(st.floats(0, 1), min_size=3, max_size=3), min_size=1, max_size=30),
    st.integers(1, 12),
    st.integers(1, 12),
)
def test_one_memory_for_all_gives_what_that_memory_per_process_gives(stimuli, depth, memory):
    shared = started(Novelty, {"depth": depth}, stimulus=Vector(3, 0, 1))
    each = started(Novelty, {"depth": depth}, stimulus=Vector(3, 0, 1))
    for x in map(np.array, stimuli):
        got = shared.step(x, 0.1, memory)
        want = each.step(x, 0.1, np.full(3, memory))
        assert got.tolist() == want.tolist()


def test_novelty_keeps_the_contract():
    check_block(Novelty, input_types={"stimulus": P}, **FAST)


# -- pleasantness --------------------------------------------------------------------------


def test_pleasantness_is_the_sign_of_novelty_against_tendency():
    block = started(Pleasantness, novelty=Vector(4, -1, 1))
    got = block.step(np.array([0.5, -0.5, 0.5, 0.0]), np.array([-1.0, -1.0, 0.0, -1.0]))
    assert got.tolist() == [-1.0, 1.0, 0.0, 0.0]


def test_pleasantness_keeps_the_contract():
    check_block(Pleasantness, input_types={"novelty": V}, **FAST)


# -- goal significance ---------------------------------------------------------------------

# side and expected unconnected: every process may matter
UNGATED = {"side": Vector(0, 0, 3, kind="int"), "expected": Vector(0, 0, 1)}
NO_SIDES, NO_BODY = np.zeros(0, np.int64), np.zeros(0)


def test_significance_weighs_displeasure_by_the_learned_relevance_of_the_goal():
    params = {"base": 0.5, "rate": 0.1, "relax": 0.0, "goals": 2}
    block = started(GoalSignificance, params, pleasantness=Vector(2, -1, 1), **UNGATED)
    ungated = NO_SIDES, NO_BODY
    first = block.step(np.array([-1.0, 0.0]), 0, *ungated)
    second = block.step(np.array([-1.0, 0.0]), 0, *ungated)
    other_goal = block.step(np.array([-1.0, 0.0]), 1, *ungated)
    assert first.tolist() == [0.5, 0.0]
    assert second.tolist() == [0.55, 0.0]  # goal 0 became associated with process 0
    assert other_goal.tolist() == [0.5, 0.0]
    np.testing.assert_allclose(block.relevance, [[0.595, 0.5], [0.55, 0.5]])


def test_a_process_on_a_side_the_goal_does_not_need_free_is_not_significant():
    block = started(
        GoalSignificance,
        {"goals": 2},
        pleasantness=Vector(2, -1, 1),
        side=Vector(2, 0, 3, kind="int"),
        expected=Vector(4, 0, 1),
    )
    pleasantness, side = np.array([-1.0, -1.0]), np.array([1, 2])  # left, right
    turning_left = np.array([1.0, 0.0, 0.25, 0.0])  # needs its left free, not its right
    assert block.step(pleasantness, 0, side, turning_left).tolist() == [0.5, 0.0]
    assert block.relevance[0, 1] == 0.5  # and nothing associates the goal with it


@settings(max_examples=50, deadline=None)
@given(
    pleasantness=st.lists(st.sampled_from([-1.0, 0.0, 1.0]), min_size=4, max_size=4),
    side=st.lists(st.integers(0, 3), min_size=4, max_size=4),
    expected=st.lists(st.sampled_from([0.0, 0.05, 0.25, 1.0]), min_size=4, max_size=4),
    goal=st.integers(0, 1),
)
def test_whatever_its_pleasantness_a_process_matters_only_where_the_goal_needs_it_free(
    pleasantness, side, expected, goal
):
    block = started(
        GoalSignificance,
        {"goals": 2, "free": 0.1},
        pleasantness=Vector(4, -1, 1),
        side=Vector(4, 0, 3, kind="int"),
        expected=Vector(4, 0, 1),
    )
    significance = block.step(np.array(pleasantness), goal, np.array(side), np.array(expected))
    for s, p, k in zip(significance.tolist(), pleasantness, side):
        assert s == (0.5 * abs(p) if expected[k] <= 0.1 else 0.0)


def test_turning_left_a_displeasing_process_on_the_right_is_not_significant_nor_coped_with():
    """The issue's case, with the goal table and process table of the bundled graph."""
    spec = load_graph(resolve("exp2-no-schemes", "graph"))
    goals = {g["name"]: g for g in spec.blocks["focus"].params["goals"]}
    turn_left = list(goals).index("turn_left")
    processes = spec.blocks["processes"].params["processes"]
    on_the_right = [SIDES.index(p["side"]) for p in processes if p["side"] == "right"]
    assert on_the_right  # ir_right, near_right
    n = len(on_the_right)
    significance = started(
        GoalSignificance,
        {"goals": len(goals)},
        pleasantness=Vector(n, -1, 1),
        side=Vector(n, 0, 3, kind="int"),
        expected=Vector(4, 0, 1),
    )
    coping = started(
        Coping, {"threshold": 2}, significance=Vector(n, 0, 1), pleasantness=Vector(n, -1, 1)
    )
    displeased = -np.ones(n)
    expected = np.array(goals["turn_left"]["expected"], dtype=float)
    for _ in range(10):
        s = significance.step(displeased, turn_left, np.array(on_the_right), expected)
        assert s.tolist() == [0.0] * n
        assert coping.step(s, displeased).tolist() == [0.0] * n
    forward = np.array(goals["forward"]["expected"], dtype=float)
    s = significance.step(displeased, list(goals).index("forward"), np.array(on_the_right), forward)
    assert (s > 0).all()  # going forward it needs the right free: they matter


def test_goal_significance_refuses_a_side_without_the_goals_body():
    with pytest.raises(InputsMismatch, match="connect side and expected together"):
        build_block(
            GoalSignificance,
            None,
            {"pleasantness": V, "side": Vector(5, 0, 3, kind="int"), "expected": Vector(0, 0, 1)},
        )


def test_goal_significance_keeps_the_contract():
    check_block(GoalSignificance, input_types={"pleasantness": V, **UNGATED}, **FAST)
    gated = {"side": Vector(5, 0, 3, kind="int"), "expected": Vector(4, 0, 1)}
    check_block(GoalSignificance, input_types={"pleasantness": V, **gated}, **FAST)


# -- coping --------------------------------------------------------------------------------


def test_coping_turns_negative_exactly_after_threshold_steps_and_resets_on_a_change():
    block = started(
        Coping, {"threshold": 3}, significance=Vector(1, 0, 1), pleasantness=Vector(1, -1, 1)
    )
    sig = [np.array([x]) for x in (0.5, 0.6, 0.5, 0.7, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0, 0.5)]
    pleas = [np.array([x]) for x in (-1, -1, -1, -1, -1, 0, -1, -1, 1, -1, -1)]
    got = [float(c[0]) for c in steps(block, sig, pleas)]
    #      counting: 1  2  3   4   5 | reset | 1  2 | pleasant | not significant | 1
    assert got == [1, 1, 1, -1, -1, 0, 1, 1, 0, 0, 1]


def test_coping_keeps_the_contract():
    check_block(Coping, input_types={"significance": P, "pleasantness": V}, **FAST)


# -- internal state ------------------------------------------------------------------------

CHECK_TYPES = {"novelty": V, "pleasantness": V, "significance": P, "coping": V}
NO_SECOND = {f"second_{k}": Vector(0, -1, 1) for k in CHECK_TYPES} | {
    "second_significance": Vector(0, 0, 1)
}
SECOND = {"second_novelty": Vector(4, -1, 1), "second_pleasantness": Vector(4, -1, 1)} | {
    "second_significance": Vector(4, 0, 1),
    "second_coping": Vector(4, -1, 1),
}
NOTHING_SECOND = (np.zeros(0),) * 4


def test_the_internal_state_averages_the_processes_that_say_something():
    block = started(InternalState, {"smoothing": 1.0}, **CHECK_TYPES, **NO_SECOND)
    state, strong, normal, displeased = block.step(
        np.array([0.4, -0.2, 0, 0, 0]),
        np.array([-1.0, -1.0, 1.0, 0, 0]),
        np.array([0.5, 0.25, 0, 0, 0]),
        np.array([1.0, -1.0, 0, 0, 0]),
        *NOTHING_SECOND,
    )
    assert state.tolist() == [pytest.approx(0.3), pytest.approx(-1 / 3), 0.375, 0.0]


def test_the_second_sequence_changes_the_state_as_more_processes_do():
    block = started(InternalState, {"smoothing": 1.0}, **CHECK_TYPES, **SECOND)
    five, four = np.zeros(5), np.zeros(4)
    displeased, rising = np.array([-1.0, -1.0, 0, 0, 0]), np.array([0.0, 1.0, 0, 0])
    state = block.step(five, displeased, five, five, four, rising, four, four)[0]
    assert state[1] == pytest.approx(-1 / 3)  # the mean of -1, -1 and the second's +1


def test_strong_displeasure_and_normal_come_once_each_with_hysteresis():
    block = started(
        InternalState,
        {"smoothing": 0.5, "displeasure": 0.5, "normal": 0.2},
        **CHECK_TYPES,
        **NO_SECOND,
    )
    zero = np.zeros(5)
    bad = np.array([-1.0, 0, 0, 0, 0])
    events = []
    for pleasantness in (bad, bad, bad, zero, zero, zero):
        state, strong, normal, displeased = block.step(
            zero, pleasantness, zero, zero, *NOTHING_SECOND
        )
        events.append((round(state[1], 4), strong, normal, displeased))
    assert events == [
        (-0.5, True, False, True),
        (-0.75, False, False, True),
        (-0.875, False, False, True),
        (-0.4375, False, False, True),  # above -0.5 but not yet above -0.2: still displeased
        (-0.2188, False, False, True),
        (-0.1094, False, True, False),
    ]


def test_normal_must_lie_below_displeasure():
    with pytest.raises(ValidationError, match="must be below displeasure"):
        InternalState.Params(displeasure=0.3, normal=0.3)


def test_internal_state_keeps_the_contract():
    check_block(InternalState, input_types={**CHECK_TYPES, **NO_SECOND}, **FAST)
    check_block(InternalState, input_types={**CHECK_TYPES, **SECOND}, **FAST)


# -- body representation -------------------------------------------------------------------

BODY_TYPES = {"significance": P, "pleasantness": V, "side": Vector(5, 0, 3, kind="int")}


def test_the_body_representation_gathers_displeasure_by_side_and_relief_lowers_it():
    block = started(BodyRepresentation, {"gain": 0.5, "decay": 0.0}, **BODY_TYPES)
    sig = np.array([1.0, 1.0, 0.0, 0.0, 0.0])
    side = np.array([0, 1, 2, 3, 0])
    none = np.zeros(4)
    first = block.step(sig, np.array([-1.0, -1.0, 0, 0, 0]), side, none)
    second = block.step(sig, np.array([-1.0, -1.0, 0, 0, 0]), side, none)
    relief = block.step(sig, np.array([1.0, 0.0, 0, 0, 0]), side, np.array([0, 0, 0.8, 0]))
    assert first.tolist() == [0.5, 0.5, 0.0, 0.0]
    assert second.tolist() == [1.0, 1.0, 0.0, 0.0]
    assert relief.tolist() == [0.5, 1.0, 0.8, 0.0]  # a scheme's pattern shows where higher


def test_a_written_illusion_stays_in_the_body_and_decays_while_a_shown_one_goes_at_once():
    sig, side, quiet = np.zeros(5), np.array([0, 1, 2, 3, 0]), np.zeros(5)
    illusion, none = np.array([0.0, 1.0, 0.0, 0.0]), np.zeros(4)
    shown = started(BodyRepresentation, {"decay": 0.5}, **BODY_TYPES)
    written = started(BodyRepresentation, {"decay": 0.5, "illusion": "written"}, **BODY_TYPES)
    for block in (shown, written):
        assert block.step(sig, quiet, side, illusion).tolist() == [0.0, 1.0, 0.0, 0.0]
    assert shown.step(sig, quiet, side, none).tolist() == [0.0, 0.0, 0.0, 0.0]
    assert written.step(sig, quiet, side, none).tolist() == [0.0, 0.5, 0.0, 0.0]
    assert written.step(sig, quiet, side, none).tolist() == [0.0, 0.25, 0.0, 0.0]


def test_body_representation_keeps_the_contract():
    check_block(BodyRepresentation, input_types=BODY_TYPES, **FAST)


# -- goals ---------------------------------------------------------------------------------

GOALS = [
    {"name": "forward", "expected": [0, 0, 0, 0], "speed": [10, 10]},
    {"name": "turn_left", "expected": [1, 0, 0.5, 0], "speed": [-6, 6]},
    {"name": "turn_right", "expected": [1, 0.5, 0, 0], "speed": [6, -6]},
]


def focus(**params):
    return started(GoalFocus, {"goals": GOALS, **params})


def test_the_goal_whose_expectation_fits_the_body_takes_over_after_the_dwell():
    block = focus(min_dwell=3, hysteresis=0.1)
    body, calm = np.array([1.0, 0.0, 0.6, 0.0]), np.zeros(4)
    goals = [block.step(body, calm, -1, np.zeros(0))[0] for _ in range(4)]
    assert goals == [0, 0, 1, 1]
    goal, expected, speed, switched = block.step(np.zeros(4), calm, -1, np.zeros(0))
    assert goal == 1 and not switched  # the dwell starts again after a switch


def test_a_goal_that_cannot_cope_gives_way_to_the_best_other():
    block = focus(min_dwell=1, coping=-0.3)
    cannot = np.array([0.0, -0.5, 0.5, -0.4])
    goal, expected, speed, switched = block.step(
        np.array([0.2, 0.3, 0.0, 0.0]), cannot, -1, np.zeros(0)
    )
    assert (goal, switched) == (2, True)
    assert expected.tolist() == [1, 0.5, 0, 0] and speed.tolist() == [6, -6]


def test_a_suggested_goal_is_taken():
    block = focus(min_dwell=1)
    assert block.step(np.zeros(4), np.zeros(4), 2, np.zeros(0))[0] == 2


def test_a_suggestion_is_taken_at_once_and_the_body_may_take_the_goal_back():
    """Two controllers of one goal: a suggestion overrides the dwell; once it is the goal,
    the dwell and the body's fit rule again, so the two can fight (the paper's control
    schemes)."""
    block = focus(min_dwell=3, hysteresis=0.1)
    turn_body, calm, none = np.array([1.0, 0.0, 0.6, 0.0]), np.zeros(4), np.zeros(0)
    goals = [block.step(turn_body, calm, -1, none)[0] for _ in range(3)]
    assert goals == [0, 0, 1]  # the body's fit chose turn_left after the dwell
    goal, _, _, switched = block.step(turn_body, calm, 0, none)
    assert (goal, switched) == (0, True)  # the suggestion, one step into the new dwell
    goals = [block.step(turn_body, calm, 0, none)[0] for _ in range(3)]
    assert goals == [0, 0, 1]  # suggested all along, yet the body takes it back
    assert block.step(turn_body, calm, 0, none)[0] == 0  # and the suggestion again


def test_the_goal_port_names_the_goals():
    t = focus().outputs["goal"]
    assert t.labels == ("forward", "turn_left", "turn_right") and t.label_value("turn_left") == 1


def test_goal_focus_keeps_the_contract():
    check_block(GoalFocus, params={"goals": GOALS, "min_dwell": 2}, **FAST)


def test_goal_decision_merges_unexpected_pressure_into_the_goals_speeds():
    block, calm = started(GoalDecision), np.zeros(4)
    go = np.array([10.0, 10.0])
    assert block.step(np.array([0.5, 0, 0, 0]), np.zeros(4), go, calm) == (6, 6)
    assert block.step(np.array([0, 0.5, 0, 0]), np.zeros(4), go, calm) == (15, 5)
    wall = np.array([0, 0.5, 0, 0])  # a wall-following goal expects the wall at 0.5
    assert block.step(np.zeros(4), wall, np.array([9.0, 9.0]), calm) == (4, 14)  # back to it
    assert block.step(np.ones(4), np.zeros(4), np.array([20.0, 20.0]), calm) == (18, 18)


def test_the_internal_states_displeasure_urges_the_goal_on_but_leaves_the_steering():
    # the paper: the state systems influence goal decision directly
    block = started(GoalDecision, {"urgency": 0.5})
    go, left_pressed = np.array([10.0, 10.0]), np.array([0, 0.5, 0, 0])
    displeased, pleased = np.array([0, -1.0, 0, 0]), np.array([0, 1.0, 0, 0])
    assert block.step(np.zeros(4), np.zeros(4), go, displeased) == (15, 15)  # half again
    assert block.step(np.zeros(4), np.zeros(4), go, pleased) == (10, 10)  # pleasure: as is
    # the body's pressure steers as before (10 and -10 per unit), on the urged speed
    assert block.step(left_pressed, np.zeros(4), go, displeased) == (20, 10)
    assert block.step(np.zeros(4), left_pressed, go, displeased) == (10, 20)
    slowed = started(GoalDecision, {"urgency": -0.5})  # below 0: displeasure slows
    assert slowed.step(np.zeros(4), np.zeros(4), go, displeased) == (5, 5)
    assert started(GoalDecision).step(np.zeros(4), np.zeros(4), go, displeased) == (10, 10)


def test_goal_decision_keeps_the_contract():
    check_block(GoalDecision, **FAST)
