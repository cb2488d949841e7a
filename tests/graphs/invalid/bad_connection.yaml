# expect: 6:5: connection 'src.out => gain.in' must read 'block.port -> block.port'
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - src.out => gain.in
