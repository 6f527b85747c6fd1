# The six initial configurations of the systematic survey (scenes/survey/).
# Found by inverse kinematics, see scenes/survey/starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: cora
generated: '2026-12-15T10:37:26Z'
regenerate: python -m scenes.survey --regenerate-starts
forward_distance_m: 0.3
forward_distance_reason: The obstacle grid of a pair (p0, g) reaches |g - p0|/12 to either side of the
  midpoint, so its first layer is only (5/12)|g - p0| from the start, and the hand is a 0.06 m-radius
  cylinder ending at the tool point. 0.30 m is the largest forward distance on a 0.05 m grid at which
  the tool point, taken as a ball of the hand's radius, touches none of the 27 obstacles of any (start,
  target) pair, at the start nor (the grid being point symmetric about the midpoint) at the target; see
  tool_ball_contacts. The postures found there are then checked with the exact referee (min_clearance_m
  below). Not chosen by any success rate.
tool_ball_contacts:
- forward_distance_m: 0.25
  touching_at_start: 0
  touching_at_target: 0
  touching_cases: 0
  min_ball_clearance_m: 0.025
- forward_distance_m: 0.3
  touching_at_start: 0
  touching_at_target: 0
  touching_cases: 0
  min_ball_clearance_m: 0.00417
- forward_distance_m: 0.35
  touching_at_start: 24
  touching_at_target: 24
  touching_cases: 48
  min_ball_clearance_m: -0.01667
- forward_distance_m: 0.4
  touching_at_start: 156
  touching_at_target: 156
  touching_cases: 300
  min_ball_clearance_m: -0.0375
- forward_distance_m: 0.45
  touching_at_start: 381
  touching_at_target: 381
  touching_cases: 468
  min_ball_clearance_m: -0.05833
ik:
  objective: 'maximise min_j margin_j + W_APPROACH * (approach . x) + W_GRASP * (grasp . z) over the 8
    joints (margin_j: distance of joint j to its nearer limit, rad)'
  W_APPROACH: 0.3
  W_GRASP: 0.1
  constraints:
    tool_point: at the start position
    approach_max_off_forward_deg: 80.0
    grasp_axis_max_tilt_deg: 30.0
    upper_arm_min_below_horizontal_deg: 15.0
    elbow_min_bend_deg: 30.0
    forearm: not pointing backward (forearm . x >= 0)
    elbow_and_wrist_min_height_m: 0.09
    trunk_max_turn_deg: 90.0
    hand_max_off_torso_front_deg: 90.0
    self_distance_min_m: 0.02
    obstacle_clearance_min_m: 0.01
  solver: scipy.optimize.minimize SLSQP with t <= margin_j, bounded to the joint ranges and t in [-1.0,
    2.0]; 40 restarts from numpy default_rng(2011) uniform in 0.9 x the limits, each first brought to
    the start position by scipy.optimize.least_squares; best feasible optimum kept
starts:
- index: 0
  name: right-low
  q_rad:
  - -1.131680701761802
  - -0.612245759544477
  - 1.0409351422630568
  - 0.07188575517640887
  - 1.040935142263058
  - 0.0658493636218823
  - 1.040935142263055
  - -0.6128764868929397
  tool_position_m:
  - 0.3
  - -0.4
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - -0.4
  - 0.15
  tool_position_error_m: 1.2109732844551744e-10
  min_joint_margin_rad: 0.529861
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  - wrist_pivot
  joint_margins_rad:
  - 2.0099
  - 2.5293
  - 0.5299
  - 3.0697
  - 0.5299
  - 3.0757
  - 0.5299
  - 2.5287
  approach_axis:
  - 0.9334
  - 0.3478
  - 0.0881
  approach_off_forward_deg: 21.03
  grasp_axis:
  - -0.0825
  - -0.0308
  - 0.9961
  grasp_axis_tilt_deg: 5.05
  upper_arm_below_horizontal_deg: 29.73
  hand_off_torso_front_deg: 11.71
  elbow_bend_deg: 59.64
  min_clearance_m: 0.04071
  min_clearance_link: hand_link
  min_clearance_case: t1-o2
  min_clearance_per_target_m:
  - 0.05745
  - 0.04071
  - 0.06269
  - 0.04504
  - 0.0929
  - 0.07624
  - 0.13163
  - 0.11486
  - 0.19458
  - 0.17861
  - 0.23965
  - 0.23338
  - 0.22246
  - 0.21408
  - 0.09817
  - 0.0815
  - 0.10234
  - 0.08521
  - 0.13398
  - 0.11881
  - 0.16622
  - 0.14976
  - 0.22117
  - 0.20542
  - 0.27975
  - 0.27142
  - 0.26448
  - 0.25471
  restarts: 40
  feasible_optima: 20
