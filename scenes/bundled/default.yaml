# The default scene of the workbench (`workbench serve`, `workbench run`).
# CoRA reaches from a relaxed posture to a target on the table in front of it; a vertical
# cylinder (diameter 0.08 m, length 0.30 m, standing on the table) stands across the way.
# The start posture came from a small inverse-kinematics search (python -m scenes._default_start):
# the tool point at (0.40, -0.20, 0.25) m, grasp axis vertical, upper arm down, forearm forward,
# at least 0.4 rad from every joint limit, clear of the cylinder.
name: default
description: CoRA reaches around a vertical cylinder to a target on the table.
robot: cora
start: [-0.7939, -0.6584, 1.1148, 0.3635, 1.1516, -0.2372, 1.12, -0.3202]
target:
  position: [0.6, 0.0, 0.2]
  axis: [0.0, 0.0, 1.0]
obstacles:
- {shape: cylinder, center: [0.5, -0.1, 0.15], axis: [0.0, 0.0, 1.0], radius: 0.04, length: 0.3}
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
