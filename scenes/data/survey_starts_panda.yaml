# The six initial configurations of the systematic survey on panda (scenes/survey/),
# in the design scaled to its reach (the design block). Found by inverse kinematics, see
# scenes/survey/starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts --robot panda
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: panda
generated: '2026-12-17T00:20:41Z'
regenerate: python -m scenes.survey --regenerate-starts --robot panda
design:
  shoulder_m:
  - 0.0
  - 0.0
  - 0.333
  reach_m: 0.9474
  scale: 0.788055
  rule: 'CoRA''s design mapped about the shoulder point c (the base axis at the height of the first horizontal
    joint axis): p -> c + k (p - c_cora), k = reach / CoRA''s reach (the farthest the tool point gets
    from c within the joint limits); the obstacle''s radius and length times k; see docs/SURVEY.md'
  forward_distance_m: 0.236417
  start_positions_m:
  - - 0.236417
    - -0.315222
    - 0.119831
  - - 0.236417
    - -0.315222
    - 0.277442
  - - 0.236417
    - 0.0
    - 0.119831
  - - 0.236417
    - 0.0
    - 0.277442
  - - 0.236417
    - 0.315222
    - 0.119831
  - - 0.236417
    - 0.315222
    - 0.277442
  target_x_m:
  - 0.472833
  - 0.551639
  target_y_m:
  - -0.472833
  - -0.315222
  - -0.157611
  - 0.0
  - 0.157611
  - 0.315222
  - 0.472833
  target_z_m:
  - 0.159234
  - 0.316845
  obstacle_radius_m: 0.031522
  obstacle_length_m: 0.236417
  table_z_m: 0.001623
forward_distance_m: 0.236417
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
    shoulder: panda_link2
    elbow: panda_link4
    wrist: panda_link6
    trunk_joint: panda_joint1
  constraints:
    tool_point: at the start position
    approach_max_off_forward_deg: 80.0
    grasp_axis_max_tilt_deg: not bounded (ARMS)
    upper_arm_min_below_horizontal_deg: not bounded (ARMS)
    elbow_min_bend_deg: 30.0
    forearm: not bounded (ARMS)
    elbow_and_wrist_min_height_above_table_m: 0.070925
    trunk_max_turn_deg: 90.0
    hand_max_off_arm_front_deg: 90.0
    self_distance_min_m: 0.02
    self_pairs:
    - panda_link1 / panda_link3
    - panda_link1 / panda_link4
    - panda_link1 / panda_link5
    - panda_link1 / panda_link6
    - panda_link1 / panda_link7
    - panda_link1 / panda_hand
    - panda_link1 / panda_leftfinger
    - panda_link1 / panda_rightfinger
    - panda_link2 / panda_link4
    - panda_link2 / panda_link5
    - panda_link2 / panda_link6
    - panda_link2 / panda_link7
    - panda_link2 / panda_hand
    - panda_link2 / panda_leftfinger
    - panda_link2 / panda_rightfinger
    - panda_link3 / panda_link5
    - panda_link3 / panda_link6
    - panda_link3 / panda_link7
    - panda_link3 / panda_hand
    - panda_link3 / panda_leftfinger
    - panda_link3 / panda_rightfinger
    - panda_link4 / panda_link6
    - panda_link4 / panda_link7
    - panda_link4 / panda_hand
    - panda_link4 / panda_leftfinger
    - panda_link4 / panda_rightfinger
    - panda_link5 / panda_hand
    - panda_link5 / panda_leftfinger
    - panda_link5 / panda_rightfinger
    obstacle_clearance_min_m: 0.01
    obstacle_clearance_in_optimiser: the exact referee's where the capsules come near (the capsule bound
      where it reads contact)
  solver: scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and t in [-1.0,
    2.0]; 6 restarts from numpy default_rng(2011) uniform in the middle 90 % of each joint's range, each
    first brought to the start position by scipy.optimize.least_squares; best feasible optimum kept
starts:
- index: 0
  name: right-low
  q_rad:
  - -1.5306658115062062
  - 0.8491939043290404
  - 0.04124510017583271
  - -2.160790424494841
  - 1.1528589927289734
  - 1.1068797987765264
  - -1.9931941560682243
  tool_position_m:
  - 0.236417
  - -0.315222
  - 0.119831
  achieved_tool_position_m:
  - 0.236417
  - -0.315222
  - 0.119831
  tool_position_error_m: 2.7755575615628914e-17
  min_joint_margin_rad: 0.904106
  min_joint_margin_joints:
  - panda_joint7
  joint_margins_rad:
  - 1.3666
  - 0.9136
  - 2.8561
  - 0.911
  - 1.7444
  - 1.1244
  - 0.9041
  approach_axis:
  - 0.7747
  - 0.472
  - 0.4209
  approach_off_forward_deg: 39.23
  grasp_axis:
  - -0.2395
  - -0.397
  - 0.886
  grasp_axis_tilt_deg: 27.62
  upper_arm_below_horizontal_deg: -26.72
  hand_off_torso_front_deg: 34.57
  elbow_bend_deg: 97.05
  min_clearance_m: 0.01
  min_clearance_link: panda_leftfinger
  min_clearance_case: t3-o2
  min_clearance_per_target_m:
  - 0.02284
  - 0.01654
  - 0.02416
  - 0.01
  - 0.07024
  - 0.05662
  - 0.10293
  - 0.08946
  - 0.14971
  - 0.13662
  - 0.12518
  - 0.11962
  - 0.10954
  - 0.10249
  - 0.05551
  - 0.04734
  - 0.05526
  - 0.04205
  - 0.09233
  - 0.07909
  - 0.13146
  - 0.11809
  - 0.17188
  - 0.15882
  - 0.15586
  - 0.14878
  - 0.14262
  - 0.13466
  restarts: 6
  feasible_optima: 3
