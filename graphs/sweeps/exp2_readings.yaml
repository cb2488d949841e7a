# What each of the second model's readings does (docs/design.md, the table of differences):
# exp2 against the variants that each take one reading back, five seeds each on city,
# compared with exp2 itself. Run it with
#   appraisal-flow sweep sweeps/exp2_readings --out sweeps/exp2_readings
# 40,000 steps a member, the last quarter compared; the 40 members take about 8 minutes on 2
# idle cores.
graph: exp2
description: exp2 against the variants that take back one of its readings, 5 seeds on city
world: city
steps: 40000
seeds: 0-4
reference: exp2
variants:
  - name: exp2
  - name: exp2-teaches           # only the danger signal and the movement start a scheme
    graph: exp2-teaches
  - name: exp2-kept-on-normal    # kept on normal even with its colours still in view
    graph: exp2-kept-on-normal
  - name: exp2-body-while-waiting  # a scheme keeps the most of the body while it waits
    graph: exp2-body-while-waiting
  - name: exp2-no-hold           # illusions last only while their colours are seen
    graph: exp2-no-hold
  - name: exp2-no-fading         # schemes that never fade
    graph: exp2-no-fading
  - name: exp2-no-ground         # no scheme dropped for matching most of the time
    graph: exp2-no-ground
  - name: exp2-second-to-focus   # the second sequence changes goal focus, not the state
    graph: exp2-second-to-focus
