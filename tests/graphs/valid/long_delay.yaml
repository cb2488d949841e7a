name: long-delay
blocks:
  src: {type: constant, params: {value: [1.0, 2.0]}}
  add: {type: sum}
connections:
  - src.out -> add.a
  - {from: add.out, to: add.b, delay: 3, initial: [10.0, 20.0]}
record: [add.out]
