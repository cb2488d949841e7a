name: exp2-tuned
description: >-
  exp2 as it was tuned before it followed the paper, kept to compare with:
  only the processes marked `teaches` (the danger signal, the movement) start a scheme
  (the paper: any strong displeasure); an illusion is written as it was learned, wherever
  its colours are now (the paper: avoid obstacles "from their position"); the second
  appraisal sequence changes goal focus but not the internal state (the paper: "change goal
  focus, change state"); goal decision reads the body representation alone (the paper: both
  state systems influence it); and a scheme is kept when the state is normal again in time,
  whether its colours are still in view or not, with the most of each body side while it
  waited, its illusion held 15 steps. Rows of docs/design.md's table of differences: schemes
  learn from strong displeasure, position, the second sequence, the state in goal decision,
  a scheme kept, the body a scheme keeps, illusions held.
extends: exp2_schemes.yaml
blocks:
  # front 1: every colour counts as ahead, so each illusion is written as it was learned;
  # a scheme kept on normal alone, with the most of the body while it waited, held 15 steps,
  # never dropped as the ground
  schemes: {params: {front: 1, kept_when: normal, body_of: waiting, hold: 15, ground: 1}}
  # the second sequence says nothing to the state: a process that is always 0 adds nothing
  # to the state's means
  silent_second: {type: constant, params: {value: [0, 0, 0, 0]}}
  decision: {params: {urgency: 0}}
connections:
  - processes.teaches -> schemes.teaches
  - appraisal.pleasantness -> schemes.pleasantness
  - silent_second.out -> state.second_coping
