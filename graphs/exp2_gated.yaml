name: exp2-gated
description: >-
  exp2 with goal significance that gates: a process matters to the goal in focus only on a
  side that goal needs free (a side its expected body representation puts no pressure on),
  whatever its pleasantness; how much it then matters is still learned (association).
  Turning left, what is felt on the right or ahead is not significant, and coping does not
  count it. The body representation then loses the pressure on the sides a goal expects
  pressure on, and goal decision, which pulls towards an expected pressure that is not
  there, drives the robot into what it turns or follows: its hit onsets rise (compare
  hit_onsets with exp2's).
  Row of docs/design.md's table of differences: goal significance.
extends: exp2_schemes.yaml
connections:
  # each process's side, and the previous step's goal's expected body (as appraisal.goal)
  - processes.side -> appraisal.side
  - {from: focus.expected, to: appraisal.expected, delay: 1}
