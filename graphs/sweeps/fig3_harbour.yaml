# Figure 3's study on the first model's check world: harbour_no_plates (the bundled harbour,
# laid out by us and never tuned on, without its plates). Nothing of exp1 was chosen on it:
# a claim that holds in the city and not here holds for the city's layout, not for the
# model. Four seeds of 600,000 steps (5.3 simulated hours), fewer than fig3's 10 of
# 1,000,000, so it stays under 20 minutes on 2 cores shared with other work. Run it with
#   appraisal-flow sweep sweeps/fig3_harbour --out sweeps/fig3_harbour
#   appraisal-flow sweep-report sweeps/fig3_harbour --markdown docs/reproduction/exp1.md
graph: exp1
description: Figure 3's study in the check world (the harbour without plates), 4 seeds of 600k steps
world: harbour_no_plates
steps: 600000
seeds: 0-3
claims:
  changepoint: piecewise-constant
  penalty: 3.0
