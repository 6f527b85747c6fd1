# The default scene of the Universal Robots UR5 (the workbench's Robot dropdown, `workbench run`).
# The UR5 starts "elbow up" (robots/descriptions/ur5.yaml: upper arm vertical, forearm
# horizontal, the flange down, at (0.49, 0.11, 0.43) m) and reaches down to a target on the table
# to its right, around a vertical cylinder (diameter 0.08 m, length 0.30 m) in the way.
# Checked with `workbench run` (reached); the target moved by 3 cm in x and y reaches too.
name: default-ur5
description: The UR5 reaches around a vertical cylinder to a target on the table.
robot: ur5
start: [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
target:
  position: [0.5, -0.25, 0.2]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.5, -0.07, 0.15], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
