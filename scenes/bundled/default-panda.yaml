# The default scene of the Franka Panda (the workbench's Robot dropdown, `workbench run`).
# The Panda starts in its SRDF's "default" posture (robots/descriptions/panda.yaml: the hand down
# in front, the tool point at (0.31, 0.00, 0.49) m) and reaches down to a target on the table to
# its right, around a vertical cylinder (diameter 0.08 m, length 0.30 m) in the way.
# Checked with `workbench run` (reached); the target moved by 3 cm in x and y reaches too.
name: default-panda
description: The Panda reaches around a vertical cylinder to a target on the table.
robot: panda
start: [0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398]
target:
  position: [0.5, -0.25, 0.2]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.45, -0.1, 0.15], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
forcelets:
  reaching: true
  orientation: true
  coupling: true
  obstacles: true
  damping: state
  joint_limits: combined
gains: {}
duration: 60.0
dt: 0.025
