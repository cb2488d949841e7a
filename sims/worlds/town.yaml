# A second city, laid out and coloured unlike `city`, to show that what the second model
# learns comes from experience, not from colours built into it: here green is a building,
# the canal (a river: forbidden) is pink, the parks (forbidden) are violet, the plates are
# dark and the floor is tan, not grey. Lengths in m, angles in deg.
name: town
description: a second city with another layout and other colours (green buildings, a pink canal)
size: [1.5, 1.5]
floor_color: "#b0a080"
border: {height: 0.15, thickness: 0.02, color: "#5a4a3a"}
elements:
  - {kind: building, name: green tower, center: [-0.55, -0.05], size: [0.25, 0.35], color: "#2ca02c"}
  - {kind: building, name: blue hall, center: [0.50, 0.55], size: [0.35, 0.20], color: "#1f77b4"}
  - {kind: building, name: brown block, center: [0.05, 0.55], size: [0.20, 0.25], color: "#8c564b"}
  - {kind: building, name: cyan store, center: [0.55, -0.50], size: [0.25, 0.30], color: "#17becf"}
  - {kind: building, name: olive depot, center: [-0.15, -0.55], size: [0.30, 0.20], color: "#bcbd22"}
  - {kind: river, name: canal, center: [0.20, -0.05], size: [0.10, 0.75], color: "#e0457b"}
  - {kind: green, name: north park, center: [-0.45, 0.50], size: [0.25, 0.20], color: "#6a4fd1"}
  - {kind: green, name: east park, center: [0.55, 0.10], size: [0.18, 0.18], color: "#6a4fd1"}
  - {kind: plate, name: plate west, center: [-0.30, 0.20], size: [0.10, 0.06], color: "#202020"}
  - {kind: plate, name: plate south, center: [0.30, -0.30], size: [0.06, 0.10], yaw_deg: 30, color: "#202020"}
  - {kind: plate, name: plate north, center: [-0.15, 0.30], size: [0.08, 0.08], color: "#202020"}
starts:
  - {x: -0.20, y: -0.25, theta_deg: 90}
  - {x: 0.40, y: 0.25, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
