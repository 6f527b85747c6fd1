robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
start: [0.1, 0, 0, 0, 0, 0, 0, 0]
