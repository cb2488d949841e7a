# The second experiment in a city it was not tuned on: town (sims/worlds/town.yaml) has
# another layout, a tan floor, a pink canal, violet parks, green buildings and dark plates. Nothing
# in the graphs or blocks names a colour, so the schemes must be learned again from the
# danger signal and the movement. The graphs of sweeps/exp2, so that each of its findings
# is checked in a second world; the 90 members take about 17 minutes on 2 idle cores.
# Run it with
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
  - name: exp2-control-schemes
    graph: exp2-control-schemes
  - name: exp2-no-fading
    graph: exp2-no-fading
  - name: exp2-raw-schemes
    graph: exp2-raw-schemes
  - name: exp2-positioned        # schemes know where their colours are: turns away from them
    graph: exp2-positioned
  - name: exp2-conceptual-state  # the conceptual level changes the internal state too
    graph: exp2-conceptual-state
  - name: exp2-gated
    graph: exp2-gated
  - name: exp2-gated-felt
    graph: exp2-gated-felt
