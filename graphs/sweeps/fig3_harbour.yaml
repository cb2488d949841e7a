# Figure 3's study on the first model's check world: harbour_no_plates (the bundled harbour,
# laid out by us and never tuned on, without its plates). Nothing of exp1 was chosen on it:
# a claim that holds in the city and not here holds for the city's layout, not for the
# model. Beside the bundled robot (one IR ray per sensor), the robot with 3 rays across 30
# degrees per sensor: in the city one ray leaves building corners unseen, and exp1 is
# pinned on them; is it so here? 3 seeds of 500,000 steps (4.4 simulated hours), fewer
# than fig3's 10 of 1,000,000, so it stays under 20 minutes on 2 cores shared with other
# work (a 3-ray beam costs about twice a 1-ray one). Run it with
#   appraisal-flow sweep sweeps/fig3_harbour --out sweeps/fig3_harbour
#   appraisal-flow sweep-report sweeps/fig3_harbour --markdown docs/reproduction/exp1.md
graph: exp1
description: Figure 3's study in the check world (the harbour without plates), 3 seeds of 500k steps, one and three IR rays
world: harbour_no_plates
steps: 500000
seeds: 0-2
reference: one-ray
variants:
  - name: one-ray                # the robot file as bundled: one ray per sensor, on its axis
  - name: rays-3                 # 3 rays across 30 deg
    robot_set: {ir.rays_per_sensor: 3, ir.aperture_deg: 30}
claims:
  changepoint: piecewise-constant
  penalty: 3.0
