"""Figure 3's claims (appraisal_flow/reports/figure3.py): each measure on data whose answer
is known, the claims section's errors located in the sweep file, and exp1's world."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from appraisal_flow.cli import graph_path, main
from appraisal_flow.core.spec import load_graph
from appraisal_flow.reports.figure3 import (
    halved_at,
    learned_by_side,
    pinned,
    plateaux,
    tail_slope,
    wall_following,
)
from appraisal_flow.sim import load_world

# -- plateaux --------------------------------------------------------------------------------


def test_plateaux_finds_three_known_levels_in_poisson_noise():
    """Three levels of hits per window (80, 50, 25: counts, noisier when higher), found with
    their edges in 95 of 100 seeded series (a statistical method: not in every one)."""
    right = 0
    for seed in range(100):
        rng = np.random.default_rng(seed)
        hits = np.concatenate([rng.poisson(80, 30), rng.poisson(50, 40), rng.poisson(25, 30)])
        found = plateaux(hits, penalty=3.0, min_windows=3)
        edges = [j for _, j, _ in found]
        right += len(found) == 3 and abs(edges[0] - 30) <= 2 and abs(edges[1] - 70) <= 2
    assert right >= 95
    found = plateaux(np.repeat([80, 50, 25], [30, 40, 30]), penalty=3.0, min_windows=3)
    assert found == [(0, 30, 80.0), (30, 70, 50.0), (70, 100, 25.0)]


def test_plateaux_finds_one_level_in_flat_noise_and_in_zeros():
    flat = sum(
        len(plateaux(np.random.default_rng(seed).poisson(40, 100), 3.0, 3)) == 1
        for seed in range(100)
    )
    assert flat >= 95
    assert plateaux(np.zeros(20), penalty=3.0) == [(0, 20, 0.0)]


def test_a_long_stretch_of_zeros_does_not_make_every_small_change_a_plateau():
    """A robot pinned for half its run: the zeros' differences are all 0, and the noise is
    taken as at least a Poisson count's, so the hits before it stay one plateau."""
    rng = np.random.default_rng(6)
    hits = np.concatenate([rng.poisson(25, 50), np.zeros(50)])
    assert [(i, j) for i, j, _ in plateaux(hits, penalty=3.0, min_windows=3)] == [
        (0, 50),
        (50, 100),
    ]


def test_a_larger_penalty_never_finds_more_plateaux_and_segments_are_long_enough():
    rng = np.random.default_rng(5)
    decay = 80 * np.exp(-np.arange(100) / 30) + rng.normal(0, 3, 100)
    counts = [len(plateaux(decay, penalty=p, min_windows=4)) for p in (1, 3, 10, 100)]
    assert counts == sorted(counts, reverse=True) and counts[0] > counts[-1]
    assert all(j - i >= 4 for i, j, _ in plateaux(decay, penalty=1, min_windows=4))


# -- side before front, the tail ---------------------------------------------------------------


def test_halved_at_is_the_first_window_end_whose_rolling_mean_is_half_the_start():
    ends = np.arange(1, 21) * 10_000
    rate = np.array([10.0] * 10 + [4.0] * 10)
    # rolling means of 5 windows: windows 9-13 (10, 4, 4, 4, 4: 5.2) are not yet at half of
    # 10, windows 10-14 (all 4) are, and window 14 ends at 150,000
    assert halved_at(rate, ends) == 150_000
    assert halved_at(np.full(20, 10.0), ends) is None
    assert halved_at(np.zeros(20), ends) is None


def test_tail_slope_is_negative_for_a_falling_tail_and_flat_for_a_flat_one():
    slope, se = tail_slope(np.linspace(100, 0, 101), 0.3)
    assert slope == pytest.approx(-1.0) and se == pytest.approx(0.0, abs=1e-9)
    slope, se = tail_slope(np.r_[np.linspace(100, 0, 70), np.zeros(30)], 0.3)
    assert slope == pytest.approx(0.0)


# -- pinned for good --------------------------------------------------------------------------


def windows(stuck, hits, size=10_000):
    n = len(stuck)
    starts = np.arange(n) * size
    return pd.DataFrame(
        {"step_start": starts, "step_end": starts + size, "stuck_steps": stuck, "hit_onsets": hits}
    )


