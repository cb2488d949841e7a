name: noisy
description: seeded noise through a test-only block into a leaky accumulator
dt: 0.032
blocks:
  noise: {type: "failing_blocks:Noise", params: {sd: 1.0}}
  boom:  {type: "failing_blocks:Failing"}
  acc:   {type: sum, params: {wa: 1.0, wb: 0.9}}
connections:
  - noise.out -> boom.in
  - boom.out -> acc.a
  - {from: acc.out, to: acc.b, delay: 1}
record: [acc.out, noise.out]
metrics:
  window: 50
  columns:
    level: {of: acc.out, agg: mean}
    noise_max: {of: noise.out, agg: max}
