"""fuzzy_art: categories made as readings are met, within the vigilance, kept in state."""

import numpy as np
import pytest
from pydantic import ValidationError

from appraisal_flow.blocks.categories import FuzzyArt
from appraisal_flow.sim.robot import load_robot
from appraisal_flow.testing import build_block, check_block
from tests.support import cli

KHEPERA_IR = {"ir": load_robot().observations()["ir"]}  # 8 readings, 0..1023, front = 6


def art(**params) -> FuzzyArt:
    block = build_block(FuzzyArt, params, KHEPERA_IR)
    block.reset(np.random.default_rng(0))
    return block


def reading(front: list[float]) -> np.ndarray:
    return np.array([*front, 0.0, 0.0])  # the two rear sensors are not in front


def test_the_first_reading_makes_the_first_category():
    block = art()
    assert block.step(reading([0] * 6)) == (0, True, 1)
    assert block.step(reading([0] * 6)) == (0, False, 1)


def test_a_reading_within_the_vigilance_joins_and_one_beyond_it_makes_a_new_category():
    block = art(vigilance=0.9)  # match >= 0.9: summed distance at most 0.6 of a full range
    block.step(reading([0] * 6))
    assert block.step(reading([0.5 * 1023, 0, 0, 0, 0, 0])) == (0, False, 1)
    assert block.step(reading([1023, 1023, 0, 0, 0, 0])) == (1, True, 2)


def test_fast_learning_widens_the_category_to_cover_what_it_took():
    block = art(vigilance=0.5, rate=1.0)
    block.step(reading([0] * 6))
    block.step(reading([1023, 0, 0, 0, 0, 0]))
    w = block.weights[0]
    assert w[0] == 0 and w[6] == 0  # a in [0, 1] and 1 - a in [0, 1] for the first sensor
    assert block.step(reading([512, 0, 0, 0, 0, 0]))[:2] == (0, False)


def test_once_every_category_is_made_the_best_choice_takes_the_reading():
    block = art(vigilance=1.0, categories=2)
    outputs = [block.step(reading([v] * 6)) for v in (0, 1023, 300)]
    assert [o[1] for o in outputs] == [True, True, False]
    assert outputs[2][0] in (0, 1) and outputs[2][2] == 2


@pytest.mark.parametrize("params", [{"vigilance": 0}, {"vigilance": 1.5}, {"categories": 0}])
def test_params_outside_their_range_are_refused(params):
    with pytest.raises(ValidationError):
        FuzzyArt.Params(**params)


def test_fuzzy_art_keeps_the_block_contract():
    check_block(FuzzyArt, input_types=KHEPERA_IR, steps=60, max_examples=30)
    check_block(FuzzyArt, {"categories": 3, "vigilance": 0.99}, KHEPERA_IR, steps=60)


def textbook_category(weights: np.ndarray, coded: np.ndarray, vigilance: float) -> int | None:
    """The category Fuzzy ART's search picks: categories in order of choice (ties by index),
    the first whose match reaches the vigilance; None when none does."""
    overlap = np.minimum(coded, weights).sum(axis=1)
    order = np.argsort(-(overlap / (0.001 + weights.sum(axis=1))), kind="stable")
    fits = [j for j in order if overlap[j] / coded.sum() >= vigilance]
    return int(fits[0]) if fits else None


def test_each_reading_goes_to_the_category_the_textbook_search_picks():
    rng = np.random.default_rng(3)
    block = art(vigilance=0.8, rate=0.5, categories=500)
    for _ in range(400):
        front = rng.choice([0.0, 200.0, 700.0, 1023.0], size=6) * rng.random(6)
        a = front / 1023
        coded = np.concatenate([a, 1 - a])
        weights = block.weights[: block.made].copy()
        expected = textbook_category(weights, coded, 0.8) if block.made else None
        category, created, _ = block.step(reading(list(front)))
        assert category == (block.made - 1 if expected is None else expected)
        assert created == (expected is None)
        assert block.sizes[category] == pytest.approx(block.weights[category].sum())


@pytest.mark.parametrize(
    ("setting", "words"),
    [
        ("art.vigilance=0", "param 'vigilance'"),
        ("art.vigilance=1.5", "param 'vigilance'"),
        ("art.categories=0", "param 'categories'"),
    ],
)
def test_exp1_art_refuses_a_vigilance_outside_0_1_or_no_categories_at_the_command_line(
    setting, words
):
    result = cli("validate", "exp1-art", "--set", setting)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert result.stderr.startswith("<command line>") and words in result.stderr
