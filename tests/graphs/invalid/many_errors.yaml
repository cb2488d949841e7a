# expect: 6:13: block 'a': unknown block type 'nope'
# expect: 7:28: block 'g': unknown param 'x'
# expect: 10:5: unknown block 'ghost'
name: many
blocks:
  a: {type: nope}
  g: {type: gain, params: {x: 1}}
connections:
  - a.out -> g.in
  - ghost.out -> g.in
