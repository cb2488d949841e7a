# A third city for the second model, laid out and coloured unlike `city` and `town` and never
# tuned on: a wider than deep harbour whose basin and channel (rivers: forbidden) are orange,
# whose docks (forbidden floor, kind green) are yellow, with red plates, white, navy, teal and
# purple buildings, on a blue-grey floor. Lengths in m, angles in deg.
name: harbour
description: a harbour with an orange basin and channel, yellow docks and red plates
size: [1.7, 1.3]
floor_color: "#9aa8b8"
border: {height: 0.15, thickness: 0.02, color: "#3a4450"}
elements:
  - {kind: building, name: white warehouse, center: [-0.55, 0.35], size: [0.30, 0.25], color: "#e6e6e6"}
  - {kind: building, name: navy office, center: [0.65, 0.35], size: [0.25, 0.30], color: "#2a3f80"}
  - {kind: building, name: teal crane, center: [-0.15, -0.40], size: [0.20, 0.20], color: "#1a8a80"}
  - {kind: building, name: purple shed, center: [0.20, -0.45], size: [0.15, 0.20], color: "#8040a0"}
  - {kind: river, name: basin, center: [0.55, -0.35], size: [0.25, 0.45], color: "#e8892a"}
  - {kind: river, name: channel, center: [0.20, 0.40], size: [0.45, 0.08], color: "#e8892a"}
  - {kind: green, name: west dock, center: [-0.55, -0.35], size: [0.20, 0.20], color: "#f0d020"}
  - {kind: green, name: middle dock, center: [0.15, 0.00], size: [0.14, 0.14], color: "#f0d020"}
  - {kind: plate, name: plate west, center: [-0.30, 0.00], size: [0.10, 0.06], color: "#c03030"}
  - {kind: plate, name: plate east, center: [0.40, 0.05], size: [0.06, 0.10], yaw_deg: 15, color: "#c03030"}
  - {kind: plate, name: plate far west, center: [-0.65, 0.05], size: [0.08, 0.08], color: "#c03030"}
  - {kind: plate, name: plate north, center: [0.00, 0.20], size: [0.08, 0.06], color: "#c03030"}
starts:
  - {x: -0.10, y: -0.15, theta_deg: 0}
  - {x: -0.30, y: 0.20, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
