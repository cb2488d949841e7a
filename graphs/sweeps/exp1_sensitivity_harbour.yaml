# The check of exp1_sensitivity's two candidates for a default in the first model's check
# world, harbour_no_plates (never tuned on): a slower robot (speed 5) and a hit from further
# away (hit level 700), which in the city kept every seed moving where the defaults pinned
# both, beside the defaults. 2 seeds of 300,000 steps, as exp1_sensitivity. Run it with
#   appraisal-flow sweep sweeps/exp1_sensitivity_harbour --out sweeps/exp1_sensitivity_harbour
#   appraisal-flow sweep-report sweeps/exp1_sensitivity_harbour --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1
description: exp1_sensitivity's candidates for a default, checked in the harbour without plates
world: harbour_no_plates
steps: 300000
seeds: 0-1
reference: defaults
variants:
  - name: defaults
  - name: speed-5                # 40 mm/s
    set: {selector.forward_speed: 5}
  - name: hit-700                # a hit about 16 mm from the body
    set: {hits.threshold: 700}
claims:
  changepoint: piecewise-constant
  penalty: 3.0
