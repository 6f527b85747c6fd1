robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [1e308, 0.0, 0.2]}
