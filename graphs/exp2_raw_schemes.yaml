name: exp2-raw-schemes
description: >-
  The first trap of DESIGN.md, shown: schemes built from the raw colour features at the
  moment of displeasure instead of from what had just become visible, so they also learn
  the street's floor colour; their illusions then show almost everywhere and the robot
  stops exploring, which makes danger counts fall for the wrong reason (read coverage).
extends: exp2_schemes.yaml
blocks:
  schemes: {params: {source: raw}}
