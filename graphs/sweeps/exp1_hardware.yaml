# The paper's hardware remedy for the first model's "no signal" failure, in the paper's
# city with its plates (exp1-no-signal: low slabs 9 mm high, below the IR sensors' 14.5
# mm), on robots whose IR sensors differ, each set through the robot file (robot_set),
# measuring unseen_contacts: touches no sensor read as a hit. More rays per sensor and a
# wider aperture close the blind gaps between the sensors' axes (building corners met at an
# angle); sensors placed low (5 mm) see the plates themselves. 5 variants x 4 seeds x
# 100,000 steps (53 simulated minutes: the city's plates pin most seeds within it),
# sized to run in under 20 minutes on 2 cores (a 5-ray beam costs about twice a 1-ray one).
# exp1_hardware_arena is the same study in arena_low. Run it with
#   appraisal-flow sweep sweeps/exp1_hardware --out sweeps/exp1_hardware
#   appraisal-flow sweep-report sweeps/exp1_hardware --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1-no-signal
description: exp1-no-signal in the city on robots with more rays, wider beams and low IR sensors
steps: 100000
seeds: 0-3
reference: one-ray
variants:
  - name: one-ray                # the robot file as bundled: one ray per sensor, on its axis
  - name: rays-3                 # 3 rays across 30 deg
    robot_set: {ir.rays_per_sensor: 3, ir.aperture_deg: 30}
  - name: rays-5-wide            # 5 rays across 60 deg
    robot_set: {ir.rays_per_sensor: 5, ir.aperture_deg: 60}
  - name: low                    # the sensors 5 mm above the floor: below a plate's top
    robot_set: {ir.height_mm: 5}
  - name: low-rays-5-wide
    robot_set: {ir.height_mm: 5, ir.rays_per_sensor: 5, ir.aperture_deg: 60}
claims:
  changepoint: piecewise-constant
  penalty: 3.0
