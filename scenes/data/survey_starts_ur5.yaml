# The six initial configurations of the systematic survey on ur5 (scenes/survey/),
# in the design scaled to its reach (the design block). Found by inverse kinematics, see
# scenes/survey/starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts --robot ur5
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: ur5
generated: '2026-12-17T02:42:23Z'
regenerate: python -m scenes.survey --regenerate-starts --robot ur5
design:
  shoulder_m:
  - 0.0
  - 0.0
  - 0.089159
  reach_m: 0.9499
  scale: 0.790135
  rule: 'CoRA''s design mapped about the shoulder point c (the base axis at the height of the first horizontal
    joint axis): p -> c + k (p - c_cora), k = reach / CoRA''s reach (the farthest the tool point gets
    from c within the joint limits); the obstacle''s radius and length times k; see docs/SURVEY.md'
  forward_distance_m: 0.23704
  start_positions_m:
  - - 0.23704
    - -0.316054
    - -0.124572
  - - 0.23704
    - -0.316054
    - 0.033454
  - - 0.23704
    - 0.0
    - -0.124572
  - - 0.23704
    - 0.0
    - 0.033454
  - - 0.23704
    - 0.316054
    - -0.124572
  - - 0.23704
    - 0.316054
    - 0.033454
  target_x_m:
  - 0.474081
  - 0.553094
  target_y_m:
  - -0.474081
  - -0.316054
  - -0.158027
  - 0.0
  - 0.158027
  - 0.316054
  - 0.474081
  target_z_m:
  - -0.085066
  - 0.072961
  obstacle_radius_m: 0.031605
  obstacle_length_m: 0.23704
  table_z_m: -0.243093
forward_distance_m: 0.23704
forward_distance_reason: CoRA's 0.30 m times k (the whole design is scaled; not chosen by any success
  rate). The postures found there are checked with the exact referee (min_clearance_m below).
ik:
  objective: 'maximise min_j margin_j + W_APPROACH * (approach . x) + W_GRASP * (grasp . z) over the 6
    joints (margin_j: distance of joint j to its nearer limit)'
  W_APPROACH: 0.3
  W_GRASP: 0.1
  arm:
    approach_axis_in_tool:
    - 0.0
    - 0.0
    - 1.0
    shoulder: upper_arm_link
    elbow: forearm_link
    wrist: wrist_1_link
    trunk_joint: shoulder_pan_joint
  constraints:
    tool_point: at the start position
    approach_max_off_forward_deg: not bounded (ARMS)
    grasp_axis_max_tilt_deg: not bounded (ARMS)
    upper_arm_min_below_horizontal_deg: not bounded (ARMS)
    elbow_min_bend_deg: 30.0
    forearm: not bounded (ARMS)
    elbow_and_wrist_min_height_above_table_m: 0.071112
    trunk_max_turn_deg: 90.0
    hand_max_off_arm_front_deg: 90.0
    self_distance_min_m: 0.02
    self_pairs:
    - shoulder_link / forearm_link
    - shoulder_link / wrist_1_link
    - shoulder_link / wrist_2_link
    - shoulder_link / wrist_3_link
    - upper_arm_link / wrist_1_link
    - upper_arm_link / wrist_2_link
    - upper_arm_link / wrist_3_link
    - forearm_link / wrist_3_link
    obstacle_clearance_min_m: 0.01
    obstacle_clearance_in_optimiser: the capsules' lower bound of the exact clearance; where it leaves
      a start no feasible posture, the exact referee's (the capsule bound where it reads contact), restarts
      from the same seeds; each start's clearance_in_optimiser says which
  solver: scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and t in [-1.0,
    2.0]; 6 restarts from numpy default_rng(2011) uniform in the middle 90 % of each joint's range, each
    first brought to the start position by scipy.optimize.least_squares; best feasible optimum kept
starts:
- index: 0
  name: right-low
  q_rad:
  - -1.41348310721728
  - -0.6397190516616722
  - 2.0381085705022954
  - 5.179701224092324
  - -0.4109354739070978
  - 1.2992035790867404
  tool_position_m:
  - 0.23704
  - -0.316054
  - -0.124572
  achieved_tool_position_m:
  - 0.23704
  - -0.316054
  - -0.124572
  tool_position_error_m: 7.630886834359257e-13
  min_joint_margin_rad: 1.103484
  min_joint_margin_joints:
  - elbow_joint
  - wrist_1_joint
  joint_margins_rad:
  - 4.8697
  - 5.6435
  - 1.1035
  - 1.1035
  - 5.8722
  - 4.984
  approach_axis:
  - 0.8455
  - 0.5211
  - 0.1161
  approach_off_forward_deg: 32.27
  grasp_axis:
  - -0.0988
  - -0.0609
  - 0.9932
  grasp_axis_tilt_deg: 6.67
  upper_arm_below_horizontal_deg: -35.07
  hand_off_torso_front_deg: 27.86
  elbow_bend_deg: 115.7
  min_clearance_m: 0.02779
  min_clearance_link: upper_arm_link
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.05291
  - 0.04001
  - 0.04793
  - 0.03445
  - 0.08061
  - 0.06838
  - 0.11823
  - 0.0969
  - 0.08647
  - 0.06708
  - 0.04641
  - 0.03939
  - 0.04029
  - 0.02779
  - 0.08452
  - 0.07158
  - 0.08053
  - 0.06744
  - 0.10851
  - 0.09589
  - 0.14397
  - 0.11766
  - 0.11134
  - 0.09323
  - 0.07661
  - 0.06799
  - 0.07325
  - 0.06025
  restarts: 6
  feasible_optima: 1
  clearance_in_optimiser: capsule bound
