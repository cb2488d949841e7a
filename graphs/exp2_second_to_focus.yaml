name: exp2-second-to-focus
description: >-
  exp2 whose second appraisal sequence changes goal focus but not the internal state (the
  paper: "change goal focus, change state"). Measures what the second sequence's coping
  does to the state. Row of docs/design.md's table of differences: the second sequence.
extends: exp2_schemes.yaml
blocks:
  # the second sequence says nothing to the state: a process that is always 0 adds nothing
  # to the state's means
  silent_second: {type: constant, params: {value: [0, 0, 0, 0]}}
connections:
  - silent_second.out -> state.second_coping
