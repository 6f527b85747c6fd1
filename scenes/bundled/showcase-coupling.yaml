# Showcase "coupling" (the paper's Fig. 5, section III.C): `workbench showcase coupling`.
# CoRA starts from its posture for the tool point (0.45, -0.4, 0.15) m and must turn the grasp axis
# to a tilted object axis (gamma = 1.20 rad at the start) while it reaches forward to a target past
# a vertical cylinder (diameter 0.08 m, length 0.30 m) met after about 1.0 s. With the temporal
# coupling (this file, eq. 13-15) w_gamma falls to 0.27 while the hand evades the cylinder, which
# leaves the arm freer to get around it; with the orientation forcelet always on (the showcase's
# other variant) the evasion takes longer (10.6 s against 15.0 s).
# Found by the seeded search of scenes/_showcase_design.py (coupling, seed 675; seed 939 and, before
# it, seed 14 on earlier engines: on this one the always-on variant of 939 times out); the claims
# hold with the cylinder moved by +-3 and +-6 mm along x, y and z (saving 15-31 %).
name: showcase-coupling
description: "Fig. 5: the same movement with the orientation coupled to reaching and always on."
robot: cora
start: [-0.678, 2.0587, -1.0812, -2.097, 1.0883, -0.6247, 0.9216, -0.3306]
target:
  position: [0.741, -0.072, 0.242]
  axis: [-0.772, 0.556, 0.309]
obstacles:
- {shape: cylinder, center: [0.587, -0.164, 0.109], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
