# Figure 3's study on the first model's check world: harbour_no_plates (the bundled harbour,
# laid out by us and never tuned on, without its plates). Nothing of exp1 was chosen on it:
# a claim that holds in the city and not here holds for the city's layout, not for the
# model. Four seeds of one million steps, sized with fig3 to stay under 20 minutes on 2
# cores. Run it with
#   appraisal-flow sweep sweeps/fig3_harbour --out sweeps/fig3_harbour
#   appraisal-flow sweep-report sweeps/fig3_harbour --markdown docs/reproduction/exp1.md
graph: exp1
description: Figure 3's study in the check world (the harbour without plates), 4 seeds
world: harbour_no_plates
steps: 1000000
seeds: 0-3
claims:
  changepoint: piecewise-constant
  penalty: 3.0
