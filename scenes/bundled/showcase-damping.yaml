# Showcase "damping" (the paper's Fig. 4, section III.B): `workbench showcase damping`.
# CoRA reaches from its posture for the tool point (0.45, -0.2, 0.15) m past a vertical cylinder
# (diameter 0.08 m, length 0.30 m) standing on its right, to a target just beyond it. Near the
# target the hand is close to the cylinder: the obstacle forcelet and the reaching forcelet
# oppose each other. With state-dependent damping (this file, eq. 18) the arm gets past at once
# (8.7 s); with damping permanently on (the showcase's other variant) the obstacle forcelet acts
# through all of the extra time and the movement takes 3.5 times as long (30.6 s).
# Found by the seeded search of scenes/_showcase_design.py (damping, seed 2041; seed 2760 before
# the sub-stepped obstacle forcelet and the rate stage, on which one of the +-6 mm moves gave
# 1.8x); the claims hold with the cylinder moved by +-3 and +-6 mm along x, y and z (3.2-4.0x).
# Designed with the default gains (the obstacle speed gate and task_null_share at their defaults).
name: showcase-damping
description: "Fig. 4: the same movement with state-dependent and with permanent damping."
robot: cora
start: [-0.5698, 2.1479, -1.0931, 0.7552, -1.1022, 2.6278, 1.0822, -0.3711]
target:
  position: [0.703, -0.389, 0.286]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.591, -0.428, 0.235], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
