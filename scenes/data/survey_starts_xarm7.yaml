# The six initial configurations of the systematic survey on xarm7 (scenes/survey/),
# in the design scaled to its reach (the design block). Found by inverse kinematics, see
# scenes/survey/starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts --robot xarm7
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: xarm7
generated: '2026-12-16T22:00:16Z'
regenerate: python -m scenes.survey --regenerate-starts --robot xarm7
design:
  shoulder_m:
  - 0.0
  - 0.0
  - 0.267
  reach_m: 0.7721
  scale: 0.642239
  rule: 'CoRA''s design mapped about the shoulder point c (the base axis at the height of the first horizontal
    joint axis): p -> c + k (p - c_cora), k = reach / CoRA''s reach (the farthest the tool point gets
    from c within the joint limits); the obstacle''s radius and length times k; see docs/SURVEY.md'
  forward_distance_m: 0.192672
  start_positions_m:
  - - 0.192672
    - -0.256896
    - 0.093274
  - - 0.192672
    - -0.256896
    - 0.221722
  - - 0.192672
    - 0.0
    - 0.093274
  - - 0.192672
    - 0.0
    - 0.221722
  - - 0.192672
    - 0.256896
    - 0.093274
  - - 0.192672
    - 0.256896
    - 0.221722
  target_x_m:
  - 0.385344
  - 0.449567
  target_y_m:
  - -0.385344
  - -0.256896
  - -0.128448
  - 0.0
  - 0.128448
  - 0.256896
  - 0.385344
  target_z_m:
  - 0.125386
  - 0.253834
  obstacle_radius_m: 0.02569
  obstacle_length_m: 0.192672
  table_z_m: -0.003062
forward_distance_m: 0.192672
forward_distance_reason: CoRA's 0.30 m times k (the whole design is scaled; not chosen by any success
  rate). The postures found there are checked with the exact referee (min_clearance_m below).
ik:
  objective: 'maximise min_j margin_j + W_APPROACH * (approach . x) + W_GRASP * (grasp . z) over the 7
    joints (margin_j: distance of joint j to its nearer limit)'
  W_APPROACH: 0.3
  W_GRASP: 0.1
  arm:
    approach_axis_in_tool:
    - 0.0
    - 0.0
    - 1.0
    shoulder: link2
    elbow: link4
    wrist: link6
    trunk_joint: joint1
  constraints:
    tool_point: at the start position
    approach_max_off_forward_deg: 80.0
    grasp_axis_max_tilt_deg: 30.0
    upper_arm_min_below_horizontal_deg: 15.0
    elbow_min_bend_deg: 30.0
    forearm: not pointing backward (forearm . x >= 0)
    elbow_and_wrist_min_height_above_table_m: 0.057802
    trunk_max_turn_deg: 90.0
    hand_max_off_arm_front_deg: 90.0
    self_distance_min_m: 0.02
    self_pairs:
    - link1 / link3
    - link1 / link4
    - link1 / link7
    - link2 / link6
    - link2 / link7
    - link3 / link5
    - link3 / link6
    - link3 / link7
    - link4 / link6
    - link4 / link7
    - link5 / link7
    obstacle_clearance_min_m: 0.01
  solver: scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and t in [-1.0,
    2.0]; 40 restarts from numpy default_rng(2011) uniform in the middle 90 % of each joint's range, each
    first brought to the start position by scipy.optimize.least_squares; best feasible optimum kept
starts:
- index: 0
  name: right-low
  q_rad:
  - -1.180466913618165
  - 0.7196774279919037
  - -0.07568287644557126
  - 0.8709858713494423
  - 1.0660295122359154
  - 2.07862678224035
  - -3.034611923150704
  tool_position_m:
  - 0.192672
  - -0.256896
  - 0.093274
  achieved_tool_position_m:
  - 0.192672
  - -0.256896
  - 0.093274
  tool_position_error_m: 4.2802121446242756e-15
  min_joint_margin_rad: 1.062966
  min_joint_margin_joints:
  - joint4
  - joint6
  joint_margins_rad:
  - 5.1027
  - 1.3747
  - 6.2075
  - 1.063
  - 5.2172
  - 1.063
  - 3.2486
  approach_axis:
  - 0.5806
  - 0.7213
  - 0.3777
  approach_off_forward_deg: 54.51
  grasp_axis:
  - -0.2453
  - -0.2874
  - 0.9259
  grasp_axis_tilt_deg: 22.2
  upper_arm_below_horizontal_deg: -38.63
  hand_off_torso_front_deg: 14.51
  elbow_bend_deg: 107.19
  min_clearance_m: 0.01129
  min_clearance_link: link7
  min_clearance_case: t3-o2
  min_clearance_per_target_m:
  - 0.03095
  - 0.02027
  - 0.02219
  - 0.01129
  - 0.05105
  - 0.04197
  - 0.09162
  - 0.08666
  - 0.10978
  - 0.08206
  - 0.0852
  - 0.06264
  - 0.07443
  - 0.06092
  - 0.05512
  - 0.04447
  - 0.04876
  - 0.03821
  - 0.0717
  - 0.06218
  - 0.10896
  - 0.10312
  - 0.12875
  - 0.10254
  - 0.10885
  - 0.08739
  - 0.1008
  - 0.08703
  restarts: 40
  feasible_optima: 10
