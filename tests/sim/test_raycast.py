"""The camera row's ray caster: what it leaves out to save time changes no hit."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from appraisal_flow.sim.raycast import Fan, Solids
from appraisal_flow.sim.world import Element

REACH = 0.12  # m


def solid(kind, x, y, a, b, yaw):
    shape = {"radius": a / 2} if kind == "cylinder" else {"size": [a, b], "yaw_deg": yaw}
    return Element.model_validate({"kind": kind, "center": [x, y], "color": "#808080", **shape})


def fan_of_rays(heading, half_width_deg, slope_deg, width):
    """A camera row's rays: ``width`` of them across the half width, all ``slope`` down."""
    across = np.radians(np.linspace(-half_width_deg, half_width_deg, width)) + heading
    down = math.radians(slope_deg)
    rays = np.stack(
        [
            np.cos(across) * math.cos(down),
            np.sin(across) * math.cos(down),
            np.full(width, -math.sin(down)),
        ],
        axis=1,
    )
    return rays / np.linalg.norm(rays, axis=1, keepdims=True)


solids = st.lists(
    st.builds(
        solid,
        st.sampled_from(["box", "wall", "plate", "cylinder"]),
        st.floats(-0.2, 0.2),
        st.floats(-0.2, 0.2),
        st.floats(0.004, 0.3),
        st.floats(0.004, 0.3),
        st.floats(0, 360),
    ),
    min_size=1,
    max_size=8,
)


@settings(max_examples=200, deadline=None)
@given(
    solids,
    st.floats(-math.pi, math.pi),
    st.floats(1, 80),
    st.floats(1, 60),
    st.integers(2, 40),
)
def test_every_solid_a_ray_meets_within_reach_is_among_those_facing_the_fan(
    elements, heading, half_width_deg, slope_deg, width
):
    world = Solids(elements)
    dirs = fan_of_rays(heading, half_width_deg, slope_deg, width)
    origin = np.array([0.0, 0.0, 0.04])
    distance, index = world.cast(origin, dirs, REACH, list(range(len(elements))))
    met = set(index[distance <= REACH].tolist())
    fan = Fan.of(dirs)
    assert fan is not None
    assert met <= set(world.facing(origin, REACH, fan.wedge(origin, REACH)))


def test_a_solid_behind_or_beside_the_camera_is_not_tested():
    behind = solid("box", -0.05, 0.0, 0.02, 0.02, 0)
    beside = solid("box", 0.0, 0.06, 0.02, 0.02, 0)
    ahead = solid("box", 0.06, 0.0, 0.02, 0.02, 0)
    world = Solids([behind, beside, ahead])
    dirs = fan_of_rays(0.0, 29, 30, 160)
    origin = np.array([0.0, 0.0, 0.04])
    assert world.near(origin, REACH) == [0, 1, 2]
    assert world.facing(origin, REACH, Fan.of(dirs).wedge(origin, REACH)) == [2]
    turned = Fan.of(dirs).turned(math.cos(math.pi), math.sin(math.pi))
    assert world.facing(origin, REACH, turned.wedge(origin, REACH)) == [0]


def test_rays_spanning_half_a_turn_have_no_fan():
    assert Fan.of(fan_of_rays(0.0, 89, 10, 9)) is None
    assert Fan.of(fan_of_rays(0.0, 30, 89, 9)) is None  # nearly straight down


def test_the_camera_row_is_the_same_when_nothing_is_left_out(env_for):
    """Along a wander of the city, with and without the wedge."""
    from appraisal_flow.sim import load_world

    env = env_for(load_world("city"))
    fan = env._row_fan
    for step in range(300):
        env.sense()
        env.set_motors(*((-10, 10) if env.ir[:6].max() > 300 else (20, 16)))
        env.act()
        env._row_fan, env._row_heading, env._row_cache = fan, None, None
        culled = env.camera_row()
        env._row_fan, env._row_heading, env._row_cache = None, None, None
        assert (env.camera_row() == culled).all(), f"step {step}"
    env._row_fan = fan
