name: exp2-no-ground
description: >-
  exp2 in which no scheme is dropped as the ground: a scheme that matches nearly every step
  (the floor's colour, kept where walls filled the camera's view) stays as long as the
  displeasures it sees reinforce it. Measures what the ground rule (a project addition) does.
  Row of docs/design.md's table of differences: the ground.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {ground: 1}}
