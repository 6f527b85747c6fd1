# CoRA's robot description: what the URDF cannot say. Read by robots.load("cora").
urdf: cora.urdf
# The tool frame sits at the tool point between the fingers (docs/CORA.md); its x axis
# is the approach direction, its z axis the grasp axis a_eef of the paper (Fig. 1).
tool_frame: tool
grasp_axis_in_tool: [0.0, 0.0, 1.0]
