name: exp2-conceptual-state
description: >-
  exp2 whose conceptual level changes the internal state as well as goal focus, as the
  paper's per-step algorithm has it ("do second appraisal sequence ... change goal focus,
  change state"): the second sequence's coping joins the internal state's means as one more
  emotional process. Compare coverage and hit onsets with exp2's.
extends: exp2_schemes.yaml
connections:
  - conceptual.coping -> state.second_coping
