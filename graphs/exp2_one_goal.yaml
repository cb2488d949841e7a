name: exp2-one-goal
description: >-
  The paper's other failure of goal focus: "the robot always remains on the same goal".
  A goal changes only when the robot cannot cope at all (internal coping at -1) or when
  another goal fits the body better by more than any fit can (hysteresis 1): after a few
  early changes, which the second appraisal level still makes, the robot keeps one goal
  and its coverage collapses. Compare goal_switches and free_cells_visited with exp2's.
  Row of docs/design.md's table of differences: goal focus.
extends: exp2_schemes.yaml
blocks:
  focus: {params: {coping: -1.0, hysteresis: 1.0}}
