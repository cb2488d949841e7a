name: stage-gain
description: a one-block stage with the same ports as stage.yaml, to replace it
blocks:
  g: {type: gain, params: {k: 0.5}}
inputs: {in: [g.in]}
outputs: {out: g.out}
