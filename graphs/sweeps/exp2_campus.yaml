# The second experiment's check on a world never tuned on: campus (sims/worlds/campus.yaml),
# laid out and coloured after exp2's defaults were settled (cyan pond and brook, dark red
# flowerbeds, brown plates, an olive-grey floor, two buildings 9 cm from the border), and run
# once. The model against its ablation, ten seeds each; the 20 members take about 4
# minutes on 2 idle cores. Run it with
#   appraisal-flow sweep sweeps/exp2_campus --out sweeps/exp2_campus
graph: exp2
description: the second model against its ablation on campus, never tuned on, 10 seeds
world: campus
steps: 40000
seeds: 0-9
reference: exp2-no-schemes
variants:
  - name: exp2
  - name: exp2-no-schemes
    graph: exp2-no-schemes
