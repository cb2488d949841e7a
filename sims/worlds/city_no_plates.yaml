# The first model's world: the paper's city for its first experiment ("a city with
# buildings, a river, and green spaces"), the bundled `city` without its plates. The plates
# are the second experiment's difficulty 3; the first model has neither a danger input nor
# a camera, so the river and the parks are only floor colour to it, and what it can meet
# are the buildings and the border. Same layout, starts and colours as `city` otherwise.
# Lengths in m, angles in deg.
name: city_no_plates
description: the city's streets, buildings, river and green spaces, without the plates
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
starts:
  - {x: 0.0, y: 0.25, theta_deg: 0}
  - {x: 0.15, y: -0.05, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
