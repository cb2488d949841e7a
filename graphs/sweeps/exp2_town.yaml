# The second experiment in another city, town (sims/worlds/town.yaml): laid out and coloured
# unlike city (a tan floor, a pink canal, violet parks, dark plates; four buildings 7.5 cm from
# the border, narrow passages). Nothing in the graphs or blocks names a colour, so the
# schemes are learned again. The model against its ablation, ten seeds each; the 20
# members take about 4 minutes on 2 idle cores. Run it with
#   appraisal-flow sweep sweeps/exp2_town --out sweeps/exp2_town
graph: exp2
description: the second model against its ablation on town, 10 seeds
world: town
steps: 40000
seeds: 0-9
reference: exp2-no-schemes
variants:
  - name: exp2
  - name: exp2-no-schemes
    graph: exp2-no-schemes
