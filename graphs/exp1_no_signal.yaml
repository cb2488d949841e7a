name: exp1-no-signal
description: >-
  The paper's first failure of the first model, "no signal", in the paper's city with its
  plates: low slabs below the IR sensors (9 mm high, the sensors at 14.5 mm), so the robot
  touches what it never sensed and no association can come before such a hit; pressed
  against a plate it gets no hit, no reflex, and the default forward motion keeps it
  there. unseen_contacts counts the touches no sensor read. arena_low (the arena with four
  low stones) is the same failure in the first model's older world.
  Row of docs/design.md's table of differences: no signal.
extends: exp1_reflex_association.yaml
world: city
