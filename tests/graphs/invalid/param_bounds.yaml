# expect: 4:33: block 'probe': param 'depth': Input should be greater than or equal to 1
blocks:
  src: {type: constant}
  probe: {type: probe, params: {depth: 0}}
connections:
  - src.out -> probe.in
