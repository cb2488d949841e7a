# expect: 5:12: YAML syntax error
name: broken
blocks:
  src: {type: constant
connections: []
