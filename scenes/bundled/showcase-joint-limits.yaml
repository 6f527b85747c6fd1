# Showcase "joint-limits" (the paper's Fig. 6, section III.D): `workbench showcase joint-limits`.
# CoRA reaches from its right to a target close in front of its body; a vertical cylinder
# (diameter 0.08 m, length 0.30 m) between the start and the target makes the arm go around it, so
# that the final configuration bends the elbow (joint 5) close to its limit -pi/2 (without the
# cylinder it stays at least 0.12 rad from it). As in the paper the orientation forcelet is off
# and damping is permanent.
# The showcase runs the three joint-limit modes: clip (the clamp stops the elbow at the limit),
# simple (eq. 19-21: pushed back and forth, never arriving) and combined (this file, eq. 22-24).
# Found by the seeded search of scenes/_showcase_design.py (joint-limits, seed 2258); the claims
# hold with the cylinder moved by +-3 and +-6 mm along x, y and z.
# Designed with the paper's safety offset c = 0.1 rad/s, now the default (with c = 0.05 the
# combined mode still reaches without a clamp event, but less smoothly near the limit).
# It keeps the paper's obstacle forcelet near the target (task_null_share 0): with the extension
# that moves it into the tool task's null space there, simple mode comes to rest 2.4 cm short of the
# target in one of the +-6 mm variants instead of cycling.
name: showcase-joint-limits
description: "Fig. 6: a final configuration near the elbow's limit, in the three joint-limit modes."
robot: cora
start: [-0.7334, 2.3526, -1.0779, 1.0101, -1.0888, 2.4341, 1.0712, 0.0039]
target:
  position: [0.223, 0.279, 0.324]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.431, 0.018, 0.102], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
forcelets:
  reaching: true
  orientation: false
  coupling: true
  obstacles: true
  damping: permanent
  joint_limits: combined
gains: {task_null_share: 0.0}
duration: 60.0
dt: 0.025
