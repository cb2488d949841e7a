# expect: 6:5: gain.in is an input port; a connection goes from an output to an input
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - gain.in -> src.out
