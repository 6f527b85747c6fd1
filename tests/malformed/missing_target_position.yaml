robot: cora
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {axis: [0, 0, 1]}
