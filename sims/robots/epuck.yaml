# e-puck (version 1), GCtronic/EPFL. Axes: x forward, y left, z up; angles counter-clockwise
# from x. Lengths in mm, angles in degrees, times in seconds.
# Sources:
#   [mech]   e-puck.org, "Mechanics of the e-puck": body 70 mm, wheels about 41 mm across,
#            about 53 mm apart, top speed about 1000 steps/s = one wheel turn a second.
#   [proto]  Webots, cyberbotics/webots projects/robots/gctronic/e-puck/protos/E-puck.proto
#            (R2022b): sensor poses, body bounding cylinder, mass, camera.
#   [ds]     Webots E-puckDistanceSensor.proto: the proximity sensors' lookup table.
#   [guide]  Webots guide, projects/robots/gctronic/e-puck/protos/docs/e-puck.md: "Devices
#            orientations" table (ps0..ps7 x, y, z and heading).
name: epuck

backend: pybullet

body:
  diameter_mm: 70             # [mech]; Webots' bounding cylinder is 74 mm, its guide says 71
  height_mm: 45               # [proto] bounding cylinder, 2.5 mm .. 47.5 mm above the floor
  mass_kg: 0.15               # [proto] (e-puck 1; the e-puck2 is 0.13)
  ground_clearance_mm: 2.5    # [proto] the bounding cylinder's bottom

wheels:
  radius_mm: 20.5             # [mech] wheels about 41 mm across (Webots models 20 mm)
  base_mm: 53                 # [mech] wheel to wheel, mounted (Webots: wheels at y = +-26 mm)

motors:
  # The bundled graphs command the Khepera's units (-20..20, cruising at ~10), so the
  # e-puck keeps that range and maps its real top speed to 20: one wheel turn a second
  # [mech] (Webots' maxVelocity 6.28 rad/s [proto]) is pi * 41 mm = 128.8 mm/s, and
  # 128.8 / 20 = 6.44 mm/s per unit. braitenberg, exp1 and exp2 then run unchanged,
  # the e-puck at 80 % of the Khepera's speed (8 mm/s per unit).
  command_min: -20
  command_max: 20
  mm_per_s_per_unit: 6.44

ir:
  height_mm: 33               # [proto] [guide] z = 0.033 m for every ps sensor
  range_mm: 70                # [ds] the lookup table's last row; beyond it a ray reads 67.19
  # Webots casts one ray per sensor by default (distance_sensor_numberOfRays 1, aperture
  # 0.1 rad [ds]); as on the Khepera, more rays close the gaps between the axes.
  rays_per_sensor: 1
  aperture_deg: 0
  # [ds] lookupTable, calibrated on the real robot: distance (m -> mm) -> value, linear
  # between rows. Note it is not 0 far away: a free sensor reads ~67.
  response:
    - {distance_mm: 0, value: 4095}
    - {distance_mm: 5, value: 2133.33}
    - {distance_mm: 10, value: 1465.73}
    - {distance_mm: 15, value: 601.46}
    - {distance_mm: 20, value: 383.84}
    - {distance_mm: 30, value: 234.93}
    - {distance_mm: 40, value: 158.03}
    - {distance_mm: 50, value: 120}
    - {distance_mm: 60, value: 104.09}
    - {distance_mm: 70, value: 67.19}
  # [ds] the table's third column: the Gaussian noise's sd relative to the value.
  noise:
    - {distance_mm: 0, relative_sd: 0.002}
    - {distance_mm: 5, relative_sd: 0.003}
    - {distance_mm: 10, relative_sd: 0.007}
    - {distance_mm: 15, relative_sd: 0.0406}
    - {distance_mm: 20, relative_sd: 0.01472}
    - {distance_mm: 30, relative_sd: 0.0241}
    - {distance_mm: 40, relative_sd: 0.0287}
    - {distance_mm: 50, relative_sd: 0.04225}
    - {distance_mm: 60, relative_sd: 0.03065}
    - {distance_mm: 70, relative_sd: 0.04897}
  # [proto] [guide]: positions as given; headings from the guide's orientations (measured
  # from -y) less 90 deg, matching the proto's rotations. Webots tilts each ray ~9 deg up,
  # which this flat model leaves out. Webots numbers them clockwise from the front right.
  sensors:
    - {name: ps0, x_mm: 30, y_mm: -10, heading_deg: -17.2}     # front, right of the axis
    - {name: ps1, x_mm: 22, y_mm: -25, heading_deg: -45.9}     # front-right
    - {name: ps2, x_mm: 0, y_mm: -31, heading_deg: -90}        # right
    - {name: ps3, x_mm: -30, y_mm: -15, heading_deg: -151.5}   # rear right
    - {name: ps4, x_mm: -30, y_mm: 15, heading_deg: 151.2}     # rear left
    - {name: ps5, x_mm: 0, y_mm: 31, heading_deg: 90}          # left
    - {name: ps6, x_mm: 22, y_mm: 25, heading_deg: 45.8}       # front-left
    - {name: ps7, x_mm: 30, y_mm: 10, heading_deg: 17.1}       # front, left of the axis

# Sensors by role, as the bundled graphs name them (each list left to right).
groups:
  front: [ps5, ps6, ps7, ps0, ps1, ps2]
  left_half: [ps5, ps6, ps7]
  right_half: [ps0, ps1, ps2]
  left: [ps5, ps6]
  ahead: [ps7, ps0]
  right: [ps1, ps2]
  behind: [ps4, ps3]
  far_left: [ps5]                         # one sensor each, for per-sensor weights
  front_left: [ps6]
  centre_left: [ps7]
  centre_right: [ps0]
  front_right: [ps1]
  far_right: [ps2]

camera:
  x_mm: 30                    # [proto] [guide] at (0.03, 0, 0.028), looking straight ahead
  y_mm: 0
  height_mm: 28
  tilt_deg: 0                 # [proto] camera_rotation 0 0 1 0: level; the bottom row then
                              # meets the floor about 86 mm ahead (28 mm / tan 18 deg)
  # [proto] fieldOfView 0.84 rad is horizontal (Webots' Camera); over 52 x 39 pixels the
  # vertical one is 2 atan(tan(0.84 / 2) * 39 / 52) = 0.646 rad = 37.0 deg.
  fov_deg: 37.0
  width: 52                   # [proto] [guide] the largest 4:3 image the real robot sends
  height: 39
  max_range_mm: 1000          # as the Khepera's: rays beyond this see nothing (black)

# The e-puck's wheel "encoders" are its stepper motors' step counters: 1000 steps per turn
# of a 41 mm wheel [mech] = 0.129 mm a step. A real stepper's counter counts the steps it
# was sent; Webots' position sensors (and this backend) count the wheel's actual rotation.
# Relative noise: an assumed 2 %, as on the Khepera.
encoders:
  tick_mm: 0.129
  relative_sd: 0.02

control:
  # Webots' e-puck controllers step by the world's basic time step, 32 ms by default
  # (e-puck.wbt sets none; e-puck_avoid_obstacles.c steps wb_robot_get_basic_time_step()).
  period_s: 0.032
  substeps: 2                 # physics steps per control period, as the Khepera's

physics:
  contact_tolerance_mm: 0.2   # a contact point closer than this counts as touching
  motor_force_n: 4.0          # how hard the drive holds its speed: twice the Khepera's, for
                              # about twice its mass
  friction: 0.3
