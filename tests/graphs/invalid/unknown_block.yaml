# expect: 6:5: unknown block 'scr' (did you mean src?)
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - scr.out -> gain.in
