# Showcase "coupling" (the paper's Fig. 5, section III.C): `workbench showcase coupling`.
# CoRA starts from its posture for the tool point (0.35, -0.2, 0.3) m and must turn the grasp axis
# almost 90 degrees to a horizontal object axis (gamma = 1.52 rad at the start) while it reaches
# across to a target low on its other side, past a vertical cylinder (diameter 0.08 m, length
# 0.30 m) met after about 0.9 s. With the temporal coupling (this file, eq. 13-15) w_gamma falls
# to 0.22 while the hand evades the cylinder, which leaves the arm freer to get around it; with the
# orientation forcelet always on (the showcase's other variant) the evasion takes longer (20.0 s
# against 29.0 s).
# Found by the seeded search of scenes/_showcase_design.py (coupling, seed 939; seed 14 before the
# sub-stepped obstacle forcelet and the rate stage, on which it saved only 3 %); the claims hold
# with the cylinder moved by +-3 and +-6 mm along x, y and z (saving 17-57 %).
name: showcase-coupling
description: "Fig. 5: the same movement with the orientation coupled to reaching and always on."
robot: cora
start: [-0.8583, 0.1861, 1.1364, 2.7129, -1.2208, 0.0803, -1.1771, -2.697]
target:
  position: [0.678, 0.356, 0.156]
  axis: [-0.237, -0.971, 0.037]
obstacles:
- {shape: cylinder, center: [0.518, 0.01, 0.298], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
