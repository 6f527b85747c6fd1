robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
obstacles:
  - {shape: box, center: [0.5, 0.0, 0.1], size: [0.1, 0.0, 0.2]}
