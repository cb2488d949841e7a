# Khepera I, as Webots modelled it (docs/robots.md). Axes: x forward, y left, z up;
# angles counter-clockwise. Lengths in mm, angles in degrees, times in seconds.
name: khepera1
backend: pybullet             # the PyBullet backend (appraisal_flow/sim)

# The IR sensors by role: graphs pick sensors by these names, never by a robot's own, so
# every bundled graph runs on any robot file that declares them (docs/robots.md).
groups:
  front: [l90, l45, l15, r15, r45, r90]   # the first model's six, left to right
  left_half: [l90, l45, l15]              # the reflex compares the halves
  right_half: [r15, r45, r90]
  left: [l90, l45]                        # sides of the body
  ahead: [l15, r15]
  right: [r45, r90]
  behind: [rear_l, rear_r]
  far_left: [l90]                         # one sensor each, for per-sensor weights
  front_left: [l45]
  centre_left: [l15]
  centre_right: [r15]
  front_right: [r45]
  far_right: [r90]

body:
  diameter_mm: 55
  height_mm: 30
  mass_kg: 0.08
  ground_clearance_mm: 3      # gap under the body shell: an 8-10 mm plate hits the shell

wheels:
  radius_mm: 7.5
  base_mm: 52                 # distance between the wheels (at y = +-26 mm)

motors:
  command_min: -20
  command_max: 20
  mm_per_s_per_unit: 8        # 1 command unit = 8 mm/s of wheel surface speed

ir:
  height_mm: 14.5             # above the floor; plates lower than this are invisible
  range_mm: 50
  # Each sensor's beam: rays spread evenly across the aperture, the nearest hit counts.
  # One ray per sensor (the default, the fastest: ~8 us a ray in PyBullet 3.2.7) leaves
  # blind gaps between the axes, where a thin wall end can touch the hull unseen: the
  # paper's "no signal" problem. 3 rays across 30 deg close most gaps at ~2x the IR cost.
  rays_per_sensor: 1
  aperture_deg: 0
  # Webots Khepera1 lookup table: distance mm -> value, linear between rows.
  response:
    - {distance_mm: 0, value: 1023}
    - {distance_mm: 50, value: 0}
  # Relative standard deviation of the Gaussian noise, linear in distance between rows.
  noise:
    - {distance_mm: 0, relative_sd: 0.0}
    - {distance_mm: 50, relative_sd: 0.01}
  # Webots Khepera1.proto; 0-5 are the six front sensors, left to right. Each name (distinct)
  # names its entry of the IR vector: in traces (ir.values.l45) and in metrics (index: l45).
  sensors:
    - {name: l90, x_mm: 12, y_mm: 24.5, heading_deg: 85}        # 0 left
    - {name: l45, x_mm: 21, y_mm: 18.5, heading_deg: 45}        # 1 front-left
    - {name: l15, x_mm: 27, y_mm: 7.5, heading_deg: 0}          # 2 front
    - {name: r15, x_mm: 27, y_mm: -7.5, heading_deg: 0}         # 3 front
    - {name: r45, x_mm: 21, y_mm: -18.5, heading_deg: -45}      # 4 front-right
    - {name: r90, x_mm: 12, y_mm: -24.5, heading_deg: -85}      # 5 right
    - {name: rear_r, x_mm: -26, y_mm: -9, heading_deg: 180}     # 6 rear, right side
    - {name: rear_l, x_mm: -26, y_mm: 9, heading_deg: 180}      # 7 rear, left side

camera:
  x_mm: 25                    # at the front edge of the top, looking forward
  y_mm: 0
  height_mm: 38
  tilt_deg: 10                # downwards: the bottom row meets the floor ~8 cm ahead
  fov_deg: 45                 # vertical field of view
  width: 160
  height: 120
  max_range_mm: 1000          # rays beyond this see nothing (black)

# Incremental encoders on the wheel motors (Khepera user manual: 600 pulses per wheel turn,
# 12 per mm of path). Each step's count is the wheel's actual rotation with a relative
# Gaussian noise (an assumed 2 %: slip and count irregularity, not measured), in whole ticks.
encoders:
  tick_mm: 0.0833
  relative_sd: 0.02

control:
  period_s: 0.032             # Webots' classic Khepera step
  substeps: 2                 # physics steps per control period

physics:
  contact_tolerance_mm: 0.2   # a contact point closer than this counts as touching
  motor_force_n: 2.0          # how hard the drive holds its commanded speed
  friction: 0.3
