# expect: 9:5: above.out (bool[2]) cannot feed hold.when (bool): shape [2] does not match scalar
blocks:
  src: {type: constant, params: {value: [1.0, 2.0]}}
  above: {type: threshold}
  hold: {type: hold}
connections:
  - src.out -> above.in
  - src.out -> hold.in
  - above.out -> hold.when