- index: 1
  name: right-high
  q_rad:
  - -0.17185161234852858
  - 0.6709840466426039
  - -1.3664245977292913
  - -2.275498001581816
  - 1.2391596478835558
  - 0.7790230384931397
  - -1.6892488360347924
  tool_position_m:
  - 0.236417
  - -0.315222
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - -0.315222
  - 0.277442
  tool_position_error_m: 4.2514113427327475e-11
  min_joint_margin_rad: 0.796302
  min_joint_margin_joints:
  - panda_joint4
  - panda_joint6
  joint_margins_rad:
  - 2.7254
  - 1.0918
  - 1.5309
  - 0.7963
  - 1.6581
  - 0.7965
  - 1.2081
  approach_axis:
  - 0.7081
  - 0.7
  - -0.0928
  approach_off_forward_deg: 44.92
  grasp_axis:
  - 0.3175
  - -0.1983
  - 0.9273
  grasp_axis_tilt_deg: 21.99
  upper_arm_below_horizontal_deg: -46.55
  hand_off_torso_front_deg: 43.28
  elbow_bend_deg: 103.62
  min_clearance_m: 0.01004
  min_clearance_link: panda_hand
  min_clearance_case: t0-o0
  min_clearance_per_target_m:
  - 0.01004
  - 0.0158
  - 0.01415
  - 0.02102
  - 0.06142
  - 0.06818
  - 0.10426
  - 0.0501
  - 0.0907
  - 0.02708
  - 0.08324
  - 0.02565
  - 0.0896
  - 0.04773
  - 0.04121
  - 0.04766
  - 0.04582
  - 0.05248
  - 0.08206
  - 0.08877
  - 0.1186
  - 0.06345
  - 0.10156
  - 0.04193
  - 0.10079
  - 0.04717
  - 0.11267
  - 0.07288
  restarts: 6
  feasible_optima: 3
- index: 2
  name: front-low
  q_rad:
  - 1.0350838141544547
  - 0.9091205676859607
  - -0.1428771203805059
  - -2.4702164514109475
  - -0.8203731528766267
  - 1.2067570953155717
  - 2.2957164514109447
  tool_position_m:
  - 0.236417
  - 0.0
  - 0.119831
  achieved_tool_position_m:
  - 0.236417
  - 0.0
  - 0.119831
  tool_position_error_m: 2.387624894196368e-16
  min_joint_margin_rad: 0.601584
  min_joint_margin_joints:
  - panda_joint4
  - panda_joint7
  joint_margins_rad:
  - 1.8622
  - 0.8537
  - 2.7544
  - 0.6016
  - 2.0769
  - 1.2243
  - 0.6016
  approach_axis:
  - 0.192
  - -0.801
  - 0.5671
  approach_off_forward_deg: 78.93
  grasp_axis:
  - 0.9808
  - 0.1357
  - -0.1403
  grasp_axis_tilt_deg: 98.07
  upper_arm_below_horizontal_deg: -23.41
  hand_off_torso_front_deg: 59.31
  elbow_bend_deg: 114.78
  min_clearance_m: 0.01
  min_clearance_link: panda_link6
  min_clearance_case: t13-o7
  min_clearance_per_target_m:
  - 0.14742
  - 0.14282
  - 0.0945
  - 0.08963
  - 0.05522
  - 0.04946
  - 0.05154
  - 0.0382
  - 0.03109
  - 0.0252
  - 0.02649
  - 0.01671
  - 0.01016
  - 0.01
  - 0.1657
  - 0.16117
  - 0.11853
  - 0.1138
  - 0.08723
  - 0.0809
  - 0.08418
  - 0.07117
  - 0.06273
  - 0.05763
  - 0.0574
  - 0.04881
  - 0.04336
  - 0.03542
  restarts: 6
  feasible_optima: 2