- index: 1
  name: right-high
  q_rad:
  - 0.6435011087932724
  - -1.1003813563438654
  - 4.551421873370988
  - 0.7666386436561343
  - -3.0256775439109767
  - -0.289494386657432
  - -4.7320197945473765
  tool_position_m:
  - 0.192672
  - -0.256896
  - 0.221722
  achieved_tool_position_m:
  - 0.192672
  - -0.256896
  - 0.221722
  tool_position_error_m: 4.752220822673674e-13
  min_joint_margin_rad: 0.958619
  min_joint_margin_joints:
  - joint2
  - joint4
  joint_margins_rad:
  - 5.6397
  - 0.9586
  - 1.7318
  - 0.9586
  - 3.2575
  - 1.4035
  - 1.5512
  approach_axis:
  - 0.8935
  - 0.0952
  - -0.4388
  approach_off_forward_deg: 26.68
  grasp_axis:
  - 0.4363
  - 0.0465
  - 0.8986
  grasp_axis_tilt_deg: 26.03
  upper_arm_below_horizontal_deg: -24.89
  hand_off_torso_front_deg: 90.0
  elbow_bend_deg: 113.17
  min_clearance_m: 0.03035
  min_clearance_link: link7
  min_clearance_case: t2-o3
  min_clearance_per_target_m:
  - 0.0364
  - 0.04179
  - 0.03035
  - 0.0357
  - 0.0407
  - 0.04607
  - 0.0672
  - 0.07264
  - 0.10568
  - 0.11101
  - 0.14771
  - 0.14762
  - 0.13867
  - 0.13826
  - 0.06222
  - 0.06751
  - 0.0571
  - 0.06244
  - 0.06648
  - 0.07175
  - 0.09068
  - 0.0961
  - 0.1235
  - 0.12884
  - 0.1661
  - 0.17139
  - 0.16521
  - 0.16532
  restarts: 40
  feasible_optima: 7
- index: 2
  name: front-low
  q_rad:
  - 0.8625773159681184
  - -1.552671864283572
  - -2.310380000257493
  - 0.3143481357164253
  - -3.69786688298953
  - 0.2195298343522008
  - 1.4706571127451287
  tool_position_m:
  - 0.192672
  - 0.0
  - 0.093274
  achieved_tool_position_m:
  - 0.192672
  - -0.0
  - 0.093274
  tool_position_error_m: 3.0518206725773775e-10
  min_joint_margin_rad: 0.506328
  min_joint_margin_joints:
  - joint2
  - joint4
  joint_margins_rad:
  - 5.4206
  - 0.5063
  - 3.9728
  - 0.5063
  - 2.5853
  - 1.9125
  - 4.8125
  approach_axis:
  - 0.8906
  - 0.3782
  - -0.2527
  approach_off_forward_deg: 27.06
  grasp_axis:
  - 0.2326
  - 0.0988
  - 0.9675
  grasp_axis_tilt_deg: 14.64
  upper_arm_below_horizontal_deg: 5.8
  hand_off_torso_front_deg: 49.42
  elbow_bend_deg: 139.08
  min_clearance_m: 0.02487
  min_clearance_link: link7
  min_clearance_case: t7-o2
  min_clearance_per_target_m:
  - 0.04933
  - 0.03872
  - 0.03848
  - 0.029
  - 0.03699
  - 0.02635
  - 0.03598
  - 0.02487
  - 0.05684
  - 0.04616
  - 0.08518
  - 0.07436
  - 0.12319
  - 0.11242
  - 0.07431
  - 0.06373
  - 0.06546
  - 0.0554
  - 0.06278
  - 0.05222
  - 0.0622
  - 0.0514
  - 0.08199
  - 0.07129
  - 0.10695
  - 0.09632
  - 0.14229
  - 0.13162
  restarts: 40
  feasible_optima: 11
