# Universal Robots UR5 (6-DoF), from example-robot-data's ur_description. Read by robots.load("ur5").
# Every key is described in docs/ROBOTS.md.
name: ur5
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
# The flange frame of the ROS-Industrial convention: z out of the flange (the approach); x,
# perpendicular to it, is the grasp axis (the same convention as the Panda's hand).
tool_frame: tool0
grasp_axis_in_tool: [1.0, 0.0, 0.0]
# ur5.srdf has no group state. The start is the usual "elbow up" posture: upper arm vertical,
# forearm horizontal, the flange pointing down, the tool 0.49 m in front of the base (x), 0.11 m to
# its left (y) and 0.43 m up.
start_posture:
  shoulder_pan_joint: 0.0
  shoulder_lift_joint: -1.5707963267948966
  elbow_joint: 1.5707963267948966
  wrist_1_joint: -1.5707963267948966
  wrist_2_joint: -1.5707963267948966
  wrist_3_joint: 0.0
# Every link a joint moves, but ee_link: its collision box (1 cm) is a placeholder inside the
# wrist_3 mesh. base_link is fixed to the world and carries none.
segment_links: [shoulder_link, upper_arm_link, forearm_link, wrist_1_link, wrist_2_link, wrist_3_link]
# Joint rate limits (docs/ROBOTS.md § Rate limits). Velocity: Universal Robots' UR5/CB3 user manual,
# 180°/s (π rad/s) on every joint. UR publishes no acceleration or jerk limit (its ROS 2 description:
# "acceleration limits are not publicly available"); a choice, said in docs/ROBOTS.md: acceleration
# 5 rad/s², the value UR's own driver gives MoveIt ("chosen conservatively"), and jerk 625 rad/s³,
# that acceleration reached within one cycle of the CB3 controller (8 ms, 125 Hz).
rate_limits:
  velocity_rad_s: {shoulder_pan_joint: 3.141592653589793, shoulder_lift_joint: 3.141592653589793,
                   elbow_joint: 3.141592653589793, wrist_1_joint: 3.141592653589793,
                   wrist_2_joint: 3.141592653589793, wrist_3_joint: 3.141592653589793}
  acceleration_rad_s2: {shoulder_pan_joint: 5.0, shoulder_lift_joint: 5.0, elbow_joint: 5.0, wrist_1_joint: 5.0,
                        wrist_2_joint: 5.0, wrist_3_joint: 5.0}
  jerk_rad_s3: {shoulder_pan_joint: 625.0, shoulder_lift_joint: 625.0, elbow_joint: 625.0, wrist_1_joint: 625.0,
                wrist_2_joint: 625.0, wrist_3_joint: 625.0}
# The UR5's own safety gains (docs/MEASUREMENTS.md § rate-stage, 2026-12-24 subsection): the obstacle
# forcelet and its push-away at half the engine's (α_obs 20 m/s², push 2.5 m/s²), so that their shares
# fit the arm's 5 rad/s² and the rate stage holds fewer movements short of the target; chosen on the
# even survey cases.
defaults:
  gains:
    alpha_obs: 20.0
    alpha_push: 2.5