- index: 1
  name: right-high
  q_rad:
  - -1.2259157451854867
  - -0.29383190306374507
  - 1.1054010409899215
  - 0.15230185436337376
  - 1.1054010409899186
  - -0.04212392167865431
  - 1.1054010409899186
  - -0.18182139258203137
  tool_position_m:
  - 0.3
  - -0.4
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - -0.4
  - 0.35
  tool_position_error_m: 5.117355688502065e-12
  min_joint_margin_rad: 0.465395
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  - wrist_pivot
  joint_margins_rad:
  - 1.9157
  - 2.8478
  - 0.4654
  - 2.9893
  - 0.4654
  - 3.0995
  - 0.4654
  - 2.9598
  approach_axis:
  - 0.8749
  - 0.4661
  - 0.1315
  approach_off_forward_deg: 28.97
  grasp_axis:
  - -0.116
  - -0.0618
  - 0.9913
  grasp_axis_tilt_deg: 7.55
  upper_arm_below_horizontal_deg: 15.0
  hand_off_torso_front_deg: 17.11
  elbow_bend_deg: 63.33
  min_clearance_m: 0.04488
  min_clearance_link: hand_link
  min_clearance_case: t0-o0
  min_clearance_per_target_m:
  - 0.04488
  - 0.05312
  - 0.046
  - 0.0547
  - 0.08792
  - 0.09628
  - 0.12959
  - 0.13799
  - 0.19189
  - 0.20016
  - 0.23688
  - 0.23965
  - 0.21855
  - 0.22246
  - 0.08482
  - 0.09309
  - 0.08592
  - 0.09443
  - 0.12591
  - 0.13424
  - 0.16417
  - 0.17253
  - 0.21894
  - 0.22722
  - 0.27594
  - 0.27975
  - 0.25987
  - 0.26448
  restarts: 40
  feasible_optima: 12
- index: 2
  name: front-low
  q_rad:
  - -0.9356299828677567
  - -0.7658676246947391
  - 1.291280873921255
  - -1.5259692713855994e-06
  - 1.2912808739212491
  - -0.2403752485836954
  - 1.0733235411920914
  - -0.5487554758422982
  tool_position_m:
  - 0.3
  - 0.0
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - -0.0
  - 0.15
  tool_position_error_m: 2.285785585033447e-10
  min_joint_margin_rad: 0.279515
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 2.206
  - 2.3757
  - 0.2795
  - 3.1416
  - 0.2795
  - 2.9012
  - 0.4975
  - 2.5928
  approach_axis:
  - 0.4028
  - 0.8983
  - 0.1753
  approach_off_forward_deg: 66.25
  grasp_axis:
  - -0.0717
  - -0.16
  - 0.9845
  grasp_axis_tilt_deg: 10.1
  upper_arm_below_horizontal_deg: 41.78
  hand_off_torso_front_deg: 53.61
  elbow_bend_deg: 73.98
  min_clearance_m: 0.01
  min_clearance_link: hand_link
  min_clearance_case: t7-o2
  min_clearance_per_target_m:
  - 0.07763
  - 0.07098
  - 0.05832
  - 0.04319
  - 0.03902
  - 0.02155
  - 0.02594
  - 0.01
  - 0.07406
  - 0.05683
  - 0.14745
  - 0.13271
  - 0.22469
  - 0.21486
  - 0.11877
  - 0.1102
  - 0.09953
  - 0.08431
  - 0.08043
  - 0.06356
  - 0.06803
  - 0.05221
  - 0.10346
  - 0.08671
  - 0.16804
  - 0.15256
  - 0.24246
  - 0.22934
  restarts: 40
  feasible_optima: 20
