# expect: 6:5: unknown block 'scr' (blocks: src, gain)
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - scr.out -> gain.in
