# The paper's second experiment: the second model, as the paper writes it, with schemes,
# against its ablation and the model as it was tuned before it followed the paper
# (exp2-tuned), ten seeds each on city. Run it with
#   appraisal-flow sweep sweeps/exp2 --out sweeps/exp2
# and read docs/reproduction/exp2.md for what the figures mean. 40,000 steps a member (21
# simulated minutes): by then every seed has met the river or a park and a plate more than
# once, and the comparison is made over the last quarter of the run. The 30 members take
# about 6 minutes on 2 idle cores. What each of the model's readings does is
# sweeps/exp2_readings.
graph: exp2                 # graphs/exp2_schemes.yaml: schemes write the body representation
description: the second experiment, the second model against its ablation over 10 seeds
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
