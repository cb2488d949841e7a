# expect: 7:5: subgraph 'low' exposes no input 'input' (inputs: in)
# expect: 8:5: subgraph 'high' exposes no output 'output' (outputs: out)
extends: ../valid/two_stages.yaml
blocks:
  sink: {type: gain}
connections:
  - drive.out -> low.input
  - high.output -> sink.in
