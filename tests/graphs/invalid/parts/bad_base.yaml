blocks:
  src: {type: constant}
  gain: {type: gain, params: {kk: 2.0}}
connections:
  - src.out -> gain.in
