# Showcase "joint-limits" (the paper's Fig. 6, section III.D): `workbench showcase joint-limits`.
# CoRA reaches from its right to a target high in front of its body; a vertical cylinder
# (diameter 0.08 m, length 0.30 m) between the start and the target makes the arm go around it, so
# that the final configuration bends the elbow (joint 5) close to its limit +pi/2 (without the
# cylinder it stays at least 0.125 rad from it). As in the paper the orientation forcelet is off
# and damping is permanent.
# The showcase runs the three joint-limit modes: clip (the clamp stops the elbow at the limit),
# simple (eq. 19-21: pushed back and forth, never arriving) and combined (this file, eq. 22-24).
# Found by the seeded search of scenes/_showcase_design.py (joint-limits, seed 1141; seed 2258
# before the sub-stepped obstacle forcelet and the rate stage, on which simple mode came to rest
# under a +3 mm move instead of cycling); the claims hold with the cylinder moved by +-3 and +-6 mm
# along x, y and z. Designed with the default gains (task_null_share at its default).
name: showcase-joint-limits
description: "Fig. 6: a final configuration near the elbow's limit, in the three joint-limit modes."
robot: cora
start: [-0.7334, 2.3526, -1.0779, -2.1315, 1.0888, -0.7075, 1.0712, 0.0039]
target:
  position: [0.296, 0.206, 0.485]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.42, -0.117, 0.283], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
forcelets:
  reaching: true
  orientation: false
  coupling: true
  obstacles: true
  damping: permanent
  joint_limits: combined
gains: {}
duration: 60.0
dt: 0.025
