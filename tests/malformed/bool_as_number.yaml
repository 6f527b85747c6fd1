robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
obstacles:
  - {shape: cylinder, center: [0.5, 0.0, 0.25], radius: true, length: 0.3}
