# Showcase "damping" (the paper's Fig. 4, section III.B): `workbench showcase damping`.
# CoRA reaches past a vertical cylinder (diameter 0.08 m, length 0.30 m) standing in front of
# its right shoulder, to a target just beyond it. Near the target the hand segment is close to
# the cylinder: the obstacle forcelet and the reaching forcelet oppose each other, and the way out
# is to turn the wrist (joint 7, from +1.07 to about -1.1 rad) and come in from another direction.
# With state-dependent damping (this file, eq. 18) that happens at once; with damping permanently
# on (the showcase's other variant) the wrist stops half way and the hand creeps along the
# cylinder, 3-4 cm from it, for most of the movement.
# Found by the seeded search of scenes/_showcase_design.py (damping, seed 2760); the claims hold
# with the cylinder moved by +-3 and +-6 mm along x, y and z. It was designed with the obstacle
# speed gate off and keeps it off (b_speed 0): the gate shortens the permanent run to 1.9x in two
# of the +-6 mm variants. It also keeps the paper's obstacle forcelet near the target
# (task_null_share 0): the figure is about the hand held against the cylinder there, which that
# extension (the forcelet moved into the tool task's null space) removes; with it the permanent
# run is 1.9-2.0x in two of the +-3 mm variants.
name: showcase-damping
description: "Fig. 4: the same movement with state-dependent and with permanent damping."
robot: cora
start: [-0.7334, 2.3526, -1.0779, 1.0101, -1.0888, 2.4341, 1.0712, 0.0039]
target:
  position: [0.726, -0.492, 0.225]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.54, -0.514, 0.278], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
forcelets:
  reaching: true
  orientation: true
  coupling: true
  obstacles: true
  damping: state
  joint_limits: combined
gains: {b_speed: 0.0, task_null_share: 0.0}
duration: 60.0
dt: 0.025
