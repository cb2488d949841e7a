name: two-stages
description: the same subgraph used twice, as the second model uses its appraisal sequence
blocks:
  drive: {type: constant, params: {value: [1.0, 0.5, 0.0]}}
  low:   {include: parts/stage.yaml}
  high:  {include: parts/stage.yaml, params: {mix: {wa: 0.5, wb: 0.5}}}
connections:
  - drive.out -> low.in
  - low.out -> high.in
record: [high.keep.out]
