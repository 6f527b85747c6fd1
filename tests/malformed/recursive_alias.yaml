robot: cora
start: &s [0, 0, 0, 0, 0, 0, 0, *s]
target: {position: [0.6, 0.0, 0.2]}
