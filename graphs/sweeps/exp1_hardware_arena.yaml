# exp1_hardware in the first model's older world: exp1-no-signal in arena_low (the arena
# with four stones 8 mm high, below the IR sensors' 14.5 mm), on the same five robots, 4
# seeds x 60,000 steps (the pinning on a stone comes within 40,000 steps). Run it with
#   appraisal-flow sweep sweeps/exp1_hardware_arena --out sweeps/exp1_hardware_arena
#   appraisal-flow sweep-report sweeps/exp1_hardware_arena --markdown docs/reproduction/exp1.md --golden-steps 10000
graph: exp1-no-signal
description: exp1-no-signal in arena_low on robots with more rays, wider beams and low IR sensors
world: arena_low
steps: 60000
seeds: 0-3
reference: one-ray
variants:
  - name: one-ray                # the robot file as bundled: one ray per sensor, on its axis
  - name: rays-3                 # 3 rays across 30 deg
    robot_set: {ir.rays_per_sensor: 3, ir.aperture_deg: 30}
  - name: rays-5-wide            # 5 rays across 60 deg
    robot_set: {ir.rays_per_sensor: 5, ir.aperture_deg: 60}
  - name: low                    # the sensors 5 mm above the floor: below a stone's top
    robot_set: {ir.height_mm: 5}
  - name: low-rays-5-wide
    robot_set: {ir.height_mm: 5, ir.rays_per_sensor: 5, ir.aperture_deg: 60}
claims:
  changepoint: piecewise-constant
  penalty: 3.0
