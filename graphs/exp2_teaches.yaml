name: exp2-teaches
description: >-
  exp2 whose schemes are started only by the displeasure of the processes marked `teaches`
  (the danger signal and the movement), the other sentence of the paper ("This change is a
  consequence of either a danger signal, or an internal appraisal (evaluation of the movement
  based on the motor commands)"), where exp2 learns on every strong displeasure. Row of
  docs/design.md's table of differences: schemes learn from strong displeasure.
extends: exp2_schemes.yaml
connections:
  - processes.teaches -> schemes.teaches
  - appraisal.pleasantness -> schemes.pleasantness
