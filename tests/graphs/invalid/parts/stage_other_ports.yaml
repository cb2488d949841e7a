blocks:
  g: {type: gain}
inputs: {x: [g.in]}
outputs: {y: g.out}
