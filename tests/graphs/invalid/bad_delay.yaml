# expect: 6:41: delay must be a whole number of steps in 0..1000, got -1
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - {from: src.out, to: gain.in, delay: -1}
