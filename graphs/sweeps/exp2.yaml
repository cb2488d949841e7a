# The paper's second experiment: the second model with schemes against its eight variants,
# ten seeds each on city. Run it with
#   appraisal-flow sweep sweeps/exp2 --out sweeps/exp2
# and read docs/reproduction/exp2.md for what the figures mean. 40,000 steps a member (21
# simulated minutes): by then every seed has met the river or a park and a plate more than
# once, and the comparison is made over the last quarter of the run. The 90 members take
# about 16 minutes on 2 idle cores.
graph: exp2                 # graphs/exp2_schemes.yaml: schemes write the body representation
description: the second experiment, the second model and its variants over 10 seeds
world: city
steps: 40000
seeds: 0-9
reference: exp2-no-schemes  # the ablation the others are compared with (run second)
variants:
  - name: exp2
  - name: exp2-no-schemes        # part 1's graph: the ablation
    graph: exp2-no-schemes
  - name: exp2-gated             # goal significance gated by the goal's body pattern
    graph: exp2-gated
  - name: exp2-gated-felt        # the same gating for state and coping; the body feels all
    graph: exp2-gated-felt
  - name: exp2-control-schemes   # schemes change the goal (the paper's first attempt)
    graph: exp2-control-schemes
  - name: exp2-no-fading         # schemes that never fade: the control for the trap
    graph: exp2-no-fading
  - name: exp2-raw-schemes       # and of the raw colour features: the first trap
    graph: exp2-raw-schemes
  - name: exp2-positioned        # schemes know where their colours are: turns away from them
    graph: exp2-positioned
  - name: exp2-conceptual-state  # the conceptual level changes the internal state too
    graph: exp2-conceptual-state
