# expect: 4:31: block 'gain': unknown param 'gain' (params of gain: k)
blocks:
  src: {type: constant}
  gain: {type: gain, params: {gain: 2.0}}
connections:
  - src.out -> gain.in
