name: leaky-step
description: a unit step into a user's leaky integrator, named by import path
dt: 0.032
blocks:
  step: {type: constant, params: {value: 1.0}}
  leaky: {type: "my_blocks:Leaky", params: {leak: 0.1}}
connections:
  - step.out -> leaky.in
record: [leaky.out]
