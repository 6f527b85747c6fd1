# The six initial configurations of the systematic survey on panda (scenes/survey/),
# in the design scaled to its reach (the design block). Found by inverse kinematics, see
# scenes/survey/starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts --robot panda
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: panda
generated: '2026-12-17T02:34:55Z'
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
    last_joint_half_turn: 'panda_joint7 at or above 0.0 rad: where the restarts'' best optimum has it
      below, its half turn (joint 7 + pi: the same tool point, the same hand, the grasp axis reversed:
      the same line), moved to the nearest posture that meets every row (half_turn_twin); half_turn_of_q_rad
      is the optimum before. The grasp_axis and its tilt below are the tool frame''s x, so a twin''s tilt
      reads 180 deg minus the line''s'
  solver: scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and t in [-1.0,
    2.0]; 6 restarts from numpy default_rng(2011) uniform in the middle 90 % of each joint's range, each
    first brought to the start position by scipy.optimize.least_squares; best feasible optimum kept; then
    the half turn of the last joint (last_joint_half_turn)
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
  - 1.1483984975215689
  tool_position_m:
  - 0.236417
  - -0.315222
  - 0.119831
  achieved_tool_position_m:
  - 0.236417
  - -0.315222
  - 0.119831
  tool_position_error_m: 2.7755575615628914e-17
  min_joint_margin_rad: 0.91101
  min_joint_margin_joints:
  - panda_joint4
  joint_margins_rad:
  - 1.3666
  - 0.9136
  - 2.8561
  - 0.911
  - 1.7444
  - 1.1244
  - 1.7489
  approach_axis:
  - 0.7747
  - 0.472
  - 0.4209
  approach_off_forward_deg: 39.23
  grasp_axis:
  - 0.2395
  - 0.397
  - -0.886
  grasp_axis_tilt_deg: 152.38
  upper_arm_below_horizontal_deg: -26.72
  hand_off_torso_front_deg: 34.57
  elbow_bend_deg: 97.05
  min_clearance_m: 0.01
  min_clearance_link: panda_rightfinger
  min_clearance_case: t3-o2
  min_clearance_per_target_m:
  - 0.02289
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
  - 0.05554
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
  half_turn_of_q_rad:
  - -1.5306658115062062
  - 0.8491939043290404
  - 0.04124510017583271
  - -2.160790424494841
  - 1.1528589927289734
  - 1.1068797987765264
  - -1.9931941560682243
  restarts: 6
  feasible_optima: 3
- index: 1
  name: right-high
  q_rad:
  - -0.1718516125014699
  - 0.6709840464940612
  - -1.3664245975537284
  - -2.2754980016599085
  - 1.2391596479478584
  - 0.7790230385299324
  - 1.452343816735836
  tool_position_m:
  - 0.236417
  - -0.315222
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - -0.315222
  - 0.277442
  tool_position_error_m: 3.7854726273909284e-11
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
  - 1.445
  approach_axis:
  - 0.7081
  - 0.7
  - -0.0928
  approach_off_forward_deg: 44.92
  grasp_axis:
  - -0.3175
  - 0.1983
  - -0.9273
  grasp_axis_tilt_deg: 158.01
  upper_arm_below_horizontal_deg: -46.55
  hand_off_torso_front_deg: 43.28
  elbow_bend_deg: 103.62
  min_clearance_m: 0.01023
  min_clearance_link: panda_hand
  min_clearance_case: t0-o0
  min_clearance_per_target_m:
  - 0.01023
  - 0.01602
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
  - 0.04132
  - 0.04772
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
  half_turn_of_q_rad:
  - -0.17185161234852858
  - 0.6709840466426039
  - -1.3664245977292913
  - -2.275498001581816
  - 1.2391596478835558
  - 0.7790230384931397
  - -1.6892488360347924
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
  - 1.3822139034963243
  - 1.1011911257346998
  - -0.4936514260819314
  - -2.69970633915932
  - -0.9178513490726365
  - 0.8471442795030498
  - 1.7914678280655683
  tool_position_m:
  - 0.236417
  - 0.0
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - 0.0
  - 0.277442
  tool_position_error_m: 2.879368942808708e-13
  min_joint_margin_rad: 0.372094
  min_joint_margin_joints:
  - panda_joint4
  joint_margins_rad:
  - 1.5151
  - 0.6616
  - 2.4036
  - 0.3721
  - 1.9794
  - 0.8646
  - 1.1058
  approach_axis:
  - 0.1832
  - -0.0801
  - 0.9798
  approach_off_forward_deg: 79.44
  grasp_axis:
  - 0.9426
  - -0.2689
  - -0.1982
  grasp_axis_tilt_deg: 101.43
  upper_arm_below_horizontal_deg: -13.86
  hand_off_torso_front_deg: 79.2
  elbow_bend_deg: 127.92
  min_clearance_m: 0.01
  min_clearance_link: panda_hand
  min_clearance_case: t8-o6
  min_clearance_per_target_m:
  - 0.10403
  - 0.11067
  - 0.06688
  - 0.07349
  - 0.05388
  - 0.06067
  - 0.03271
  - 0.04387
  - 0.01
  - 0.01601
  - 0.02598
  - 0.03247
  - 0.05457
  - 0.05734
  - 0.1294
  - 0.13604
  - 0.0984
  - 0.10501
  - 0.08526
  - 0.09395
  - 0.06461
  - 0.07376
  - 0.04181
  - 0.04833
  - 0.0529
  - 0.05953
  - 0.08468
  - 0.08812
  half_turn_of_q_rad:
  - 1.3809398315665862
  - 1.1009726906478736
  - -0.4946686890862157
  - -2.697738022062066
  - -0.9160714913237162
  - 0.8461911503611843
  - -1.3530293257695332
  restarts: 6
  feasible_optima: 5
