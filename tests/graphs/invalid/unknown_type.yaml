# expect: 5:16: block 'gain': unknown block type 'gian' (did you mean gain?)
name: typo
blocks:
  src: {type: constant}
  gain: {type: gian}
connections:
  - src.out -> gain.in
