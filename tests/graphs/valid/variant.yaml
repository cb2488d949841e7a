name: accumulator-variant
description: the accumulator with a slower leak, a hold instead of a threshold
extends: accumulator.yaml
blocks:
  leak: {params: {k: 0.99}}
  full: null
  held: {type: hold}
connections:
  - acc.out -> held.in
record: [held.out]
