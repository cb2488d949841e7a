# expect: 2:1: unknown key 'block'
block:
  src: {type: constant}
blocks:
  src: {type: constant}
