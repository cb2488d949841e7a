"""The supervisor's obstacle count: solids and forbidden zones within a radius of the robot's
centre, exact, on worlds whose counts are known by construction; and the free floor's."""

from __future__ import annotations

import numpy as np
import pytest

from appraisal_flow.sim import load_world
from appraisal_flow.sim.supervisor import NEAR_RADIUS, Nearby, gaps
from tests.sim.conftest import drive, make_world

# a 1 m walled square (its four border walls are obstacles too) with one of each kind: a box
# east of the centre, a park west, a cylinder north, a street south (not an obstacle)
BOX = {"kind": "box", "center": [0.3, 0.0], "size": [0.1, 0.1], "color": "#808080"}
PARK = {"kind": "green", "center": [-0.3, 0.0], "size": [0.1, 0.1], "color": "#2ca02c"}
PILLAR = {"kind": "cylinder", "center": [0.0, 0.3], "radius": 0.05, "color": "#ff0000"}
STREET = {"kind": "street", "center": [0.0, -0.3], "size": [0.6, 0.1], "color": "#404040"}
WORLD = make_world(BOX, PARK, PILLAR, STREET)

# points and the obstacles within 0.15 m of each, counted by hand
KNOWN = [
    ((0.0, 0.0), 0),  # 0.25 m from the box, the park and the pillar, 0.5 m from each wall
    ((0.17, 0.0), 1),  # the box's west face 0.08 m away
    ((0.40, 0.0), 2),  # the box (0.05 m) and the east wall (0.1 m)
    ((-0.3, 0.0), 1),  # inside the park: it counts
    ((0.0, -0.3), 0),  # on the street: nothing (the south wall is 0.2 m away)
    ((0.45, 0.45), 2),  # a corner: the north and east walls
    ((0.0, 0.11), 1),  # the pillar's edge 0.14 m away
    ((0.0, 0.09), 0),  # 0.16 m: not
    ((0.25 - 0.1499, 0.0), 1),  # just within the box's radius, on a cell's edge
    ((0.25 - 0.1501, 0.0), 0),  # just outside it
]


def nearby(world, radius: float = NEAR_RADIUS) -> Nearby:
    return Nearby(world.border_walls() + world.solids, world.forbidden_zones, world.size, radius)


@pytest.mark.parametrize(("point", "count"), KNOWN)
def test_the_count_is_the_obstacles_within_the_radius_by_construction(point, count):
    assert nearby(WORLD).count(*point) == count


def test_the_count_is_the_exact_one_everywhere_on_a_floor_with_turned_shapes():
    world = load_world("city")  # a plate turned by 20 degrees, buildings, a river, parks
    for radius in (0.01, NEAR_RADIUS, 0.4):
        near = nearby(world, radius)
        rng = np.random.default_rng(7)
        x, y = rng.uniform(-0.8, 0.8, (2, 20_000))  # off the floor's edges too
        exact = sum((gaps(e, x, y) <= radius).astype(int) for e in near.obstacles)
        assert [near.count(a, b) for a, b in zip(x.tolist(), y.tolist())] == exact.tolist()


def test_a_run_records_the_count_at_every_step_where_the_robot_is(env_for):
    env = env_for(make_world(BOX, PARK, PILLAR, STREET, x=0.0, y=0.0))
    drive(env, 0, 0, 5)
    assert env.ground_truth()["obstacles_near"].tolist() == [0] * 5
    env.take_records()
    drive(env, 20, 20, 120)  # east, into the box
    truth = env.ground_truth()
    x, y, near = truth["x"], truth["y"], truth["obstacles_near"]
    assert near.dtype == env.records()["obstacles_near"].dtype
    assert near.tolist() == [nearby(WORLD).count(a, b) for a, b in zip(x, y)]
    assert near[0] == 0 and near[-1] == 1  # from the open middle to the box's face
    assert near[x < 0.25 - NEAR_RADIUS].max() == 0 and near[x > 0.11].min() == 1


def test_a_radius_set_for_the_run_counts_from_then_on_and_gives_the_free_floors_count(env_for):
    env = env_for(make_world(BOX, PARK, PILLAR, STREET))
    counted = env.count_obstacles(0.3)
    assert counted["obstacle_radius"] == 0.3
    assert counted["obstacles_uniform"] == nearby(WORLD, 0.3).uniform(env.spec.radius)
    drive(env, 0, 0, 3)
    assert env.ground_truth()["obstacles_near"].tolist() == [3] * 3  # box, park, pillar
    assert env.count_obstacles(None)["obstacle_radius"] == NEAR_RADIUS


def test_the_free_floors_count_averages_the_places_a_robot_fits():
    # an empty walled square: a wall within the radius along either axis, where the robot's
    # centre can be (at least its radius from the walls): 2 (R - c) / (1/2 - c) on average
    empty, radius, clearance = make_world(), 0.15, 0.0275
    expected = 2 * (radius - clearance) / (0.5 - clearance)
    assert nearby(empty, radius).uniform(clearance) == pytest.approx(expected, abs=0.01)
    # a park over the south 80 %: only the strip north of it is free floor, where the park
    # counts within 0.15 m of its edge (y <= 0.45), the north wall from y >= 0.35, and the
    # east or west wall where |x| >= 0.35
    park = {"kind": "green", "center": [0.0, -0.1], "size": [1.0, 0.8], "color": "#2ca02c"}
    free_y, free_x = 0.2 - clearance, 0.5 - clearance
    expected = 0.15 / free_y + (free_y - 0.05) / free_y + (free_x - 0.35) / free_x
    assert nearby(make_world(park), radius).uniform(clearance) == pytest.approx(expected, abs=0.02)
    assert nearby(empty, radius).uniform(0.5) is None  # the robot fits nowhere
