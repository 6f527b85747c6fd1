robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
obstacles:
  - {shape: sphere, center: [0.4, 0.2, 0.2], radius: 0.05}
  - {shape: cylinder, center: [0.5, 0.0, 0.25], axis: [0, 0, 1], radius: -0.1, length: 0.3}
