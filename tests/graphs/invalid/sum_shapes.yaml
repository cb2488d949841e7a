# expect: 5:3: block 'add': a float in [1, 1] and b float[2] in [1, 2] differ in shape
blocks:
  one: {type: constant, params: {value: 1.0}}
  two: {type: constant, params: {value: [1.0, 2.0]}}
  add: {type: sum}
connections:
  - one.out -> add.a
  - two.out -> add.b
