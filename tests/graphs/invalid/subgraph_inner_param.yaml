# expect: 5:25: block 'high.mix': param 'wa': Input should be a valid number
extends: ../valid/two_stages.yaml
blocks:
  low: {params: {keep: {k: 0.5}}}
  high: {params: {mix: {wa: lots}}}
