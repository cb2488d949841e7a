# expect: 4:3: input sum.b is not connected
blocks:
  src: {type: constant}
  sum: {type: sum}
connections:
  - src.out -> sum.a
