# First model's world: a 1 m walled square with straight walls, a corner, a box and small
# cylinders, so side, front and corner encounters all occur. Lengths in m, angles in deg.
name: arena
description: walled 1 m square with inner walls, a corner, a box and small cylinders
size: [1.0, 1.0]
floor_color: "#d9d9d9"
border: {height: 0.05, thickness: 0.02, color: "#8c8c8c"}
elements:
  - {kind: wall, name: north wall, center: [-0.15, 0.25], size: [0.40, 0.02], color: "#7a5c3a"}
  - {kind: wall, name: corner east, center: [0.25, -0.10], size: [0.02, 0.32], color: "#7a5c3a"}
  - {kind: wall, name: corner south, center: [0.17, -0.25], size: [0.18, 0.02], color: "#7a5c3a"}
  - {kind: box, name: crate, center: [0.30, 0.30], size: [0.10, 0.10], yaw_deg: 30, color: "#3a6ea5"}
  - {kind: cylinder, name: post 1, center: [-0.25, -0.20], radius: 0.020, color: "#c0392b"}
  - {kind: cylinder, name: post 2, center: [-0.30, 0.05], radius: 0.015, color: "#c0392b"}
  - {kind: cylinder, name: post 3, center: [0.10, 0.32], radius: 0.020, color: "#c0392b"}
  - {kind: cylinder, name: post 4, center: [-0.05, -0.30], radius: 0.025, color: "#c0392b"}
starts:
  - {x: 0.0, y: 0.10, theta_deg: 0}
  - {x: -0.35, y: -0.35, theta_deg: 45}
  - {x: 0.38, y: -0.38, theta_deg: 135}
start: 0
