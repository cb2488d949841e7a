# expect: 7:7: block 'gain': param 'k': Input should be a valid number
blocks:
  src: {type: constant}
  gain:
    type: gain
    params:
      k: lots
connections:
  - src.out -> gain.in
