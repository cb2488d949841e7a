# expect: ../valid/two_stages.yaml:9:5: subgraph 'low' exposes no output 'out' (outputs: y)
# expect: ../valid/two_stages.yaml:8:5: subgraph 'low' exposes no input 'in' (inputs: x)
extends: ../valid/two_stages.yaml
blocks:
  low: {include: parts/stage_other_ports.yaml}
