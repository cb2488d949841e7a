# The paper's second experiment: the second model, as the paper writes it, with schemes,
# against its ablation, the model as it was tuned before (exp2-tuned) and the variants that
# each take one of the project's additions or readings back, ten seeds each on city. Run
# it with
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
  - name: exp2-tuned             # the model as tuned before it followed the paper
    graph: exp2-tuned
  - name: exp2-teaches           # only the danger signal and the movement start a scheme
    graph: exp2-teaches
  - name: exp2-kept-on-normal    # kept on normal even with its colours still in view
    graph: exp2-kept-on-normal
  - name: exp2-body-while-waiting  # a scheme keeps the most of the body while it waits
    graph: exp2-body-while-waiting
  - name: exp2-no-hold           # illusions last only while their colours are seen
    graph: exp2-no-hold
  - name: exp2-no-fading         # schemes that never fade: the control for the trap
    graph: exp2-no-fading
  - name: exp2-raw-schemes       # and of the raw colour features: the first trap
    graph: exp2-raw-schemes
