name: accumulator
description: constant drive into a leaky sum, thresholded
dt: 0.05
blocks:
  drive: {type: constant, params: {value: 1.0}}
  leak:  {type: gain, params: {k: 0.9}}
  acc:   {type: sum, params: {wa: 0.1}}
  full:  {type: threshold, params: {level: 0.9}}
connections:
  - drive.out -> acc.a
  - {from: leak.out, to: acc.b, delay: 1}
  - acc.out -> leak.in
  - acc.out -> full.in
record: [acc.out, full.out]
