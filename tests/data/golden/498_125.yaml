# Golden PI outputs of sample_data/reemc_sts/498_125 (tests/helpers/golden.py).
# Regenerate only for an intended change of PI values: python tests/helpers/golden.py
balance:
  angular_momentum_norm_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  angular_momentum_norm_integral:
    type: scalar
    unit: 1/s*s
    value: 0.06646782328142066
  angular_momentum_norm_l2_per_duration:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.0028285074345153695
  angular_momentum_norm_max:
    type: scalar
    unit: 1/s
    value: 0.06897119671533469
  angular_momentum_norm_mean:
    type: scalar
    unit: 1/s
    value: 0.0037652442895005638
  angular_momentum_norm_min:
    type: scalar
    unit: 1/s
    value: 5.726364785000527e-05
  angular_momentum_norm_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  angular_momentum_norm_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  angular_momentum_norm_std:
    type: scalar
    unit: 1/s
    value: 0.011281218849743374
  com_velocity_norm_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  com_velocity_norm_integral:
    type: scalar
    unit: m/s*s
    value: 0.2166886421523665
  com_velocity_norm_l2_per_duration:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.008323778690283983
  com_velocity_norm_max:
    type: scalar
    unit: m/s
    value: 0.1806943893951838
  com_velocity_norm_mean:
    type: scalar
    unit: m/s
    value: 0.012276033984755175
  com_velocity_norm_min:
    type: scalar
    unit: m/s
    value: 1.680128599709891e-05
  com_velocity_norm_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  com_velocity_norm_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  com_velocity_norm_std:
    type: scalar
    unit: m/s
    value: 0.03272239601919814
  computation_notes:
    type: string
    value: 'mode physical; chair force aligned by its own signal: least-squares fit
      (truncated at 40% of the weight) of chair + feet = constant over the chair recording,
      offset 11.2775 s, level 607.1 N (80% of the weight), residual 110.8 N RMS (14.6%
      of the weight), 3 of 161 samples outliers'
  cop_bos_distance_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  cop_bos_distance_integral:
    type: scalar
    unit: m*s
    value: -0.30890348798781553
  cop_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.010971861662065681
  cop_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07841810981205635
  cop_bos_distance_mean:
    type: scalar
    unit: m
    value: -0.017471816454510476
  cop_bos_distance_min:
    type: scalar
    unit: m
    value: -0.34279934806460827
  cop_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  cop_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  cop_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 24.34881087202718
  cop_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 75.65118912797281
  cop_bos_distance_std:
    type: scalar
    unit: m
    value: 0.04281317415065268
  cp_bos_distance_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  cp_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.6035619677616277
  cp_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.008818320231939158
  cp_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07712564577615681
  cp_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.0342262573539329
  cp_bos_distance_min:
    type: scalar
    unit: m
    value: 0.021065195712838904
  cp_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  cp_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  cp_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 100.0
  cp_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 0.0
  cp_bos_distance_std:
    type: scalar
    unit: m
    value: 0.014191688017697001
  fpe_bos_distance_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  fpe_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.608952520705104
  fpe_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.00890559221097494
  fpe_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07697061932238322
  fpe_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.03453163992809624
  fpe_bos_distance_min:
    type: scalar
    unit: m
    value: 0.022590762333240092
  fpe_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  fpe_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  fpe_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 100.0
  fpe_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 0.0
  fpe_bos_distance_std:
    type: scalar
    unit: m
    value: 0.0144114072864968
  torque_usage_max_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  torque_usage_max_integral:
    type: scalar
    unit: s
    value: 11.044568196570049
  torque_usage_max_l2_per_duration:
    type: scalar
    unit: s^-1/2
    value: 0.15314977622792966
  torque_usage_max_max:
    type: scalar
    unit: '1'
    value: 1.8441798959802058
  torque_usage_max_mean:
    type: scalar
    unit: '1'
    value: 0.6259557806580645
  torque_usage_max_min:
    type: scalar
    unit: '1'
    value: 0.27454545136259634
  torque_usage_max_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  torque_usage_max_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  torque_usage_max_std:
    type: scalar
    unit: '1'
    value: 0.14869740869961376
  torque_usage_peak:
    label:
    - leg_left_1_joint
    - leg_left_2_joint
    - leg_left_3_joint
    - leg_left_4_joint
    - leg_left_5_joint
    - leg_left_6_joint
    - leg_right_1_joint
    - leg_right_2_joint
    - leg_right_3_joint
    - leg_right_4_joint
    - leg_right_5_joint
    - leg_right_6_joint
    - torso_1_joint
    - torso_2_joint
    - arm_left_1_joint
    - arm_left_2_joint
    - arm_left_3_joint
    - arm_left_4_joint
    - arm_left_5_joint
    - arm_left_6_joint
    - arm_left_7_joint
    - arm_right_1_joint
    - arm_right_2_joint
    - arm_right_3_joint
    - arm_right_4_joint
    - arm_right_5_joint
    - arm_right_6_joint
    - arm_right_7_joint
    - head_1_joint
    - head_2_joint
    type: vector
    unit: '1'
    value:
    - 0.5609060308504492
    - 0.46438663989297685
    - 1.0130966787625755
    - 0.4790384458867585
    - 0.42316185262520084
    - 0.34514659740190473
    - 0.5101590753619499
    - 0.715494919460219
    - 1.8441798959802058
    - 0.39519911663241314
    - 0.5121432135411224
    - 0.36894605857954876
    - 0.014512973149148506
    - 0.7813971668771256
    - 0.1555280730789534
    - 0.16604080025728407
    - 0.048540265478938915
    - 0.30719082001448644
    - 0.02117472166761449
    - 0.025822708406642362
    - 0.014495495493410572
    - 0.15934113515548828
    - 0.21037847763111864
    - 0.06184293209064178
    - 0.3113102310845
    - 0.022279594994766606
    - 0.0395074101698207
    - 0.016161862136969466
    - 0.014432249675861432
    - 0.35096446105067547
  zmp_bos_distance_duration:
    type: scalar
    unit: s
    value: 17.639899492263794
  zmp_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.5721972330272181
  zmp_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.008672797241568067
  zmp_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07968793229379072
  zmp_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.03244657915176698
  zmp_bos_distance_min:
    type: scalar
    unit: m
    value: -0.041291557734769786
  zmp_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 883.0
  zmp_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  zmp_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 98.4144960362401
  zmp_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 1.5855039637599093
  zmp_bos_distance_std:
    type: scalar
    unit: m
    value: 0.016594265038849525
