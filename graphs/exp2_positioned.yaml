name: exp2-positioned
description: >-
  exp2 whose schemes know where: a scheme holds where its colours were seen when it was
  learned (their mean position in the camera's row) and writes its illusion on the side of
  the body where the matched colours are now, so a scheme-driven turn goes away from the
  side the colour is on. Plate contacts fall further than exp2's; so does coverage
  (docs/reproduction/exp2.md, "What the paper's checks changed").
extends: exp2_schemes.yaml
connections:
  - colour.position -> schemes.position
record: [schemes.where]
