# The six initial configurations of the systematic survey (scenes/survey.py).
# Found by inverse kinematics, see scenes/survey_starts.py; regenerate with
#   python -m scenes.survey --regenerate-starts
# min_clearance_m: exact referee (python-fcl) to the 27 obstacles of every target.
robot: cora
generated: '2026-12-14T04:55:56Z'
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
    self_distance_min_m: 0.02
    obstacle_clearance_min_m: 0.01
  solver: scipy.optimize.minimize SLSQP with t <= margin_j; 40 restarts from numpy default_rng(2011) uniform
    in 0.9 x the limits, each first brought to the start position by scipy.optimize.least_squares; best
    feasible optimum kept
starts:
- index: 0
  name: right-low
  q_rad:
  - -1.1316807142690302
  - 2.529347182297132
  - -1.0409351185593616
  - 0.0718861833094045
  - -1.0409351185593614
  - 0.06584799236914743
  - -1.040935118559362
  - 2.52871634431853
  tool_position_m:
  - 0.3
  - -0.4
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - -0.4
  - 0.15
  tool_position_error_m: 1.1895449285839455e-11
  min_joint_margin_rad: 0.529861
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  - wrist_pivot
  joint_margins_rad:
  - 2.0099
  - 0.6122
  - 0.5299
  - 3.0697
  - 0.5299
  - 3.0757
  - 0.5299
  - 0.6129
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
  feasible_optima: 19
- index: 1
  name: right-high
  q_rad:
  - -1.225915749567813
  - -0.29383190137667964
  - 1.1054010520918318
  - 0.15230252992248575
  - 1.1054010520918303
  - -0.04212514318755771
  - 1.1054010520918303
  - -0.1818246993965966
  tool_position_m:
  - 0.3
  - -0.4
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - -0.4
  - 0.35
  tool_position_error_m: 2.089334027727876e-10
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
  feasible_optima: 11
- index: 2
  name: front-low
  q_rad:
  - -0.935629982680503
  - -0.7658674716776778
  - 1.2912808740253
  - -1.770821953737722e-06
  - 1.2912808740253001
  - -0.24037496979477482
  - 1.0733235047114649
  - -0.5487602169743805
  tool_position_m:
  - 0.3
  - 0.0
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - -0.0
  - 0.15
  tool_position_error_m: 7.918528374751425e-12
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
  feasible_optima: 17
- index: 3
  name: front-high
  q_rad:
  - -0.8428437358075891
  - -0.570140852471735
  - 1.3540394324938256
  - 3.4857967732009905e-07
  - 1.354039432493827
  - 0.15055072413628384
  - 1.23084844491977
  - -0.5028117927478833
  tool_position_m:
  - 0.3
  - 0.0
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - -0.0
  - 0.35
  tool_position_error_m: 7.912929888869388e-11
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
  feasible_optima: 12
- index: 4
  name: left-low
  q_rad:
  - -1.5707963267948963
  - -2.545653365846334
  - 1.30691079307773
  - -3.6668921354602027e-07
  - 1.3069107930777295
  - -0.003992357441338372
  - 0.48975193595524924
  - -2.542482996352984
  tool_position_m:
  - 0.3
  - 0.4
  - 0.15
  achieved_tool_position_m:
  - 0.3
  - 0.4
  - 0.15
  tool_position_error_m: 1.1158174598430278e-10
  min_joint_margin_rad: 0.263886
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 1.5708
  - 0.5959
  - 0.2639
  - 3.1416
  - 0.2639
  - 3.1376
  - 1.081
  - 0.5991
  approach_axis:
  - 0.9993
  - 0.0325
  - -0.0198
  approach_off_forward_deg: 2.18
  grasp_axis:
  - 0.0198
  - 0.0006
  - 0.9998
  grasp_axis_tilt_deg: 1.13
  upper_arm_below_horizontal_deg: 32.81
  elbow_bend_deg: 74.88
  min_clearance_m: 0.05528
  min_clearance_link: hand_link
  min_clearance_case: t9-o2
  min_clearance_per_target_m:
  - 0.22246
  - 0.21408
  - 0.23965
  - 0.23338
  - 0.18225
  - 0.16588
  - 0.1152
  - 0.09889
  - 0.07268
  - 0.05528
  - 0.0789
  - 0.06209
  - 0.07624
  - 0.0588
  - 0.26448
  - 0.25471
  - 0.275
  - 0.25959
  - 0.20698
  - 0.19115
  - 0.14785
  - 0.1314
  - 0.11434
  - 0.09729
  - 0.1204
  - 0.10365
  - 0.11798
  - 0.10091
  restarts: 40
  feasible_optima: 17
- index: 5
  name: left-high
  q_rad:
  - -1.570796326794897
  - 0.27064856632231343
  - -1.317403037370184
  - -0.08861407981303004
  - -1.3174030373701837
  - 0.06967865550849198
  - -0.6859818924761222
  - 0.1762178609068005
  tool_position_m:
  - 0.3
  - 0.4
  - 0.35
  achieved_tool_position_m:
  - 0.3
  - 0.4
  - 0.35
  tool_position_error_m: 4.67228900403341e-10
  min_joint_margin_rad: 0.253393
  min_joint_margin_joints:
  - shoulder_pivot
  - elbow
  joint_margins_rad:
  - 1.5708
  - 2.8709
  - 0.2534
  - 3.053
  - 0.2534
  - 3.0719
  - 0.8848
  - 2.9654
  approach_axis:
  - 0.9836
  - -0.1606
  - 0.0823
  approach_off_forward_deg: 10.4
  grasp_axis:
  - -0.0813
  - 0.0133
  - 0.9966
  grasp_axis_tilt_deg: 4.72
  upper_arm_below_horizontal_deg: 15.0
  elbow_bend_deg: 75.48
  min_clearance_m: 0.05728
  min_clearance_link: hand_link
  min_clearance_case: t12-o6
  min_clearance_per_target_m:
  - 0.21855
  - 0.22246
  - 0.23688
  - 0.23965
  - 0.17943
  - 0.18761
  - 0.11411
  - 0.12245
  - 0.07431
  - 0.0829
  - 0.06299
  - 0.07153
  - 0.05728
  - 0.06582
  - 0.25987
  - 0.26448
  - 0.27339
  - 0.27975
  - 0.20482
  - 0.21303
  - 0.14794
  - 0.15628
  - 0.1161
  - 0.12456
  - 0.10392
  - 0.11237
  - 0.09875
  - 0.10718
  restarts: 40
  feasible_optima: 16
