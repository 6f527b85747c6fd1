robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
obstacles: {shape: sphere, center: [0.5, 0.0, 0.2], radius: 0.05}
