# expect: 6:35: block 'slow': every must be a whole number in 1..1000000, got 0
# expect: 7:46: block 'late': offset 3 must be below every (3)
# expect: 8:35: block 'half': every must be a whole number in 1..1000000, got 1.5
name: bad-rate
blocks:
  slow:   {type: constant, every: 0}
  late:   {type: constant, every: 3, offset: 3}
  half:   {type: constant, every: 1.5}
