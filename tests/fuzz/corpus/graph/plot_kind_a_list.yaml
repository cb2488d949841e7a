# replaces: graphs/demo.yaml
# found: a plot's kind written as a list (kind: []) made check_metrics raise TypeError
# (unhashable) in validate
name: demo
description: a leaky accumulator with a threshold, no simulator needed
dt: 0.032
blocks:
  drive: {type: constant, params: {value: 1.0}}
  leak:  {type: gain, params: {k: 0.9}}
  acc:   {type: sum, params: {wa: 0.1, wb: 1.0}}
  full:  {type: threshold, params: {level: 0.9}}
connections:
  - drive.out -> acc.a
  - {from: leak.out, to: acc.b, delay: 1}
  - acc.out -> leak.in
  - acc.out -> full.in
record: [acc.out, full.out]
metrics:
  window: 10
  columns:
    level: {of: acc.out, agg: mean}
    full_share: {of: full.out, agg: mean}
  plots:
    level: {kind: [], columns: [level, full_share], title: Accumulator level}
  summary: [level]
