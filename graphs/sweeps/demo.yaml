# A small sweep to try the command: the demo accumulator with two leaks, three seeds.
#   appraisal-flow sweep sweeps/demo --out sweeps/demo
graph: demo
description: demo accumulator, slow and fast leak
steps: 300
seeds: 0-2
grid:
  leak.k: [0.5, 0.9]
