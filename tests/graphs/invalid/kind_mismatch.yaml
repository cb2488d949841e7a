# expect: 7:5: src.out (float in [0, 0]) cannot feed hold.when (bool): kind float cannot feed bool
blocks:
  src: {type: constant}
  hold: {type: hold}
connections:
  - src.out -> hold.in
  - src.out -> hold.when
