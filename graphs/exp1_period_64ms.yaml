name: exp1-period-64ms
description: >-
  exp1 with a control period of 64 ms in place of 32 ms (the paper gives none), for the
  sensitivity study of Figure 3's claims: the same turn angles (a front turn of 9 steps,
  as 18 steps at 32 ms), each hit half as many hit steps, so half as many reinforcements.
  Row of docs/design.md's table of differences: the open choices.
extends: exp1_reflex_association.yaml
dt: 0.064
blocks:
  reflex: {params: {front_turn_steps: 9}}
