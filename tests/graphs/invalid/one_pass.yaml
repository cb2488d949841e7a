# expect: 10:33: block 'loud': param 'k': Input should be a valid number
# expect: 11:38: block 'level': param 'level': Input should be a valid number
# expect: 12:35: block 'reflex': unknown param 'speed'
# expect: 16:5: cycle without a delay: a -> b -> a (blocks on it: a, b)
# expect: 20:5: block 'src' (constant) has no output port 'value'
# Problems of every stage in one file: validation reports them all in one pass.
name: one-pass
blocks:
  src:    {type: constant}
  loud:   {type: gain, params: {k: loud}}
  level:  {type: threshold, params: {level: [1, 2]}}
  reflex: {type: reflex, params: {speed: 3}}
  a:      {type: sum}
  b:      {type: gain}
connections:
  - a.out -> b.in
  - b.out -> a.b
  - src.out -> a.a
  - src.out -> loud.in
  - src.value -> level.in
