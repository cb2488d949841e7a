name: exp1-strong-signal
description: >-
  A too strong signal (the paper's discussion: it "leads to robot to spin round", sic): one hit
  step writes a whole association, so the first turns learned are taken everywhere. In the
  arena every seed spins for good within 50,000 steps; in the city one of four (the others
  drive on with fewer hits than exp1: docs/reproduction/exp1.md).
extends: exp1_reflex_association.yaml
blocks:
  matrix: {params: {increment: 60}}
