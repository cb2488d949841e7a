# The first model's check world: the bundled `harbour` (laid out by us, never tuned on)
# without its plates, as `city_no_plates` is `city` without them. No exp1 choice was made
# on it; a result that holds in the city and not here was tuned, not found. Its basin,
# channel and docks are floor colour only to the first model. Lengths in m, angles in deg.
name: harbour_no_plates
description: the harbour's buildings, basin, channel and docks, without the plates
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
starts:
  - {x: -0.10, y: -0.15, theta_deg: 0}
  - {x: -0.30, y: 0.20, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
