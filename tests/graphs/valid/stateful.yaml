# Every kind of run state at once: a random draw, a delayed feedback loop, a block that
# steps every third step, a sample-and-hold and a probe's ring buffer.
name: stateful
description: a leaky random walk with a slow gain, a hold and a probe
dt: 0.032
blocks:
  noise: {type: noise, params: {sd: 1.0}}
  walk:  {type: sum, params: {wa: 1.0, wb: 0.9}}
  slow:  {type: gain, params: {k: 2.0}, every: 3, offset: 1}
  above: {type: threshold, params: {level: 0.0}}
  hold:  {type: hold, params: {initial: -1.0}}
  probe: {type: probe, params: {depth: 7}}
connections:
  - noise.out -> walk.a
  - {from: walk.out, to: walk.b, delay: 2}
  - walk.out -> slow.in
  - walk.out -> above.in
  - slow.out -> hold.in
  - above.out -> hold.when
  - hold.out -> probe.in
record: [walk.out, slow.out, hold.out]
metrics:
  window: 100
  columns:
    walk_mean: {of: walk.out, agg: mean}
    above_share: {of: above.out, agg: mean}
    held_max: {of: hold.out, agg: max}
  summary: [walk_mean]
