# A failing movement, bundled to see how the workbench explains one: the joint-limits showcase's scene
# (scenes/bundled/showcase-joint-limits.yaml) in the simple joint-limit mode (eq. 19-21). The elbow
# (joint 5) ends near its limit -pi/2: the simple forcelet pushes it back, reaching pulls it on, and the
# two take turns until the time limit, the tool several centimetres short of the target
# (tests/test_explain.py holds the explanation to that).
name: failure-elbow-limit
description: "A failure to explain: the elbow near its limit, the simple joint-limit mode, a timeout."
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
  joint_limits: simple
gains: {task_null_share: 0.0}
duration: 60.0
dt: 0.025
