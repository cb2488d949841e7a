name: nested
description: a subgraph that includes one, exposing the inner subgraph's ports as its own
blocks:
  inner: {include: stage.yaml}
  after: {type: gain}
connections:
  - inner.out -> after.in
inputs: {in: [inner.in]}
outputs: {out: after.out, inner_out: inner.out}
