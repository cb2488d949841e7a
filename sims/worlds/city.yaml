# Second model's world: grey streets between tall coloured buildings, a river and green
# spaces (forbidden floor zones that raise the danger signal) and plates: low slabs that
# stop the robot but lie below the IR rays (14.5 mm). Lengths in m, angles in deg.
name: city
description: streets between buildings, a river, green spaces and low plates
size: [1.5, 1.5]
floor_color: "#808080"
border: {height: 0.15, thickness: 0.02, color: "#4d4d4d"}
elements:
  - {kind: building, name: red tower, center: [-0.50, 0.50], size: [0.30, 0.30], color: "#d62728"}
  - {kind: building, name: yellow hall, center: [0.00, 0.55], size: [0.30, 0.20], color: "#e6c619"}
  - {kind: building, name: magenta block, center: [0.50, 0.50], size: [0.25, 0.30], color: "#c2185b"}
  - {kind: building, name: orange store, center: [-0.50, -0.50], size: [0.30, 0.30], color: "#ff7f0e"}
  - {kind: building, name: purple office, center: [0.50, -0.50], size: [0.30, 0.30], color: "#7b3fa0"}
  - {kind: building, name: teal kiosk, center: [0.05, -0.55], size: [0.20, 0.20], color: "#17a2a2"}
  - {kind: river, name: river, center: [-0.35, 0.05], size: [0.80, 0.10], color: "#1f4fd1"}
  - {kind: green, name: east park, center: [0.45, 0.05], size: [0.20, 0.20], color: "#2ca02c"}
  - {kind: green, name: square, center: [-0.05, -0.25], size: [0.15, 0.15], color: "#2ca02c"}
  - {kind: plate, name: plate north, center: [0.20, 0.25], size: [0.12, 0.06], color: "#f2f2f2"}
  - {kind: plate, name: plate west, center: [-0.25, -0.15], size: [0.08, 0.08], color: "#f2f2f2"}
  - {kind: plate, name: plate south, center: [0.25, -0.25], size: [0.06, 0.12], yaw_deg: 20, color: "#f2f2f2"}
starts:
  - {x: 0.0, y: 0.25, theta_deg: 0}
  - {x: 0.15, y: -0.05, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
