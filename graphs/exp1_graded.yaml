name: exp1-graded
description: >-
  The paper's "affective improvement": each hit step adds its strength (how far the
  reading passed the hit threshold), scaled, instead of a constant 1.
extends: exp1_reflex_association.yaml
blocks:
  scale:  {type: gain, params: {k: 2.0}}
  matrix: {params: {dtype: float32}}
connections:
  - hits.strength -> scale.in
  - scale.out -> matrix.amount
