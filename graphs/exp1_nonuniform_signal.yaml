name: exp1-nonuniform-signal
description: >-
  A non-uniform signal (the paper's discussion, which says it "makes the robot follow the
  walls"): only the left half of the front sensors can signal a hit. It does not follow
  walls here: an obstacle met on the right gives no hit, so no reflex and nothing learned,
  and the default forward motion keeps the robot pressed against it, pinned for good (in
  the city every seed of sweeps/exp1_failures from 20,000 steps on, moving along a wall
  on 1% of its steps or fewer; docs/reproduction/exp1.md). The paper's "no signal", on one
  side.
  Row of docs/design.md's table of differences: wall following.
extends: exp1_reflex_association.yaml
blocks:
  hits: {params: {sensors: [left_half], sides: [1, 1, 0]}}
