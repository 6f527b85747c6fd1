# Showcase "coupling" (the paper's Fig. 5, section III.C): `workbench showcase coupling`.
# CoRA starts with the grasp axis vertical and must turn it almost 90 degrees to a horizontal
# object axis (gamma = 1.56 rad at the start) while it reaches across a vertical cylinder
# (diameter 0.08 m, length 0.30 m) met after about 2.5 s. With the temporal coupling (this file,
# eq. 13-15) w_gamma falls to 0 while the hand evades the cylinder, which leaves the arm freer to
# get around it; with the orientation forcelet always on (the showcase's other variant) the
# evasion takes longer.
# Found by the seeded search of scenes/_showcase_design.py (coupling, seed 14); the claims hold
# with the cylinder moved by +-3 and +-6 mm along x, y and z.
name: showcase-coupling
description: "Fig. 5: the same movement with the orientation coupled to reaching and always on."
robot: cora
start: [-0.8997, 2.098, -1.0804, -2.2193, 1.0898, -0.6049, 1.0715, -0.3201]
target:
  position: [0.558, 0.203, 0.358]
  axis: [-0.272, 0.962, 0.025]
obstacles:
- {shape: cylinder, center: [0.561, 0.017, 0.249], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
forcelets:
  reaching: true
  orientation: true
  coupling: true
  obstacles: true
  damping: state
  joint_limits: combined
# Designed with the paper's safety offset c = 0.1 rad/s, now the default (with c = 0.05 one of
# the twelve +-3/+-6 mm obstacle moves saves only 6 % instead of at least 10 %).
gains: {}
duration: 60.0
dt: 0.025
