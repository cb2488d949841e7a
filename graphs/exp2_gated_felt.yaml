name: exp2-gated-felt
description: >-
  exp2-gated whose body representation still feels every process: goal significance gates
  what the internal state and coping count (a process matters only to a goal that needs
  its side free), and a second goal significance, the same association ungated, writes the
  body representation, so the pressure a goal expects (the obstacle ahead of a turn, the
  wall beside a wall-following goal) is felt and goal decision does not drive into it.
  Compare hit_onsets with exp2-gated's and the targets with exp2's.
  Row of docs/design.md's table of differences: goal significance.
extends: exp2_gated.yaml
blocks:
  felt: {type: goal_significance, params: {goals: 5}}   # no side, no expected: every process
connections:
  - appraisal.pleasantness -> felt.pleasantness
  - {from: focus.goal, to: felt.goal, delay: 1}
  - felt.significance -> body.significance   # replaces exp2's appraisal.significance
