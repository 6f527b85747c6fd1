# UFactory xArm7 (7-DoF), from example-robot-data's xarm_description. Read by robots.load("xarm7").
# Every key is described in docs/ROBOTS.md.
name: xarm7
urdf: package://example-robot-data/robots/xarm_description/urdf/xarm7.urdf
srdf: package://example-robot-data/robots/xarm_description/srdf/xarm7.srdf
# The flange (link_eef sits on link7's origin; the URDF carries no gripper). Its z axis is the
# approach; x, perpendicular to it, is the grasp axis (the same convention as the Panda's hand).
tool_frame: link_eef
grasp_axis_in_tool: [1.0, 0.0, 0.0]
# The SRDF's group state "home": every joint at 0, the flange pointing down in front of the base.
start_group_state: home
# Every link a joint moves; link_base is fixed to the world and carries none.
segment_links: [link1, link2, link3, link4, link5, link6, link7]