def test_pinned_for_good_is_the_start_of_the_last_run_of_fully_stuck_windows_with_no_hit():
    full = 10_000
    table = windows([0, full, full, 0, 3_000, full, full, full], [5, 0, 0, 4, 2, 0, 0, 0])
    assert pinned(table) == (50_000, 5)


def test_a_window_with_a_hit_or_a_free_step_is_not_pinned():
    full = 10_000
    assert pinned(windows([full, full, full], [0, 0, 1])) == (None, 2)
    assert pinned(windows([full, full, full - 1], [0, 0, 0])) == (None, 2)
    # a shorter last window counts its own steps
    table = windows([10_000, 4_000], [0, 0])
    table.loc[1, "step_end"] = 14_000
    assert pinned(table) == (0, 2)


# -- wall following ---------------------------------------------------------------------------

WALL = {"kind": "wall", "solid": True, "center": [0.0, 0.5], "size": [2.0, 0.02], "yaw_deg": 0}
POST = {"kind": "cylinder", "solid": True, "center": [0.0, -0.5], "radius": 0.02}
ZONE = {"kind": "river", "solid": False, "center": [0.0, 0.0], "size": [2.0, 2.0]}


def pose(x, y, theta, distance=0.0025, spinning=False):
    n = len(x)
    return {
        "supervisor.x": np.asarray(x, float),
        "supervisor.y": np.asarray(y, float),
        "supervisor.theta": np.asarray(theta, float),
        "supervisor.distance": np.full(n, distance),
        "supervisor.spinning": np.full(n, spinning),
    }


def test_driving_east_under_a_wall_follows_it_on_the_left():
    # the wall's lower face is at y = 0.49; the centre 0.04 below it, the edge 0.0125 off
    x = np.linspace(-0.5, 0.5, 100)
    walk = pose(x, np.full(100, 0.45), np.zeros(100))
    assert wall_following(walk, [WALL, ZONE], 0.0275, 0.03) == (1.0, 0.0)
    back = pose(x[::-1], np.full(100, 0.45), np.full(100, np.pi))  # driving west: on the right
    assert wall_following(back, [WALL], 0.0275, 0.03) == (0.0, 1.0)


def test_heading_at_the_wall_far_from_it_or_spinning_by_it_is_not_following():
    x = np.linspace(-0.5, 0.5, 100)
    at_it = pose(x, np.full(100, 0.45), np.full(100, np.pi / 2))
    far = pose(x, np.zeros(100), np.zeros(100))
    spinning = pose(x, np.full(100, 0.45), np.zeros(100), distance=0.0, spinning=True)
    for walk in (at_it, far, spinning):
        assert wall_following(walk, [WALL], 0.0275, 0.03) == (0.0, 0.0)


def test_a_post_and_a_turned_box_are_followed_by_their_nearest_point():
    # passing the post at x = 0 with it on the right (south of the path), 0.02 from the edge
    walk = pose([0.0], [-0.5 + 0.02 + 0.0275 + 0.02], [0.0])
    assert wall_following(walk, [POST], 0.0275, 0.03) == (0.0, 1.0)
    # a wall turned 90 degrees is a north-south wall at x = 0: driving north east of it, it
    # is on the left
    turned = {**WALL, "center": [0.0, 0.0], "yaw_deg": 90}
    walk = pose([0.05], [0.0], [np.pi / 2])
    assert wall_following(walk, [turned], 0.0275, 0.03) == (1.0, 0.0)


# -- the matrix replayed by side -----------------------------------------------------------------


def test_learned_rows_are_counted_for_the_side_of_the_hit_that_passed_the_threshold():
    # steps: config (read one step later), motor, hit, side; threshold 1: a row is learned
    # at its second reinforcement of one motor configuration
    config = [3, 3, 3, 5, 5, 5, 5]
    motor = [0, 7, 7, 0, 9, 9, 9]
    hit = [False, True, True, False, True, True, False]
    side = [0, 1, 1, 0, 0, -1, 0]
    learned = [0, 0, 1, 1, 1, 2, 2]
    trace = {
        "quantizer.config": config,
        "reflex.config": motor,
        "hits.hit": hit,
        "hits.side": side,
        "matrix.learned": learned,
    }
    rows = learned_by_side(trace, increment=1, threshold=1, ceiling=65535, motors=25)
    assert rows[1].tolist() == [2] and rows[-1].tolist() == [5] and rows[0].tolist() == []


