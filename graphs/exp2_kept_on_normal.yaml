name: exp2-kept-on-normal
description: >-
  exp2 whose tentative schemes are kept whenever the state is normal again in time, the
  plain reading of the paper's rule, even if their colours are still in view (the floor
  that came back into view as the robot turned away, say). Row of docs/design.md's table
  of differences: a scheme kept.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {kept_when: normal}}