- index: 4
  name: left-low
  q_rad:
  - 1.2527260053332694
  - 0.7693956872659595
  - 0.1716615686883246
  - -2.077468373999671
  - -1.0312879668064325
  - 1.1108983252278442
  - 1.2392620495058284
  tool_position_m:
  - 0.236417
  - 0.315222
  - 0.119831
  achieved_tool_position_m:
  - 0.236417
  - 0.315222
  - 0.119831
  tool_position_error_m: 3.3150197982325185e-15
  min_joint_margin_rad: 0.993404
  min_joint_margin_joints:
  - panda_joint2
  - panda_joint4
  joint_margins_rad:
  - 1.6446
  - 0.9934
  - 2.7256
  - 0.9943
  - 1.866
  - 1.1284
  - 1.658
  approach_axis:
  - 0.6722
  - -0.7147
  - 0.1934
  approach_off_forward_deg: 47.76
  grasp_axis:
  - 0.5469
  - 0.3033
  - -0.7803
  grasp_axis_tilt_deg: 141.29
  upper_arm_below_horizontal_deg: -31.46
  hand_off_torso_front_deg: 18.65
  elbow_bend_deg: 92.27
  min_clearance_m: 0.01
  min_clearance_link: panda_hand
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.11109
  - 0.10533
  - 0.1328
  - 0.12816
  - 0.15751
  - 0.14794
  - 0.1081
  - 0.09908
  - 0.06996
  - 0.05644
  - 0.02599
  - 0.01215
  - 0.0228
  - 0.01
  - 0.14393
  - 0.13682
  - 0.16225
  - 0.15614
  - 0.17903
  - 0.17019
  - 0.13501
  - 0.12705
  - 0.09206
  - 0.07855
  - 0.05793
  - 0.0447
  - 0.05499
  - 0.04146
  half_turn_of_q_rad:
  - 1.251584748661805
  - 0.7684684072533929
  - 0.17240792987183617
  - -2.0774684072533947
  - -1.0303600149150414
  - 1.111993722585849
  - -1.9029684072533934
  restarts: 6
  feasible_optima: 5
- index: 5
  name: left-high
  q_rad:
  - 1.4352178260403115
  - 0.39362893701499585
  - -0.11939613815862998
  - -2.0340517975585297
  - -0.7251514846379777
  - 1.0387086662613871
  - 1.3399624888155182
  tool_position_m:
  - 0.236417
  - 0.315222
  - 0.277442
  achieved_tool_position_m:
  - 0.236417
  - 0.315222
  - 0.277442
  tool_position_error_m: 3.495023608834e-13
  min_joint_margin_rad: 1.037748
  min_joint_margin_joints:
  - panda_joint4
  joint_margins_rad:
  - 1.4621
  - 1.3692
  - 2.7779
  - 1.0377
  - 2.1721
  - 1.0562
  - 1.5573
  approach_axis:
  - 0.3561
  - -0.9343
  - -0.0148
  approach_off_forward_deg: 69.14
  grasp_axis:
  - 0.8047
  - 0.3146
  - -0.5035
  grasp_axis_tilt_deg: 120.23
  upper_arm_below_horizontal_deg: -52.88
  hand_off_torso_front_deg: 29.1
  elbow_bend_deg: 89.79
  min_clearance_m: 0.01
  min_clearance_link: panda_hand
  min_clearance_case: t13-o8
  min_clearance_per_target_m:
  - 0.10968
  - 0.10891
  - 0.12541
  - 0.1257
  - 0.15846
  - 0.15943
  - 0.10359
  - 0.10989
  - 0.04832
  - 0.05483
  - 0.02059
  - 0.02715
  - 0.01396
  - 0.01
  - 0.14315
  - 0.14206
  - 0.15674
  - 0.1564
  - 0.17959
  - 0.18478
  - 0.12155
  - 0.1275
  - 0.07484
  - 0.08114
  - 0.05339
  - 0.05903
  - 0.04677
  - 0.04339
  half_turn_of_q_rad:
  - 1.4326925448661652
  - 0.39354289863994574
  - -0.11961614194691803
  - -2.0307021524255298
  - -0.7192827699439348
  - 1.0386118448600143
  - -1.8080805760779965
  restarts: 6
  feasible_optima: 3
