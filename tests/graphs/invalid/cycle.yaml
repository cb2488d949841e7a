# expect: 8:5: cycle without a delay: a -> b -> c -> a (blocks on it: a, b, c)
blocks:
  src: {type: constant}
  a: {type: sum}
  b: {type: gain}
  c: {type: gain}
connections:
  - a.out -> b.in
  - b.out -> c.in
  - c.out -> a.b
  - src.out -> a.a
