"""The generic blocks: each keeps the block contract and does what its docstring says."""

from __future__ import annotations

import numpy as np
import pytest

from appraisal_flow.blocks.generic import Constant, Gain, Hold, Largest, Probe, Sum, Threshold
from appraisal_flow.core.block import block_class, registered_blocks
from appraisal_flow.core.ports import PortType, Scalar, Vector
from appraisal_flow.testing import build_block, check_block

GENERIC = {
    "constant": Constant,
    "gain": Gain,
    "sum": Sum,
    "largest": Largest,
    "hold": Hold,
    "threshold": Threshold,
    "probe": Probe,
}
FAST = {"steps": 12, "max_examples": 15}


def started(cls, input_types=None, **params):
    """A built block with its ports resolved, reset with seed 0."""
    block = build_block(cls, params or None, input_types)
    block.reset(np.random.default_rng(0))
    return block


# -- the contract ---------------------------------------------------------------------


@pytest.mark.parametrize("cls", [c for c in GENERIC.values() if c is not Largest], ids=str)
def test_generic_block_keeps_the_contract_on_scalars(cls):
    check_block(cls, **FAST)


@pytest.mark.parametrize(
    "cls", [Gain, Sum, Largest, Hold, Threshold, Probe], ids=lambda c: c.__name__
)
def test_generic_block_keeps_the_contract_on_vectors(cls):
    signals = {n: Vector(4) for n, p in cls.input_ports.items() if p.type.shape is None}
    check_block(cls, input_types=signals, **FAST)


BOUNDED = {  # input types and params under which an output leaves its declared range
    Gain: ({"in": Scalar(0, 1)}, {"k": 2.0}),  # k * in leaves [0, 1]
    Sum: ({"a": Scalar(0, 1), "b": Scalar(0, 1)}, {}),  # a + b leaves a's range
    Hold: ({"in": Scalar(0.5, 1)}, {"initial": 0.0}),  # initial is outside in's range
}


@pytest.mark.parametrize("cls", BOUNDED, ids=lambda c: c.__name__)
def test_generic_block_output_bounds_hold_for_bounded_inputs(cls):
    input_types, params = BOUNDED[cls]
    check_block(cls, params=params, input_types=input_types, steps=3, max_examples=5)


def test_generic_blocks_are_registered_under_their_short_names():
    known = registered_blocks()
    for name, cls in GENERIC.items():
        assert known[name] is cls
        assert block_class(name) is cls


# -- constant -------------------------------------------------------------------------


def test_constant_gives_its_float_value_every_step():
    block = started(Constant, value=2.5)
    assert block.outputs["out"] == Scalar(2.5, 2.5)  # its range travels with it
    assert [block.step() for _ in range(3)] == [2.5, 2.5, 2.5]


def test_constant_with_a_list_is_a_vector_of_that_length():
    block = started(Constant, value=[1.0, -2.0, 3.0])
    assert block.outputs["out"] == Vector(3, -2.0, 3.0)
    np.testing.assert_array_equal(block.step(), [1.0, -2.0, 3.0])


# -- gain -----------------------------------------------------------------------------


def test_gain_multiplies_a_scalar_by_k():
    assert started(Gain, k=-3.0).step(2.0) == -6.0


def test_gain_multiplies_a_vector_elementwise_and_keeps_its_shape_not_its_range():
    block = started(Gain, {"in": Vector(3, low=0)}, k=0.5)
    assert block.outputs["out"] == Vector(3)
    np.testing.assert_array_equal(block.step(np.array([2.0, 4.0, 6.0])), [1.0, 2.0, 3.0])


# -- sum ------------------------------------------------------------------------------


def test_sum_weighs_each_input():
    assert started(Sum, wa=2.0, wb=-1.0).step(3.0, 4.0) == 2.0


def test_sum_of_vectors_has_the_shape_of_a():
    block = started(Sum, {"a": Vector(2), "b": Vector(2)})
    assert block.outputs["out"].shape == (2,)
    np.testing.assert_array_equal(block.step(np.ones(2), np.arange(2.0)), [1.0, 2.0])


# -- hold -----------------------------------------------------------------------------


def test_hold_gives_initial_until_the_first_sample():
    block = started(Hold, initial=7.0)
    assert block.step(1.0, False) == 7.0
    assert block.step(2.0, False) == 7.0


def test_hold_keeps_last_sample_until_when_is_true():
    block = started(Hold)
    outputs = [
        block.step(x, when)
        for x, when in [(1.0, True), (2.0, False), (3.0, False), (4.0, True), (5.0, False)]
    ]
    assert outputs == [1.0, 1.0, 1.0, 4.0, 4.0]


def test_hold_state_round_trips_through_state_dict():
    block = started(Hold, {"in": Vector(2)})
    block.step(np.array([1.0, 2.0]), True)
    copy = started(Hold, {"in": Vector(2)})
    copy.load_state(block.state_dict())
    np.testing.assert_array_equal(copy.step(np.zeros(2), False), [1.0, 2.0])


# -- threshold ------------------------------------------------------------------------


def test_threshold_is_strictly_above_the_level_by_default():
    block = started(Threshold, level=1.0)
    assert [block.step(x) for x in (0.5, 1.0, 1.5)] == [False, False, True]


def test_threshold_below_flips_the_comparison():
    block = started(Threshold, level=1.0, above=False)
    assert [block.step(x) for x in (0.5, 1.0, 1.5)] == [True, False, False]


def test_threshold_of_a_vector_is_a_bool_vector():
    block = started(Threshold, {"in": Vector(3)})
    assert block.outputs["out"] == PortType("bool", (3,))
    np.testing.assert_array_equal(block.step(np.array([-1.0, 0.0, 1.0])), [False, False, True])


# -- probe ----------------------------------------------------------------------------


def test_probe_history_is_oldest_first_and_keeps_only_depth_values():
    block = started(Probe, depth=3)
    for x in range(5):
        block.step(float(x))
    np.testing.assert_array_equal(block.history(), [2.0, 3.0, 4.0])


def test_probe_state_round_trips_through_state_dict():
    block = started(Probe, {"in": Vector(2)}, depth=4)
    for x in range(6):
        block.step(np.full(2, float(x)))
    copy = started(Probe, {"in": Vector(2)}, depth=4)
    copy.load_state(block.state_dict())
    np.testing.assert_array_equal(copy.history(), block.history())
    assert copy.history().shape == (4, 2)


# -- largest --------------------------------------------------------------------------


def test_largest_gives_the_largest_entry_and_never_less_than_its_floor():
    block = started(Largest, {"in": Vector(3, -1, 1)}, floor=0.0)
    assert block.step(np.array([-0.5, 0.25, 0.75])) == 0.75
    assert block.step(np.array([-0.5, -0.25, -0.75])) == 0.0
    assert (block.outputs["out"].low, block.outputs["out"].high) == (0.0, 1.0)
