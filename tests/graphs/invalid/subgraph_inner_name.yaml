# expect: 5:18: subgraph 'low' has no block 'mx' (its blocks: mix, keep)
# expect: 5:34: block 'low' is a subgraph: every belongs to its inner blocks (low.BLOCK: {every: N})
extends: ../valid/two_stages.yaml
blocks:
  low: {params: {mx: {wa: 0.5}}, every: 2}
