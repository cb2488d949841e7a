# Figure 3's study in the city with 3 IR rays across 30 degrees per sensor (robot_set), not
# the bundled one ray: in the city one ray leaves building corners unseen and 6 of fig3's 10
# seeds are pinned for good on them; 3 rays kept every seed moving in exp1_sensitivity (the
# city) and fig3_harbour (the check world). 4 seeds of 1,000,000 steps (a 3-ray beam costs
# about twice a 1-ray one), so it stays near 20 minutes on 2 cores shared with other work.
# Run it with
#   appraisal-flow sweep sweeps/fig3_rays3 --out sweeps/fig3_rays3
#   appraisal-flow sweep-report sweeps/fig3_rays3 --markdown docs/reproduction/exp1.md
graph: exp1
description: Figure 3 in the city with 3 IR rays per sensor, 4 seeds
steps: 1000000
seeds: 0-3
variants:
  - name: rays-3                 # 3 rays across 30 deg
    robot_set: {ir.rays_per_sensor: 3, ir.aperture_deg: 30}
claims:
  changepoint: piecewise-constant
  penalty: 3.0