- index: 1
  name: right-high
  q_rad:
  - -1.4113718879191761
  - -1.093699283751996
  - 2.1460849464443603
  - 5.287677600034367
  - -0.4328299934098875
  - 1.5191318567956402
  tool_position_m:
  - 0.23704
  - -0.316054
  - 0.033454
  achieved_tool_position_m:
  - 0.23704
  - -0.316054
  - 0.033454
  tool_position_error_m: 2.3319389494746103e-10
  min_joint_margin_rad: 0.995508
  min_joint_margin_joints:
  - elbow_joint
  - wrist_1_joint
  joint_margins_rad:
  - 4.8718
  - 5.1895
  - 0.9955
  - 0.9955
  - 5.8504
  - 4.7641
  approach_axis:
  - 0.8298
  - 0.5576
  - 0.0238
  approach_off_forward_deg: 33.92
  grasp_axis:
  - -0.0198
  - -0.0133
  - 0.9997
  grasp_axis_tilt_deg: 1.37
  upper_arm_below_horizontal_deg: -58.77
  hand_off_torso_front_deg: 27.74
  elbow_bend_deg: 121.58
  min_clearance_m: 0.03455
  min_clearance_link: upper_arm_link
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.04554
  - 0.05203
  - 0.04015
  - 0.04686
  - 0.07695
  - 0.08353
  - 0.11331
  - 0.11767
  - 0.08416
  - 0.07654
  - 0.04486
  - 0.04515
  - 0.03964
  - 0.03455
  - 0.07699
  - 0.08349
  - 0.07294
  - 0.07951
  - 0.10217
  - 0.10876
  - 0.1393
  - 0.13986
  - 0.10983
  - 0.10486
  - 0.07671
  - 0.07619
  - 0.07303
  - 0.06788
  restarts: 6
  feasible_optima: 1
  clearance_in_optimiser: capsule bound
- index: 2
  name: front-low
  q_rad:
  - -0.9348285218159438
  - -0.5342079507597713
  - 2.541007621776372
  - 5.065271127709211
  - 0.1352844364442486
  - -5.4966834458927
  tool_position_m:
  - 0.23704
  - 0.0
  - -0.124572
  achieved_tool_position_m:
  - 0.23704
  - -0.0
  - -0.124572
  tool_position_error_m: 4.2703831338323826e-12
  min_joint_margin_rad: 0.600585
  min_joint_margin_joints:
  - elbow_joint
  joint_margins_rad:
  - 5.3484
  - 5.749
  - 0.6006
  - 1.2179
  - 6.1479
  - 0.7865
  approach_axis:
  - 0.8536
  - 0.5121
  - -0.0957
  approach_off_forward_deg: 31.4
  grasp_axis:
  - 0.0821
  - 0.0492
  - 0.9954
  grasp_axis_tilt_deg: 5.49
  upper_arm_below_horizontal_deg: -29.35
  hand_off_torso_front_deg: 53.56
  elbow_bend_deg: 142.57
  min_clearance_m: 0.01
  min_clearance_link: wrist_1_link
  min_clearance_case: t3-o2
  min_clearance_per_target_m:
  - 0.05403
  - 0.03692
  - 0.02319
  - 0.01
  - 0.0331
  - 0.02149
  - 0.04832
  - 0.03488
  - 0.08111
  - 0.068
  - 0.10683
  - 0.0867
  - 0.13624
  - 0.1185
  - 0.08084
  - 0.06577
  - 0.05604
  - 0.04272
  - 0.06357
  - 0.05059
  - 0.08095
  - 0.06785
  - 0.10913
  - 0.09623
  - 0.13716
  - 0.11849
  - 0.16442
  - 0.14679
  restarts: 30
  feasible_optima: 1
  clearance_in_optimiser: exact referee
