# expect: 8:5: the robot (robot khepera.yaml) has no sensor 'sonar' (sensors: ir, camera_row, motion, travel, commanded, encoders, danger)
# expect: 8:5: the robot's motor env.right is not connected
name: robot-ports
world: arena
blocks:
  hits: {type: hit_detector}
connections:
  - env.sonar -> hits.ir
  - hits.strength -> env.left
