# expect: 5:3: duplicate key 'src' (first at line 4)
name: dup
blocks:
  src: {type: constant}
  src: {type: gain}
connections: []
