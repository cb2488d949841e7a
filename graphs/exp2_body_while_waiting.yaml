name: exp2-body-while-waiting
description: >-
  exp2 whose schemes keep the most of each body side over the time they wait for normal,
  not the body representation at the displeasure: a turn out of a corner leaves every side
  pressed, and its illusion then presses all four. Row of docs/design.md's table of
  differences: the body a scheme keeps.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {body_of: waiting}}