- index: 3
  name: front-high
  q_rad:
  - -0.8428437353494521
  - -0.5701395885706307
  - 1.3540394323753862
  - -1.521256728069055e-06
  - 1.3540394323753853
  - 0.15055272740001233
  - 1.2308486393852798
  - -0.5028103879587289
  tool_position_m:
  - 0.3
  - 0.0
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - -0.0
  - 0.35
  tool_position_error_m: 1.1267132044233953e-10
  min_joint_margin_rad: 0.216757
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 2.2987
  - 2.5715
  - 0.2168
  - 3.1416
  - 0.2168
  - 2.991
  - 0.3399
  - 2.6388
  approach_axis:
  - 0.1736
  - 0.8484
  - 0.5
  approach_off_forward_deg: 80.0
  grasp_axis:
  - -0.1003
  - -0.4898
  - 0.866
  grasp_axis_tilt_deg: 30.0
  upper_arm_below_horizontal_deg: 31.81
  hand_off_torso_front_deg: 48.29
  elbow_bend_deg: 77.58
  min_clearance_m: 0.01399
  min_clearance_link: hand_link
  min_clearance_case: t6-o3
  min_clearance_per_target_m:
  - 0.01981
  - 0.02969
  - 0.01767
  - 0.02529
  - 0.01534
  - 0.02389
  - 0.01399
  - 0.02226
  - 0.05049
  - 0.05877
  - 0.11906
  - 0.12727
  - 0.19477
  - 0.20309
  - 0.06133
  - 0.07183
  - 0.0594
  - 0.06772
  - 0.05774
  - 0.06626
  - 0.05544
  - 0.06375
  - 0.08375
  - 0.09191
  - 0.14252
  - 0.15072
  - 0.2132
  - 0.22151
  restarts: 40
  feasible_optima: 13
- index: 4
  name: left-low
  q_rad:
  - 0.24913645673834547
  - 1.8967561418221042
  - -1.4943666690442077
  - -2.930800278211809
  - 1.4943666690441535
  - 1.3635109497828046
  - 0.4897549471507875
  - -2.6204625407972797
  tool_position_m:
  - 0.3
  - 0.4
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - 0.4
  - 0.15
  tool_position_error_m: 1.3662404552314429e-12
  min_joint_margin_rad: 0.07643
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 2.8925
  - 1.2448
  - 0.0764
  - 0.2108
  - 0.0764
  - 1.7781
  - 1.081
  - 0.5211
  approach_axis:
  - 0.4028
  - 0.8983
  - 0.1753
  approach_off_forward_deg: 66.25
  grasp_axis:
  - -0.0717
  - -0.16
  - 0.9845
  grasp_axis_tilt_deg: 10.1
  upper_arm_below_horizontal_deg: 70.84
  hand_off_torso_front_deg: 38.86
  elbow_bend_deg: 85.62
  min_clearance_m: 0.01
  min_clearance_link: hand_link
  min_clearance_case: t11-o2
  min_clearance_per_target_m:
  - 0.07844
  - 0.07721
  - 0.0946
  - 0.09372
  - 0.07763
  - 0.07098
  - 0.05832
  - 0.04319
  - 0.03902
  - 0.02155
  - 0.02594
  - 0.01
  - 0.07406
  - 0.05683
  - 0.11981
  - 0.11899
  - 0.13588
  - 0.13552
  - 0.11877
  - 0.1102
  - 0.09953
  - 0.08431
  - 0.08043
  - 0.06356
  - 0.06803
  - 0.05221
  - 0.10346
  - 0.08671
  restarts: 40
  feasible_optima: 6
- index: 5
  name: left-high
  q_rad:
  - 0.16942387512670729
  - 2.198510159319808
  - -1.5491397736031844
  - -2.963959072239248
  - 1.5491397736031844
  - 1.0713100525080295
  - 0.5115354722617957
  - -2.094966440339945
  tool_position_m:
  - 0.3
  - 0.4
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - 0.4
  - 0.35
  tool_position_error_m: 4.312158038463616e-11
  min_joint_margin_rad: 0.021657
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 2.9722
  - 0.9431
  - 0.0217
  - 0.1776
  - 0.0217
  - 2.0703
  - 1.0593
  - 1.0466
  approach_axis:
  - 0.2127
  - 0.8395
  - 0.5
  approach_off_forward_deg: 77.72
  grasp_axis:
  - -0.1228
  - -0.4847
  - 0.866
  grasp_axis_tilt_deg: 30.0
  upper_arm_below_horizontal_deg: 54.02
  hand_off_torso_front_deg: 43.42
  elbow_bend_deg: 88.76
  min_clearance_m: 0.01
  min_clearance_link: forearm_roll_link
  min_clearance_case: t0-o0
  min_clearance_per_target_m:
  - 0.01
  - 0.01555
  - 0.02571
  - 0.03246
  - 0.03103
  - 0.0408
  - 0.02505
  - 0.03266
  - 0.019
  - 0.0276
  - 0.01472
  - 0.02297
  - 0.05181
  - 0.0601
  - 0.05067
  - 0.05757
  - 0.06626
  - 0.07454
  - 0.07254
  - 0.08299
  - 0.06679
  - 0.07495
  - 0.06141
  - 0.06994
  - 0.05608
  - 0.06437
  - 0.08487
  - 0.09304
  restarts: 40
  feasible_optima: 6