def test_a_replay_that_disagrees_with_the_matrix_gives_none():
    trace = {
        "quantizer.config": [1, 1, 1],
        "reflex.config": [2, 2, 2],
        "hits.hit": [True, True, True],
        "hits.side": [1, 1, 1],
        "matrix.learned": [0, 0, 0],
    }
    assert learned_by_side(trace, increment=1, threshold=1, ceiling=65535, motors=25) is None


# -- the claims section: checked where the sweep file is read ------------------------------------

BAD_CLAIMS = {  # the claims section's line 7 of the sweep file
    "unknown_method": ("  changepoint: pelt\n", "changepoint"),
    "negative_penalty": ("  penalty: -1\n", "penalty"),
    "unknown_key": ("  plateaus: 3\n", "plateaus"),
}


@pytest.mark.parametrize("name", BAD_CLAIMS)
def test_a_bad_claims_section_exits_2_at_its_line_and_writes_nothing(tmp_path, capsys, name):
    text, words = BAD_CLAIMS[name]
    path = tmp_path / "sweep.yaml"
    path.write_text(f"graph: exp1\nsteps: 10\nseeds: 0\nvariants:\n  - name: a\nclaims:\n{text}")
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith(f"{path}:7:"), first
    assert words in first
    assert not (tmp_path / "out").exists()


def test_a_sensitivity_axis_naming_a_param_exp1_lacks_exits_2_at_its_line(tmp_path, capsys):
    path = tmp_path / "sweep.yaml"
    path.write_text(
        "graph: exp1\nsteps: 10\nseeds: 0\nvariants:\n  - name: defaults\n"
        "  - name: slow\n    set: {selector.speed: 5}\n"
    )
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith(f"{path}:7:") and "speed" in first, first
    assert not (tmp_path / "out").exists()


def test_sweep_report_writes_the_claims_after_the_sweeps_part(tmp_path, capsys):
    path = tmp_path / "tiny.yaml"
    path.write_text("graph: exp1\nsteps: 400\nseeds: 0-1\nclaims: {penalty: 3}\n")
    out, page = tmp_path / "tiny", tmp_path / "page.md"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    report = ["sweep-report", str(out), "--markdown", str(page), "--allow-dirty"]  # a test tree
    assert main([*report, "--golden-steps", "100"]) == 0
    text = page.read_text()
    assert text.index("<!-- /sweep-report tiny -->") < text.index("<!-- claims tiny:")
    part = text.split("<!-- claims tiny:")[1].split("<!-- /claims tiny -->")[0]
    assert "| base-s0 |" in part and "| base-s1 |" in part and "| base | 2 |" in part
    assert "(img/tiny_sides.png)" in part and (tmp_path / "img" / "tiny_sides.png").is_file()
    # made again, the part is replaced, not repeated
    assert main([*report, "--golden-steps", "100"]) == 0
    assert page.read_text().count("<!-- claims tiny:") == 1
    # a claims section broken in sweep.json is an error there, and the page is left alone
    info = json.loads((out / "sweep.json").read_text())
    info["claims"]["changepoint"] = "by-eye"
    (out / "sweep.json").write_text(json.dumps(info))
    before = page.read_text()
    capsys.readouterr()
    assert main(report) == 2
    assert "sweep.json" in capsys.readouterr().err and page.read_text() == before


# -- exp1's world -------------------------------------------------------------------------------


def test_exp1_runs_in_the_city_without_its_plates_and_no_signal_in_the_city_with_them():
    assert load_graph(graph_path("exp1")).world == "city_no_plates"
    assert load_graph(graph_path("exp1-no-signal")).world == "city"
    city, plain = load_world("city"), load_world("city_no_plates")
    kept = [e for e in city.elements if e.kind != "plate"]
    assert any(e.kind == "plate" for e in city.elements)
    assert [e.model_dump() for e in plain.elements] == [e.model_dump() for e in kept]
    assert (plain.size, plain.starts, plain.start) == (city.size, city.starts, city.start)
