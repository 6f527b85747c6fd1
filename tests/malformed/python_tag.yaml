robot: !!python/object/apply:os.system ["echo pwned"]
start: [0, 0, 0, 0, 0, 0, 0, 0]
target: {position: [0.6, 0.0, 0.2]}
