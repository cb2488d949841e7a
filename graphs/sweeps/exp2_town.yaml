# The second experiment in another city, town (sims/worlds/town.yaml): laid out and coloured
# unlike city (a tan floor, a pink canal, violet parks, dark plates; four buildings 7.5 cm from
# the border, narrow passages). Nothing in the graphs or blocks names a colour, so the
# schemes are learned again. The model against its ablation, exp2-tuned, exp2-no-hold
# (the hold is what the plates need), and the two gated readings of goal significance; ten seeds
# each, the 60 members take about 11 minutes on 2 idle cores. Run it with
#   appraisal-flow sweep sweeps/exp2_town --out sweeps/exp2_town
graph: exp2
description: the second model and its variants on town, 10 seeds
world: town
steps: 40000
seeds: 0-9
reference: exp2-no-schemes
variants:
  - name: exp2
  - name: exp2-no-schemes
    graph: exp2-no-schemes
  - name: exp2-tuned
    graph: exp2-tuned
  - name: exp2-no-hold
    graph: exp2-no-hold
  - name: exp2-gated
    graph: exp2-gated
  - name: exp2-gated-felt
    graph: exp2-gated-felt
