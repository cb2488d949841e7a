# Figure 3's claims against the choices the paper leaves open, one at a time from exp1's
# defaults, in the paper's city (city_no_plates): forward speed (selector.forward_speed, 10
# = 80 mm/s), how long a front reflex turn lasts (reflex.front_turn_steps, 18 = 101 deg),
# the hit level (hits.threshold, 900 of 1023: about 6 mm from the body), the IR response
# curve and rays per sensor (robot_set), the control period (its own graph: 64 ms). 2 seeds
# of 300,000 steps (2.7 simulated hours), not fig3's 10 of 1,000,000, so the 20 members run
# in under 20 minutes on 2 cores shared with other work: read each row as two samples of
# the first 30% of fig3's run. Run it with
#   appraisal-flow sweep sweeps/exp1_sensitivity --out sweeps/exp1_sensitivity
#   appraisal-flow sweep-report sweeps/exp1_sensitivity --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1
description: Figure 3's claims under the choices the paper leaves open, one at a time
steps: 300000
seeds: 0-1
reference: defaults
variants:
  - name: defaults
  - name: speed-5                # 40 mm/s
    set: {selector.forward_speed: 5}
  - name: speed-15               # 120 mm/s
    set: {selector.forward_speed: 15}
  - name: front-turn-9           # a front turn of 50 deg
    set: {reflex.front_turn_steps: 9}
  - name: front-turn-36          # a front turn of 202 deg
    set: {reflex.front_turn_steps: 36}
  - name: hit-700                # a hit about 16 mm from the body
    set: {hits.threshold: 700}
  - name: hit-1000               # a hit about 1 mm from the body
    set: {hits.threshold: 1000}
  - name: ir-convex              # an IR curve falling fast near the body, slowly further out
    robot_set:
      ir.response:
        - {distance_mm: 0, value: 1023}
        - {distance_mm: 10, value: 600}
        - {distance_mm: 25, value: 200}
        - {distance_mm: 50, value: 0}
  - name: rays-3                 # 3 rays across 30 deg per sensor
    robot_set: {ir.rays_per_sensor: 3, ir.aperture_deg: 30}
  - name: period-64ms            # a control step of 64 ms, the same turn angles
    graph: exp1-period-64ms
claims:
  changepoint: piecewise-constant
  penalty: 3.0
