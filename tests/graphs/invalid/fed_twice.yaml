# expect: 8:5: input gain.in is fed twice: by a.out (line 7) and by b.out
blocks:
  a: {type: constant}
  b: {type: constant}
  gain: {type: gain}
connections:
  - a.out -> gain.in
  - b.out -> gain.in
