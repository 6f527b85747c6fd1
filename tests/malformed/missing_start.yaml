robot: cora
target: {position: [0.6, 0.0, 0.2]}
