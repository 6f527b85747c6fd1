# The default scene of the UFactory xArm7 (the workbench's Robot dropdown, `workbench run`).
# The xArm7 starts in its SRDF's "home" posture (robots/descriptions/xarm7.yaml: every joint at 0,
# the flange down in front, at (0.21, 0.00, 0.12) m) and reaches to a target to its right, around
# a vertical cylinder (diameter 0.08 m, length 0.30 m) in the way.
# Checked with `workbench run` (reached); the target moved by 3 cm in x and y reaches too.
name: default-xarm7
description: The xArm7 reaches around a vertical cylinder to a target on the table.
robot: xarm7
start: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
target:
  position: [0.45, -0.2, 0.25]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.35, -0.08, 0.15], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
