# The first model's arena emptied: the same 1 m walled square with none of its inner walls,
# box or cylinders, so every encounter is with the border (a straight wall, or a corner of
# it). For the study of what brings exp1's hits towards the paper's curve (the arena's
# layout: docs/reproduction/exp1.md). Lengths in m, angles in deg.
name: arena_open
description: the arena's walled 1 m square with nothing inside
size: [1.0, 1.0]
floor_color: "#d9d9d9"
border: {height: 0.05, thickness: 0.02, color: "#8c8c8c"}
elements: []
starts:
  - {x: 0.0, y: 0.10, theta_deg: 0}
  - {x: -0.35, y: -0.35, theta_deg: 45}
  - {x: 0.38, y: -0.38, theta_deg: 135}
start: 0