sit_to_stand:
  angular_momentum_norm_integral_motion:
    type: scalar
    unit: 1/s*s
    value: 0.05126761332997532
  angular_momentum_norm_integral_phase1:
    type: scalar
    unit: 1/s*s
    value: 0.01159425789362417
  angular_momentum_norm_integral_phase2:
    type: scalar
    unit: 1/s*s
    value: 0.03938785345937778
  angular_momentum_norm_l2_per_duration_motion:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.0294731976585457
  angular_momentum_norm_l2_per_duration_phase1:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.08160273376541317
  angular_momentum_norm_l2_per_duration_phase2:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.03175306447015131
  angular_momentum_norm_max_motion:
    type: scalar
    unit: 1/s
    value: 0.06897119671533469
  angular_momentum_norm_max_phase1:
    type: scalar
    unit: 1/s
    value: 0.053730068813204884
  angular_momentum_norm_max_phase2:
    type: scalar
    unit: 1/s
    value: 0.06897119671533469
  angular_momentum_norm_mean_motion:
    type: scalar
    unit: 1/s
    value: 0.031143659184744914
  angular_momentum_norm_mean_phase1:
    type: scalar
    unit: 1/s
    value: 0.040544638688752105
  angular_momentum_norm_mean_phase2:
    type: scalar
    unit: 1/s
    value: 0.0290699137059198
  angular_momentum_norm_min_motion:
    type: scalar
    unit: 1/s
    value: 0.0007508643849691167
  angular_momentum_norm_min_phase1:
    type: scalar
    unit: 1/s
    value: 0.014738030729737265
  angular_momentum_norm_min_phase2:
    type: scalar
    unit: 1/s
    value: 0.0007508643849691167
  angular_momentum_norm_std_motion:
    type: scalar
    unit: 1/s
    value: 0.021282696509264353
  angular_momentum_norm_std_phase1:
    type: scalar
    unit: 1/s
    value: 0.01282645504285165
  angular_momentum_norm_std_phase2:
    type: scalar
    unit: 1/s
    value: 0.02219871456214642
  chair_alignment_residual:
    type: scalar
    unit: N
    value: 110.80554820785984
  chair_alignment_residual_pct:
    type: scalar
    unit: '%'
    value: 14.574403762830531
  chair_max_load:
    type: scalar
    unit: N
    value: 662.0624196697787
  com_velocity_norm_integral_motion:
    type: scalar
    unit: m/s*s
    value: 0.1689512601753963
  com_velocity_norm_integral_phase1:
    type: scalar
    unit: m/s*s
    value: 0.03565750425492982
  com_velocity_norm_integral_phase2:
    type: scalar
    unit: m/s*s
    value: 0.12968955889190573
  com_velocity_norm_l2_per_duration_motion:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.08838597844267028
  com_velocity_norm_l2_per_duration_phase1:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.25167092435807314
  com_velocity_norm_l2_per_duration_phase2:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.09260789894844415
  com_velocity_norm_max_motion:
    type: scalar
    unit: m/s
    value: 0.1806943893951838
  com_velocity_norm_max_phase1:
    type: scalar
    unit: m/s
    value: 0.1788812207443322
  com_velocity_norm_max_phase2:
    type: scalar
    unit: m/s
    value: 0.1806943893951838
  com_velocity_norm_mean_motion:
    type: scalar
    unit: m/s
    value: 0.10225201880014569
  com_velocity_norm_mean_phase1:
    type: scalar
    unit: m/s
    value: 0.12664816624281441
  com_velocity_norm_mean_phase2:
    type: scalar
    unit: m/s
    value: 0.09687051568779227
  com_velocity_norm_min_motion:
    type: scalar
    unit: m/s
    value: 0.02569568390100908
  com_velocity_norm_min_phase1:
    type: scalar
    unit: m/s
    value: 0.053270908235035316
  com_velocity_norm_min_phase2:
    type: scalar
    unit: m/s
    value: 0.02569568390100908
  com_velocity_norm_std_motion:
    type: scalar
    unit: m/s
    value: 0.04720702934974757
  com_velocity_norm_std_phase1:
    type: scalar
    unit: m/s
    value: 0.04111899113966556
  com_velocity_norm_std_phase2:
    type: scalar
    unit: m/s
    value: 0.04676400854535003
  cop_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.033671294746739557
  cop_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: -0.008052622160764949
  cop_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.042559291232605094
  cop_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.03501152395894422
  cop_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.056592278120164256
  cop_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.0409502379669595
  cop_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07841810981205635
  cop_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: -0.01658365173042091
  cop_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07841810981205635
  cop_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.019976841375625415
  cop_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: -0.029757613751899357
  cop_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.03094767706552059
  cop_bos_distance_min_motion:
    type: scalar
    unit: m
    value: -0.055109713262573023
  cop_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: -0.04521919217961815
  cop_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: -0.055109713262573023
  cop_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 63.855421686746986
  cop_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 0.0
  cop_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 77.94117647058823
  cop_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 36.144578313253014
  cop_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 100.0
  cop_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 22.058823529411764
  cop_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.04037340792581638
  cop_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.009180112987803402
  cop_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.036124725941707375
  cp_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.08320859160151818
  cp_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: 0.015384722080620403
  cp_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.06689989499929609
  cp_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.04079470541327526
  cp_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.10710988275064107
  cp_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.04436558359581554
  cp_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07712564577615681
  cp_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07712564577615681
  cp_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07626196392955133
  cp_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.05068686688911386
  cp_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: 0.05388045931709864
  cp_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.04998239797117604
  cp_bos_distance_min_motion:
    type: scalar
    unit: m
    value: 0.0286844222481684
  cp_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: 0.0286844222481684
  cp_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.03008441648345488
  cp_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 100.0
  cp_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 100.0
  cp_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 100.0
  cp_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 0.0
  cp_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 0.0
  cp_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 0.0
  cp_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.012604885433088317
  cp_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.014368592834641598
  cp_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.012068262438994518
  foot_max_impact_force:
    type: scalar
    unit: N
    value: 942.7251934374552
  fpe_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.08815647028034179
  fpe_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: 0.01671583000735528
  fpe_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.07050265048544208
  fpe_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.04300312309575581
  fpe_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.11465916125942352
  fpe_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.04660159488619477
  fpe_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07697061932238322
  fpe_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07697061932238322
  fpe_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07360523906288331
  fpe_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.05371936545384241
  fpe_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: 0.05864648686757775
  fpe_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.05263250043610668
  fpe_bos_distance_min_motion:
    type: scalar
    unit: m
    value: 0.0265661560033601
  fpe_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: 0.03799764165662642
  fpe_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.0265661560033601
  fpe_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 100.0
  fpe_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 100.0
  fpe_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 100.0
  fpe_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 0.0
  fpe_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 0.0
  fpe_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 0.0
  fpe_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.012058154132555354
  fpe_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.011348982878322407
  fpe_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.011938357560510867
  joint_deviation_notes:
    type: string
    value: no reference motion given (a reference*.csv input)
  sts_duration:
    type: scalar
    unit: s
    value: 1.6599882030487052
  sts_motion_start:
    type: scalar
    unit: s
    value: 12.739905796051026
  sts_notes:
    type: string
    value: 'motion start detected; seat-off threshold 27.4 N (seated 527.1 N, unloaded
      1.1 N); 28 motion joints (robot.yaml sts_joints, else all but head/hand/wrist);
      chair force aligned by its own signal: least-squares fit (truncated at 40% of
      the weight) of chair + feet = constant over the chair recording, offset 11.2775
      s, level 607.1 N (80% of the weight), residual 110.8 N RMS (14.6% of the weight),
      3 of 161 samples outliers; max loads despiked (Hampel about a Theil-Sen line,
      7 frames, 3 robust sigmas): chair 7 samples replaced, feet 8 samples replaced'
  sts_phase1_duration:
    type: scalar
    unit: s
    value: 0.3178623717536233
  sts_phase2_duration:
    type: scalar
    unit: s
    value: 1.342125831295082
  sts_seat_off_time:
    type: scalar
    unit: s
    value: 13.05776816780465
  sts_success:
    type: scalar
    unit: '1'
    value: 1.0
  torque_usage_max_integral_motion:
    type: scalar
    unit: s
    value: 1.3216621451195298
  torque_usage_max_integral_phase1:
    type: scalar
    unit: s
    value: 0.39412510419942776
  torque_usage_max_integral_phase2:
    type: scalar
    unit: s
    value: 0.9063739050474776
  torque_usage_max_l2_per_duration_motion:
    type: scalar
    unit: s^-1/2
    value: 0.6865644237817324
  torque_usage_max_l2_per_duration_phase1:
    type: scalar
    unit: s^-1/2
    value: 2.7548285640284096
  torque_usage_max_l2_per_duration_phase2:
    type: scalar
    unit: s^-1/2
    value: 0.601962762411501
  torque_usage_max_max_motion:
    type: scalar
    unit: '1'
    value: 1.8441798959802058
  torque_usage_max_max_phase1:
    type: scalar
    unit: '1'
    value: 1.8441798959802058
  torque_usage_max_max_phase2:
    type: scalar
    unit: '1'
    value: 1.19195847504581
  torque_usage_max_mean_motion:
    type: scalar
    unit: '1'
    value: 0.8024165901948194
  torque_usage_max_mean_phase1:
    type: scalar
    unit: '1'
    value: 1.369963594460044
  torque_usage_max_mean_phase2:
    type: scalar
    unit: '1'
    value: 0.6772223980774905
  torque_usage_max_min_motion:
    type: scalar
    unit: '1'
    value: 0.27454545136259634
  torque_usage_max_min_phase1:
    type: scalar
    unit: '1'
    value: 0.5228697205688593
  torque_usage_max_min_phase2:
    type: scalar
    unit: '1'
    value: 0.27454545136259634
  torque_usage_max_std_motion:
    type: scalar
    unit: '1'
    value: 0.3553833747676483
  torque_usage_max_std_phase1:
    type: scalar
    unit: '1'
    value: 0.4063190188527425
  torque_usage_max_std_phase2:
    type: scalar
    unit: '1'
    value: 0.17610176022063986
  zmp_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.05717493096797626
  zmp_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: -0.0014395191769330943
  zmp_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.05719056373418782
  zmp_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.0358646868936401
  zmp_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.0677644568816931
  zmp_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.04086470673745262
  zmp_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07968793229379072
  zmp_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07108588029886115
  zmp_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07968793229379072
  zmp_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.03466633952285868
  zmp_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: -0.003642925274030604
  zmp_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.043116912639819545
  zmp_bos_distance_min_motion:
    type: scalar
    unit: m
    value: -0.041291557734769786
  zmp_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: -0.041291557734769786
  zmp_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.007184561498320078
  zmp_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 89.1566265060241
  zmp_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 40.0
  zmp_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 100.0
  zmp_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 10.843373493975903
  zmp_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 60.0
  zmp_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 0.0
  zmp_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.030487561953385374
  zmp_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.037627535476981305
  zmp_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.020665505655529662
wrench_cone_margin:
  cwc_inside_pct:
    type: scalar
    unit: '%'
    value: 100.0
  cwc_margin_mean:
    type: scalar
    unit: N
    value: 79.17482695679938
  cwc_margin_min:
    type: scalar
    unit: N
    value: 5.374912162649252
  cwc_notes:
    type: string
    value: 'foot l: usable base of support (robot.yaml has no contacts polygon), friction
      0.7 (default: robot.yaml has no ''friction''); foot r: usable base of support
      (robot.yaml has no contacts polygon), friction 0.7 (default: robot.yaml has
      no ''friction''); 653 seated frames with the chair contacts of robot.yaml, chair
      friction 0.7 (the left foot''s); wrench at the centroid of the contact corners;
      883 frames evaluated'
  cwc_potential_max:
    type: scalar
    unit: 1/N
    value: 2.9305824864133547
