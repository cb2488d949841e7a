# A made-up robot laid out unlike the Khepera and the e-puck, for the test that the bundled
# graphs run on any robot file that declares the groups: ten IR rangers counted
# counter-clockwise from the back (two of them in no group), another top reading (2000),
# another reach (80 mm), a 96 x 72 camera and coarse wheel encoders. Lengths in mm, angles in degrees.
name: odd

backend: pybullet

body:
  diameter_mm: 90
  height_mm: 40
  mass_kg: 0.2
  ground_clearance_mm: 4

wheels:
  radius_mm: 15
  base_mm: 70

motors:
  command_min: -20              # the bundled graphs' units
  command_max: 20
  mm_per_s_per_unit: 5

ir:
  height_mm: 20
  range_mm: 80
  rays_per_sensor: 3
  aperture_deg: 20
  response:
    - {distance_mm: 0, value: 2000}
    - {distance_mm: 80, value: 0}
  noise:
    - {distance_mm: 0, relative_sd: 0.0}
    - {distance_mm: 80, relative_sd: 0.02}
  sensors:                      # on a 44 mm circle, each looking outwards
    - {name: ray0, x_mm: -43.3, y_mm: 7.6, heading_deg: 170}
    - {name: ray1, x_mm: -28.3, y_mm: 33.7, heading_deg: 130}
    - {name: ray2, x_mm: -3.8, y_mm: 43.8, heading_deg: 95}
    - {name: ray3, x_mm: 22.0, y_mm: 38.1, heading_deg: 60}
    - {name: ray4, x_mm: 39.9, y_mm: 18.6, heading_deg: 25}
    - {name: ray5, x_mm: 39.9, y_mm: -18.6, heading_deg: -25}
    - {name: ray6, x_mm: 22.0, y_mm: -38.1, heading_deg: -60}
    - {name: ray7, x_mm: -3.8, y_mm: -43.8, heading_deg: -95}
    - {name: ray8, x_mm: -28.3, y_mm: -33.7, heading_deg: -130}
    - {name: ray9, x_mm: -43.3, y_mm: -7.6, heading_deg: -170}

groups:                         # ray1 and ray8 (the rear quarters) are in none
  front: [ray2, ray3, ray4, ray5, ray6, ray7]
  left_half: [ray2, ray3, ray4]
  right_half: [ray5, ray6, ray7]
  left: [ray2, ray3]
  ahead: [ray4, ray5]
  right: [ray6, ray7]
  behind: [ray0, ray9]
  far_left: [ray2]                         # one sensor each, for per-sensor weights
  front_left: [ray3]
  centre_left: [ray4]
  centre_right: [ray5]
  front_right: [ray6]
  far_right: [ray7]

camera:
  x_mm: 40
  y_mm: 0
  height_mm: 45
  tilt_deg: 15
  fov_deg: 50
  width: 96
  height: 72
  max_range_mm: 800

encoders:                       # coarser and noisier than the Khepera's
  tick_mm: 0.5
  relative_sd: 0.05

control:
  period_s: 0.05
  substeps: 3

physics:
  contact_tolerance_mm: 0.3
  motor_force_n: 3.0
  friction: 0.4
