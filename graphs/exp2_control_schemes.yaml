name: exp2-control-schemes
description: >-
  The paper's first attempt at the schematic level: a matching scheme changes the goal
  directly (suggests its goal to goal focus, every step it matches) instead of writing the
  body representation. Goal focus takes a suggested goal at once, and its own rules (the
  dwell, the body's fit) may take it back: two controllers of one goal. The paper found it
  unstable: "the robot unable to come back to its initial goal or to continue the
  obstacle avoidance behavior".
  Row of docs/design.md's table of differences: control schemes.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {acts_on: goal}}
connections:
  - schemes.suggest -> focus.suggest
