name: exp1-strong-signal
description: >-
  A too strong signal (the paper's discussion): one hit step writes a whole association,
  so the first turns learned are taken everywhere and the robot spins round.
extends: exp1_reflex_association.yaml
blocks:
  matrix: {params: {increment: 60}}
