# The second experiment in a third city, laid out and coloured by hand unlike city and town
# and never tuned on: harbour (sims/worlds/harbour.yaml) has an orange basin and channel,
# yellow docks, red plates and a blue-grey floor. Nothing in the graphs or blocks names a
# colour, so the schemes are learned again. The model against its ablation (the acceptance
# comparison), ten seeds each; the 20 members take about 4 minutes on 2 idle cores.
# Run it with
#   appraisal-flow sweep sweeps/exp2_harbour --out sweeps/exp2_harbour
graph: exp2
description: the second model against its ablation on harbour, 10 seeds
world: harbour
steps: 40000
seeds: 0-9
reference: exp2-no-schemes
variants:
  - name: exp2
  - name: exp2-no-schemes
    graph: exp2-no-schemes
