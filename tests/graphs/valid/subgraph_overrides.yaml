name: subgraph-overrides
description: >-
  two_stages with an inner param of one stage changed, the other stage replaced by another
  file with the same ports, and a subgraph that includes a subgraph
extends: two_stages.yaml
blocks:
  high: {params: {mix: {wa: 0.3}}}      # inner param, merged over the include's
  low: {include: parts/stage_gain.yaml} # replaces low; drive.out -> low.in stays wired
  deep: {include: parts/nested.yaml, params: {inner.keep: {k: 0.9}}}
  high.keep: {every: 2}                 # an inner block by its dotted name
connections:
  - high.out -> deep.in
record: [deep.out, deep.inner_out, low.out]
