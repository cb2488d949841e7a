name: exp2-no-hold
description: >-
  exp2 whose illusions last only while their colours are seen: the turn a scheme starts ends
  when the colour leaves the camera's view. Measures what the hold (a project addition) does.
  Row of docs/design.md's table of differences: illusions held.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {hold: 0}}
