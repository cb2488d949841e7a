# expect: 2:5: dt must be a number of seconds in (0, 10], got -0.1
dt: -0.1
blocks:
  src: {type: constant}
