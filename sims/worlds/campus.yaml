# A fifth world, for the second model's check on a world never tuned on: a campus laid out
# and coloured unlike city, town and harbour, made after exp2's defaults were settled and
# run once. A cyan pond and brook (rivers: forbidden), dark red flowerbeds (forbidden floor,
# kind green), brown plates, yellow, magenta, black and light blue buildings, on an olive-grey
# floor. The magenta gym and the blue lab stand 9 cm from the border: narrow passages.
# Lengths in m, angles in deg.
name: campus
description: a campus with a cyan pond and brook, dark red flowerbeds and brown plates
size: [1.4, 1.2]
floor_color: "#8a8f78"
border: {height: 0.15, thickness: 0.02, color: "#404040"}
elements:
  - {kind: building, name: yellow library, center: [-0.45, 0.30], size: [0.25, 0.22], color: "#e0c040"}
  - {kind: building, name: magenta gym, center: [0.35, 0.42], size: [0.30, 0.18], color: "#d040c0"}
  - {kind: building, name: black hall, center: [0.02, -0.38], size: [0.22, 0.20], color: "#282828"}
  - {kind: building, name: blue lab, center: [0.52, -0.28], size: [0.18, 0.28], color: "#90b8e8"}
  - {kind: river, name: pond, center: [-0.05, 0.15], size: [0.22, 0.16], color: "#30c0d0"}
  - {kind: river, name: brook, center: [-0.45, -0.25], size: [0.08, 0.40], color: "#30c0d0"}
  - {kind: green, name: north flowerbed, center: [0.02, 0.45], size: [0.14, 0.12], color: "#a02828"}
  - {kind: green, name: east flowerbed, center: [0.28, 0.05], size: [0.12, 0.12], color: "#a02828"}
  - {kind: plate, name: plate west, center: [-0.22, -0.08], size: [0.08, 0.08], color: "#b86a20"}
  - {kind: plate, name: plate south, center: [0.30, -0.45], size: [0.06, 0.10], color: "#b86a20"}
  - {kind: plate, name: plate north, center: [-0.22, 0.45], size: [0.10, 0.06], color: "#b86a20"}
  - {kind: plate, name: plate east, center: [0.55, 0.15], size: [0.06, 0.10], yaw_deg: 25, color: "#b86a20"}
starts:
  - {x: -0.15, y: -0.20, theta_deg: 0}
  - {x: 0.20, y: 0.25, theta_deg: 180}
start: random              # each seed starts somewhere else (clear of solids and zones)
