# expect: 6:5: block 'gain' (gain) has no input port 'input' (inputs: in)
blocks:
  src: {type: constant}
  gain: {type: gain}
connections:
  - src.out -> gain.input