- index: 3
  name: front-high
  q_rad:
  - -0.8696933944894004
  - -1.3248504771503422
  - 2.635408481575767
  - -1.1843254151389724
  - 5.777001135165995
  - -4.822901644548244
  tool_position_m:
  - 0.23704
  - 0.0
  - 0.033454
  achieved_tool_position_m:
  - 0.23704
  - -0.0
  - 0.033454
  tool_position_error_m: 9.71445146547012e-17
  min_joint_margin_rad: 0.506184
  min_joint_margin_joints:
  - elbow_joint
  - wrist_2_joint
  joint_margins_rad:
  - 5.4135
  - 4.9583
  - 0.5062
  - 5.0989
  - 0.5062
  - 1.4603
  approach_axis:
  - 0.358
  - 0.9317
  - 0.061
  approach_off_forward_deg: 69.02
  grasp_axis:
  - -0.0219
  - -0.057
  - 0.9981
  grasp_axis_tilt_deg: 3.5
  upper_arm_below_horizontal_deg: -69.0
  hand_off_torso_front_deg: 49.83
  elbow_bend_deg: 147.34
  min_clearance_m: 0.02501
  min_clearance_link: wrist_3_link
  min_clearance_case: t6-o0
  min_clearance_per_target_m:
  - 0.06744
  - 0.07401
  - 0.04207
  - 0.03733
  - 0.03149
  - 0.03177
  - 0.02501
  - 0.03157
  - 0.05929
  - 0.0659
  - 0.10079
  - 0.10299
  - 0.13005
  - 0.12765
  - 0.09569
  - 0.10117
  - 0.07322
  - 0.06882
  - 0.0647
  - 0.06443
  - 0.05823
  - 0.06468
  - 0.08495
  - 0.09145
  - 0.13256
  - 0.13575
  - 0.15894
  - 0.15766
  restarts: 23
  feasible_optima: 1
  clearance_in_optimiser: capsule bound
- index: 4
  name: left-low
  q_rad:
  - 0.7532616287512176
  - -0.5537556141325242
  - 2.3261709409437774
  - -2.2337115416963513
  - 2.088668769185035
  - 5.467763595562984
  tool_position_m:
  - 0.23704
  - 0.316054
  - -0.124572
  achieved_tool_position_m:
  - 0.23704
  - 0.316054
  - -0.124572
  tool_position_error_m: 1.3877787807814457e-16
  min_joint_margin_rad: 0.815422
  min_joint_margin_joints:
  - elbow_joint
  - wrist_3_joint
  joint_margins_rad:
  - 5.5299
  - 5.7294
  - 0.8154
  - 4.0495
  - 4.1945
  - 0.8154
  approach_axis:
  - 0.9062
  - 0.1711
  - 0.3867
  approach_off_forward_deg: 25.02
  grasp_axis:
  - 0.0506
  - 0.864
  - -0.5009
  grasp_axis_tilt_deg: 120.06
  upper_arm_below_horizontal_deg: -30.41
  hand_off_torso_front_deg: 9.97
  elbow_bend_deg: 131.29
  min_clearance_m: 0.01
  min_clearance_link: forearm_link
  min_clearance_case: t7-o2
  min_clearance_per_target_m:
  - 0.15151
  - 0.13833
  - 0.09659
  - 0.08324
  - 0.05481
  - 0.04138
  - 0.02285
  - 0.01
  - 0.03942
  - 0.01599
  - 0.05138
  - 0.03895
  - 0.06755
  - 0.05527
  - 0.16972
  - 0.15646
  - 0.12138
  - 0.10809
  - 0.08206
  - 0.06863
  - 0.05601
  - 0.04284
  - 0.06969
  - 0.04733
  - 0.08417
  - 0.07073
  - 0.09866
  - 0.08698
  restarts: 33
  feasible_optima: 1
  clearance_in_optimiser: exact referee
- index: 5
  name: left-high
  q_rad:
  - 0.7455923950131842
  - -1.1903057841358502
  - 2.37076537979848
  - 5.011133244896136
  - -4.235746199983597
  - 1.6013011968063755
  tool_position_m:
  - 0.23704
  - 0.316054
  - 0.033454
  achieved_tool_position_m:
  - 0.23704
  - 0.316054
  - 0.033454
  tool_position_error_m: 7.473417450352271e-17
  min_joint_margin_rad: 0.770827
  min_joint_margin_joints:
  - elbow_joint
  joint_margins_rad:
  - 5.5376
  - 5.0929
  - 0.7708
  - 1.2721
  - 2.0474
  - 4.6819
  approach_axis:
  - 0.9613
  - 0.2632
  - 0.0813
  approach_off_forward_deg: 15.99
  grasp_axis:
  - -0.059
  - -0.0914
  - 0.9941
  grasp_axis_tilt_deg: 6.25
  upper_arm_below_horizontal_deg: -63.34
  hand_off_torso_front_deg: 10.41
  elbow_bend_deg: 133.67
  min_clearance_m: 0.01367
  min_clearance_link: forearm_link
  min_clearance_case: t7-o2
  min_clearance_per_target_m:
  - 0.16447
  - 0.16007
  - 0.10545
  - 0.10075
  - 0.05587
  - 0.05265
  - 0.01823
  - 0.01367
  - 0.02262
  - 0.01932
  - 0.04936
  - 0.05606
  - 0.06754
  - 0.07417
  - 0.17975
  - 0.17545
  - 0.12585
  - 0.12176
  - 0.0829
  - 0.07974
  - 0.04962
  - 0.04474
  - 0.05247
  - 0.04814
  - 0.08214
  - 0.08875
  - 0.09958
  - 0.10615
  restarts: 9
  feasible_optima: 1
  clearance_in_optimiser: capsule bound
