name: exp2-raw-schemes
description: >-
  The first trap of the design notes (docs/design.md), shown: the naive scheme store. A scheme takes the raw colour
  features at the moment of displeasure, the street's floor colour included, instead of
  what had just become visible, and (as in exp2-no-fading) never fades. Illusions then show
  almost everywhere and the robot stops exploring, which makes danger counts fall for the
  wrong reason (read coverage). With fading on, as in exp2, the schemes the floor matches
  match without displeasure and go extinct: exp2.md has both.
  Row of docs/design.md's table of differences: a scheme's pattern.
extends: exp2_no_fading.yaml
blocks:
  schemes: {params: {source: raw}}
