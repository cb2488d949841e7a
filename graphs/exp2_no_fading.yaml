name: exp2-no-fading
description: >-
  exp2 with schemes that never fade: a scheme that keeps matching without displeasure
  keeps its strength, so nothing goes extinct but the weakest when the store is full.
  The control for exp2-raw-schemes: what extinction does on its own.
  Row of docs/design.md's table of differences: fading.
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {fade: 0}}
