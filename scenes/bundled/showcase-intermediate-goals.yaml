# Showcase "intermediate-goals" (beyond the paper, its section IV): `workbench showcase intermediate-goals`.
# CoRA reaches 0.37 m from its start (tool at 0.37, 0.00, 0.30 m) to a target beyond and above a
# vertical cylinder (diameter 0.08 m, length 0.30 m, its top at z = 0.26 m). With the paper's
# dynamics alone (the showcase's `direct` variant, goals off) the tool comes in over the cylinder,
# the hand held 8.5 cm from it, and stops 3 cm above the target: stuck at 10.7 s. Through the one
# intermediate goal below (a fixed point of this file, not the planner's search) the tool first
# goes down beside the cylinder, 0.12 m from its surface to the left of the start-target line,
# passes the goal within the switch radius (0.04 m) at 4.5 s, and reaches the target at 18.6 s.
# Found by the seeded search of scenes/_showcase_design.py (intermediate-goals, seed 545; the
# goal is the planner's catalogue point "side_other0", at the cylinder's centre height); the
# claims hold with the cylinder moved by +-3 and +-6 mm along x, y and z (the goal stays).
name: showcase-intermediate-goals
description: "Beyond the paper: the direct movement is stuck; one intermediate goal makes it reach."
robot: cora
start: [-0.4231, 0.1523, 1.1632, 2.7261, -1.2736, 0.0935, -1.2198, -2.7018]
target:
  position: [0.695, 0.152, 0.393]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.601, 0.126, 0.108], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
intermediate_goals:
- [0.525, 0.282, 0.108]
forcelets:
  reaching: true
  orientation: true
  coupling: true
  obstacles: true
  damping: state
  joint_limits: combined
  intermediate_goals: true
gains: {}
duration: 60.0
dt: 0.025
