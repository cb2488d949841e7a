name: stage
description: one leaky stage, included as a subgraph
blocks:
  mix:  {type: sum, params: {wa: 0.2, wb: 0.8}}
  keep: {type: gain, params: {k: 1.0}}
connections:
  - mix.out -> keep.in
  - {from: keep.out, to: mix.b, delay: 1}
inputs: {in: [mix.a]}
outputs: {out: keep.out}
