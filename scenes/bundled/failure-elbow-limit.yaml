# A failing movement, bundled to see how the workbench explains one: the joint-limits showcase's scene
# (scenes/bundled/showcase-joint-limits.yaml) in the simple joint-limit mode (eq. 19-21). The elbow
# (joint 5) and the shoulder pivot (joint 3) end near their limits: the simple forcelet pushes them back,
# reaching pulls them on, and the two take turns until the time limit, the tool several centimetres
# short of the target (tests/test_explain.py holds the explanation to that).
name: failure-elbow-limit
description: "A failure to explain: the elbow near its limit, the simple joint-limit mode, a timeout."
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
  joint_limits: simple
gains: {}
duration: 60.0
dt: 0.025