- index: 3
  name: front-high
  q_rad:
  - 0.7735316189401401
  - -1.6582221177620098
  - -1.8022444681655603
  - 0.20879788223799023
  - -3.4553946228954193
  - -0.04354294979102441
  - 1.6419457398923838
  tool_position_m:
  - 0.192672
  - 0.0
  - 0.221722
  achieved_tool_position_m:
  - 0.192672
  - -0.0
  - 0.221722
  tool_position_error_m: 4.711480845374705e-13
  min_joint_margin_rad: 0.400778
  min_joint_margin_joints:
  - joint2
  - joint4
  joint_margins_rad:
  - 5.5097
  - 0.4008
  - 4.4809
  - 0.4008
  - 2.8278
  - 1.6494
  - 4.6412
  approach_axis:
  - 0.817
  - 0.5755
  - 0.035
  approach_off_forward_deg: 35.21
  grasp_axis:
  - -0.0286
  - -0.0202
  - 0.9994
  grasp_axis_tilt_deg: 2.01
  upper_arm_below_horizontal_deg: 7.25
  hand_off_torso_front_deg: 44.32
  elbow_bend_deg: 145.13
  min_clearance_m: 0.02396
  min_clearance_link: link6
  min_clearance_case: t2-o0
  min_clearance_per_target_m:
  - 0.02949
  - 0.0345
  - 0.02396
  - 0.02804
  - 0.02864
  - 0.03382
  - 0.02685
  - 0.03244
  - 0.06118
  - 0.06654
  - 0.08919
  - 0.09458
  - 0.12837
  - 0.13377
  - 0.05487
  - 0.05998
  - 0.05016
  - 0.05472
  - 0.05376
  - 0.05901
  - 0.05259
  - 0.05803
  - 0.08073
  - 0.08616
  - 0.11139
  - 0.11676
  - 0.14643
  - 0.15177
  restarts: 40
  feasible_optima: 10
- index: 4
  name: left-low
  q_rad:
  - 1.0367094011576778
  - 0.7210269686951981
  - 0.25436219684594447
  - 0.7145403172645125
  - 4.7457748574508205
  - 2.2124700624827636
  - 3.3673457768785875
  tool_position_m:
  - 0.192672
  - 0.256896
  - 0.093274
  achieved_tool_position_m:
  - 0.192672
  - 0.256896
  - 0.093274
  tool_position_error_m: 4.377972288074498e-12
  min_joint_margin_rad: 0.90652
  min_joint_margin_joints:
  - joint4
  joint_margins_rad:
  - 5.2465
  - 1.3734
  - 6.0288
  - 0.9065
  - 1.5374
  - 0.9291
  - 2.9158
  approach_axis:
  - 0.8268
  - -0.3281
  - 0.4569
  approach_off_forward_deg: 34.23
  grasp_axis:
  - -0.4977
  - -0.048
  - 0.866
  grasp_axis_tilt_deg: 30.0
  upper_arm_below_horizontal_deg: -38.8
  hand_off_torso_front_deg: 6.27
  elbow_bend_deg: 116.15
  min_clearance_m: 0.02205
  min_clearance_link: link7
  min_clearance_case: t11-o8
  min_clearance_per_target_m:
  - 0.13714
  - 0.12938
  - 0.14825
  - 0.12707
  - 0.12459
  - 0.11227
  - 0.08192
  - 0.07251
  - 0.05034
  - 0.04249
  - 0.03146
  - 0.02205
  - 0.0355
  - 0.02416
  - 0.16408
  - 0.15463
  - 0.17383
  - 0.15134
  - 0.14061
  - 0.12475
  - 0.10244
  - 0.09392
  - 0.07453
  - 0.06881
  - 0.05823
  - 0.0492
  - 0.0618
  - 0.05104
  restarts: 40
  feasible_optima: 12
- index: 5
  name: left-high
  q_rad:
  - -0.643501108793204
  - -1.105894667032647
  - -4.511811693376373
  - 0.7611253329675015
  - 2.8981625466016996
  - -0.29468159216897166
  - 5.122018481548134
  tool_position_m:
  - 0.192672
  - 0.256896
  - 0.221722
  achieved_tool_position_m:
  - 0.192672
  - 0.256896
  - 0.221722
  tool_position_error_m: 1.5654838100999658e-11
  min_joint_margin_rad: 0.953105
  min_joint_margin_joints:
  - joint2
  - joint4
  joint_margins_rad:
  - 5.6397
  - 0.9531
  - 1.7714
  - 0.9531
  - 3.385
  - 1.3983
  - 1.1612
  approach_axis:
  - 0.9029
  - -0.1013
  - -0.4177
  approach_off_forward_deg: 25.45
  grasp_axis:
  - 0.3792
  - -0.2695
  - 0.8852
  grasp_axis_tilt_deg: 27.73
  upper_arm_below_horizontal_deg: -24.2
  hand_off_torso_front_deg: 90.0
  elbow_bend_deg: 113.48
  min_clearance_m: 0.03112
  min_clearance_link: link7
  min_clearance_case: t10-o3
  min_clearance_per_target_m:
  - 0.11995
  - 0.11838
  - 0.10937
  - 0.10917
  - 0.11468
  - 0.11797
  - 0.07165
  - 0.07692
  - 0.04126
  - 0.0466
  - 0.03112
  - 0.03646
  - 0.0345
  - 0.04003
  - 0.14568
  - 0.14443
  - 0.13593
  - 0.13623
  - 0.13059
  - 0.1359
  - 0.09233
  - 0.09763
  - 0.06712
  - 0.07243
  - 0.05782
  - 0.06317
  - 0.06129
  - 0.06665
  restarts: 40
  feasible_optima: 17