- index: 3
  name: front-high
  q_rad:
  - 1.3809398315665862
  - 1.1009726906478736
  - -0.4946686890862157
  - -2.697738022062066
  - -0.9160714913237162
  - 0.8461911503611843
  - -1.3530293257695332
  tool_position_m:
  - 0.236417
  - 0.0
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - -0.0
  - 0.277442
  tool_position_error_m: 7.28583859910259e-17
  min_joint_margin_rad: 0.374062
  min_joint_margin_joints:
  - panda_joint4
  joint_margins_rad:
  - 1.5164
  - 0.6618
  - 2.4026
  - 0.3741
  - 1.9812
  - 0.8637
  - 1.5443
  approach_axis:
  - 0.18
  - -0.0814
  - 0.9803
  approach_off_forward_deg: 79.63
  grasp_axis:
  - -0.9418
  - 0.2735
  - 0.1956
  grasp_axis_tilt_deg: 78.72
  upper_arm_below_horizontal_deg: -13.88
  hand_off_torso_front_deg: 79.12
  elbow_bend_deg: 127.81
  min_clearance_m: 0.01
  min_clearance_link: panda_hand
  min_clearance_case: t8-o6
  min_clearance_per_target_m:
  - 0.1036
  - 0.11025
  - 0.06632
  - 0.07289
  - 0.05206
  - 0.06095
  - 0.03479
  - 0.04352
  - 0.01
  - 0.01627
  - 0.02627
  - 0.03278
  - 0.05393
  - 0.0567
  - 0.12881
  - 0.13549
  - 0.09809
  - 0.10468
  - 0.08462
  - 0.09423
  - 0.06677
  - 0.07352
  - 0.04227
  - 0.04873
  - 0.05322
  - 0.05985
  - 0.08403
  - 0.08747
  restarts: 6
  feasible_optima: 5
- index: 4
  name: left-low
  q_rad:
  - 1.251584748661805
  - 0.7684684072533929
  - 0.17240792987183617
  - -2.0774684072533947
  - -1.0303600149150414
  - 1.111993722585849
  - -1.9029684072533934
  tool_position_m:
  - 0.236417
  - 0.315222
  - 0.119831
  achieved_tool_position_m:
  - 0.236417
  - 0.315222
  - 0.119831
  tool_position_error_m: 5.0987742193777795e-14
  min_joint_margin_rad: 0.994332
  min_joint_margin_joints:
  - panda_joint2
  - panda_joint4
  - panda_joint7
  joint_margins_rad:
  - 1.6457
  - 0.9943
  - 2.7249
  - 0.9943
  - 1.8669
  - 1.1295
  - 0.9943
  approach_axis:
  - 0.6715
  - -0.7159
  - 0.1913
  approach_off_forward_deg: 47.82
  grasp_axis:
  - -0.546
  - -0.3035
  - 0.7808
  grasp_axis_tilt_deg: 38.66
  upper_arm_below_horizontal_deg: -31.51
  hand_off_torso_front_deg: 18.58
  elbow_bend_deg: 92.27
  min_clearance_m: 0.01
  min_clearance_link: panda_hand
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.11111
  - 0.10536
  - 0.13284
  - 0.12821
  - 0.15762
  - 0.14805
  - 0.10823
  - 0.0992
  - 0.06987
  - 0.05634
  - 0.02589
  - 0.01205
  - 0.02282
  - 0.01
  - 0.14395
  - 0.13685
  - 0.16229
  - 0.15619
  - 0.17916
  - 0.17031
  - 0.13514
  - 0.12715
  - 0.09193
  - 0.07842
  - 0.05783
  - 0.04461
  - 0.055
  - 0.04147
  restarts: 6
  feasible_optima: 5
- index: 5
  name: left-high
  q_rad:
  - 1.4326925448661652
  - 0.39354289863994574
  - -0.11961614194691803
  - -2.0307021524255298
  - -0.7192827699439348
  - 1.0386118448600143
  - -1.8080805760779965
  tool_position_m:
  - 0.236417
  - 0.315222
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - 0.315222
  - 0.277442
  tool_position_error_m: 1.8410966031475738e-16
  min_joint_margin_rad: 1.041098
  min_joint_margin_joints:
  - panda_joint4
  joint_margins_rad:
  - 1.4646
  - 1.3693
  - 2.7777
  - 1.0411
  - 2.178
  - 1.0561
  - 1.0892
  approach_axis:
  - 0.3494
  - -0.9367
  - -0.0198
  approach_off_forward_deg: 69.55
  grasp_axis:
  - -0.8024
  - -0.3101
  - 0.5099
  grasp_axis_tilt_deg: 59.34
  upper_arm_below_horizontal_deg: -52.89
  hand_off_torso_front_deg: 28.96
  elbow_bend_deg: 89.59
  min_clearance_m: 0.01007
  min_clearance_link: panda_hand
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.10967
  - 0.1089
  - 0.12548
  - 0.12577
  - 0.15857
  - 0.15954
  - 0.10305
  - 0.10938
  - 0.0478
  - 0.05431
  - 0.02017
  - 0.02673
  - 0.0147
  - 0.01007
  - 0.14315
  - 0.14205
  - 0.15678
  - 0.15645
  - 0.17904
  - 0.18427
  - 0.12099
  - 0.12697
  - 0.07433
  - 0.08065
  - 0.05298
  - 0.05824
  - 0.04687
  - 0.0433
  restarts: 6
  feasible_optima: 3
