# Showcase "reactive" (beyond the paper: an obstacle that moves): `workbench showcase reactive`.
# CoRA reaches from its default start to the default target, 0.28 m away, in 4.4 s when nothing is
# in the way. A vertical cylinder (diameter 0.08 m, length 0.30 m) starts 0.15 m outside that
# straight reach and crosses it at 0.1 m/s, over the point the tool passes at 80 % of its way
# (t = 1.5 s), and stops 0.15 m on the other side (t = 3.05 s). Nothing is re-planned: each step's
# forcelets see the cylinder where it is, with its velocity (docs/EQUATIONS.md § moving obstacles).
# The claims hold with the cylinder's speed changed by +-10 % and with it moved by +-3 and +-6 mm
# along x, y and z (scenes/showcases/reactive.py).
name: showcase-reactive
description: "An obstacle crosses the reaching path mid-movement: the arm evades it and still reaches."
robot: cora
start: [-0.7939, -0.6584, 1.1148, 0.3635, 1.1516, -0.2372, 1.12, -0.3202]
target:
  position: [0.6, 0.0, 0.2]
  axis: [0.0, 0.0, 1.0]
obstacles:
- shape: cylinder
  axis: [0.0, 0.0, 1.0]
  radius: 0.04
  length: 0.3
  motion:
    waypoints:
    - [0.0, 0.67, -0.153, 0.15]
    - [3.048, 0.45, 0.058, 0.15]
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
