# Franka Emika Panda (7-DoF) as MotionBenchMaker models it: robots/descriptions/panda.yaml but for the
# fingers. Not a bundled robot: scenes/mbm loads it by path (docs/MBM.md § Treatment). Every key is
# described in docs/ROBOTS.md.
name: panda
urdf: package://example-robot-data/robots/panda_description/urdf/panda.urdf
srdf: package://example-robot-data/robots/panda_description/srdf/panda.srdf
# The SRDF's end effector: the tool centre point between the fingertips (0.1034 m beyond the flange).
tool_frame: panda_hand_tcp
# The hand's z axis is the approach, the fingers close along y; an object held between them lies
# along x, so x is the grasp axis a_eef (a vertical object is grasped from the side with x vertical).
grasp_axis_in_tool: [1.0, 0.0, 0.0]
# The fingers where MotionBenchMaker's problems hold them: every request's start state gives 0.065 m
# for both finger joints, and VAMP's Panda (resources/panda/panda_spherized.urdf) fixes them there,
# 13 cm apart: beyond the real hand's 0.04 m (the URDF's limit). MBM's goal poses are made for that
# hand (cage: a 7 cm cube up to 18 mm off the grasp's centre, which our 8 cm hand cuts into).
locked_joints:
  panda_finger_joint1: 0.065
  panda_finger_joint2: 0.065
locked_beyond_limits: true
# The SRDF's group state "default": (0, -0.785, 0, -2.356, 0, 1.571, 0.785), the hand down in front.
start_group_state: default
# Every link a joint moves; panda_link0 (the base) is fixed to the world and carries none.
segment_links: [panda_link1, panda_link2, panda_link3, panda_link4, panda_link5, panda_link6, panda_link7,
                panda_hand, panda_leftfinger, panda_rightfinger]
# Each finger carries four collision boxes: one capsule fitted around all four (it encloses them),
# so the forcelets see 10 segments, not 16 (docs/MEASUREMENTS.md § panda-merged-fingers).
merged_links: [panda_leftfinger, panda_rightfinger]
# The Panda's own defaults for its scenes, over the engine's: intermediate goals on. Its survey's
# failures with the paper's engine alone are route traps that a detour beside the obstacle solves
# (docs/MEASUREMENTS.md § survey-panda-default-goals); scenes can still switch them off.
defaults:
  forcelets:
    intermediate_goals: true
# Joint rate limits (docs/ROBOTS.md § Rate limits): Franka's, as libfranka's rate limiter holds every
# command to them (include/franka/rate_limiting.h: kMaxJointVelocity, kMaxJointAcceleration,
# kMaxJointJerk, each less kLimitEps = 1e-3); the FCI documentation's abort limits are 10 % above.
# The controller runs at 1 kHz and stops the arm with a reflex when a command breaks them.
rate_limits:
  velocity_rad_s: {panda_joint1: 2.175, panda_joint2: 2.175, panda_joint3: 2.175, panda_joint4: 2.175,
                   panda_joint5: 2.61, panda_joint6: 2.61, panda_joint7: 2.61}
  acceleration_rad_s2: {panda_joint1: 15.0, panda_joint2: 7.5, panda_joint3: 10.0, panda_joint4: 12.5,
                        panda_joint5: 15.0, panda_joint6: 20.0, panda_joint7: 20.0}
  jerk_rad_s3: {panda_joint1: 7500.0, panda_joint2: 3750.0, panda_joint3: 5000.0, panda_joint4: 6250.0,
                panda_joint5: 7500.0, panda_joint6: 10000.0, panda_joint7: 10000.0}
