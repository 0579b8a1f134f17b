# Golden PI outputs of sample_data/reemc_sts/477_104 (tests/helpers/golden.py).
# Regenerate only for an intended change of PI values: python tests/helpers/golden.py
balance:
  angular_momentum_norm_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  angular_momentum_norm_integral:
    type: scalar
    unit: 1/s*s
    value: 0.09116836384862453
  angular_momentum_norm_l2_per_duration:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.0036014615207654505
  angular_momentum_norm_max:
    type: scalar
    unit: 1/s
    value: 0.09173334546790395
  angular_momentum_norm_mean:
    type: scalar
    unit: 1/s
    value: 0.005895037723432156
  angular_momentum_norm_min:
    type: scalar
    unit: 1/s
    value: 2.4020552772619928e-05
  angular_momentum_norm_n_frames:
    type: scalar
    unit: frames
    value: 774.0
  angular_momentum_norm_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  angular_momentum_norm_std:
    type: scalar
    unit: 1/s
    value: 0.012885931490706869
  com_velocity_norm_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  com_velocity_norm_integral:
    type: scalar
    unit: m/s*s
    value: 0.30175598154076744
  com_velocity_norm_l2_per_duration:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.010503189385747158
  com_velocity_norm_max:
    type: scalar
    unit: m/s
    value: 0.19456035743649355
  com_velocity_norm_mean:
    type: scalar
    unit: m/s
    value: 0.019518186020169272
  com_velocity_norm_min:
    type: scalar
    unit: m/s
    value: 3.515165445305292e-05
  com_velocity_norm_n_frames:
    type: scalar
    unit: frames
    value: 774.0
  com_velocity_norm_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  com_velocity_norm_std:
    type: scalar
    unit: m/s
    value: 0.03640181983444386
  computation_notes:
    type: string
    value: 'mode physical; chair force aligned by its own signal: least-squares fit
      (truncated at 40% of the weight) of chair + feet = constant over the chair recording,
      offset 8.8924 s, level 659.0 N (87% of the weight), residual 50.7 N RMS (6.7%
      of the weight), 0 of 105 samples outliers'
  cop_bos_distance_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  cop_bos_distance_integral:
    type: scalar
    unit: m*s
    value: -0.1369189784823004
  cop_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.008819563996570318
  cop_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07745509469524943
  cop_bos_distance_mean:
    type: scalar
    unit: m
    value: -0.008867077125998124
  cop_bos_distance_min:
    type: scalar
    unit: m
    value: -0.1096592397002003
  cop_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 774.0
  cop_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  cop_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 30.232558139534884
  cop_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 69.76744186046511
  cop_bos_distance_std:
    type: scalar
    unit: m
    value: 0.033634629452394794
  cp_bos_distance_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  cp_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.7588598648762405
  cp_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.01272897311590003
  cp_bos_distance_max:
    type: scalar
    unit: m
    value: 0.0775748352086281
  cp_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.04908058377257482
  cp_bos_distance_min:
    type: scalar
    unit: m
    value: 0.03440385566160366
  cp_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 774.0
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
    value: 0.009781834539336528
  fpe_bos_distance_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  fpe_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.7603450462136874
  fpe_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.01276668027568024
  fpe_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07742232340550671
  fpe_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.049175663853240174
  fpe_bos_distance_min:
    type: scalar
    unit: m
    value: 0.02911816539983697
  fpe_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 774.0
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
    value: 0.01005580204084859
  torque_usage_max_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  torque_usage_max_integral:
    type: scalar
    unit: s
    value: 9.699789449258523
  torque_usage_max_l2_per_duration:
    type: scalar
    unit: s^-1/2
    value: 0.1657069793031372
  torque_usage_max_max:
    type: scalar
    unit: '1'
    value: 1.591665763231514
  torque_usage_max_mean:
    type: scalar
    unit: '1'
    value: 0.6273076180336223
  torque_usage_max_min:
    type: scalar
    unit: '1'
    value: 0.22855257384910824
  torque_usage_max_n_frames:
    type: scalar
    unit: frames
    value: 774.0
  torque_usage_max_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  torque_usage_max_std:
    type: scalar
    unit: '1'
    value: 0.17765366133917648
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
    - 0.2752234946772975
    - 0.253645801275705
    - 1.0639662341709122
    - 0.5969625180428861
    - 0.42699794610367964
    - 0.49129246804375687
    - 0.21480336484948281
    - 0.32941679019814374
    - 1.591665763231514
    - 0.5448869343045402
    - 0.6976659506688466
    - 0.5066538022991439
    - 0.010269681458180762
    - 0.7858695214078504
    - 0.16915996874296277
    - 0.17505274030910006
    - 0.048395834799404645
    - 0.3021559098577001
    - 0.019210918428438375
    - 0.0262697082113077
    - 0.01271189778954932
    - 0.16995166698443004
    - 0.20576656191421588
    - 0.05937718558664221
    - 0.30167995534320785
    - 0.018675968116203704
    - 0.033547559894294005
    - 0.014647835832159107
    - 0.01820690782022345
    - 0.3315163578852369
  zmp_bos_distance_duration:
    type: scalar
    unit: s
    value: 15.459855794906616
  zmp_bos_distance_integral:
    type: scalar
    unit: m*s
    value: 0.6772685243605898
  zmp_bos_distance_l2_per_duration:
    type: scalar
    unit: m*s^-1/2
    value: 0.011667454644753423
  zmp_bos_distance_max:
    type: scalar
    unit: m
    value: 0.07786901590201689
  zmp_bos_distance_mean:
    type: scalar
    unit: m
    value: 0.043817946951056286
  zmp_bos_distance_min:
    type: scalar
    unit: m
    value: -0.008150156100887903
  zmp_bos_distance_n_frames:
    type: scalar
    unit: frames
    value: 774.0
  zmp_bos_distance_n_nan:
    type: scalar
    unit: frames
    value: 0.0
  zmp_bos_distance_percent_inside:
    type: scalar
    unit: '%'
    value: 99.2248062015504
  zmp_bos_distance_percent_outside:
    type: scalar
    unit: '%'
    value: 0.7751937984496124
  zmp_bos_distance_std:
    type: scalar
    unit: m
    value: 0.013672824930608557
sit_to_stand:
  angular_momentum_norm_integral_motion:
    type: scalar
    unit: 1/s*s
    value: 0.055426349501798984
  angular_momentum_norm_integral_phase1:
    type: scalar
    unit: 1/s*s
    value: 0.010931641812374908
  angular_momentum_norm_integral_phase2:
    type: scalar
    unit: 1/s*s
    value: 0.04385817039830085
  angular_momentum_norm_l2_per_duration_motion:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.032940994702142276
  angular_momentum_norm_l2_per_duration_phase1:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.07389981870870155
  angular_momentum_norm_l2_per_duration_phase2:
    type: scalar
    unit: 1/s*s^-1/2
    value: 0.037139068230936365
  angular_momentum_norm_max_motion:
    type: scalar
    unit: 1/s
    value: 0.09173334546790395
  angular_momentum_norm_max_phase1:
    type: scalar
    unit: 1/s
    value: 0.042301764175171896
  angular_momentum_norm_max_phase2:
    type: scalar
    unit: 1/s
    value: 0.09173334546790395
  angular_momentum_norm_mean_motion:
    type: scalar
    unit: 1/s
    value: 0.03489566272811579
  angular_momentum_norm_mean_phase1:
    type: scalar
    unit: 1/s
    value: 0.03867492483247912
  angular_momentum_norm_mean_phase2:
    type: scalar
    unit: 1/s
    value: 0.034023525319416555
  angular_momentum_norm_min_motion:
    type: scalar
    unit: 1/s
    value: 0.0030435967280952594
  angular_momentum_norm_min_phase1:
    type: scalar
    unit: 1/s
    value: 0.0321686286111084
  angular_momentum_norm_min_phase2:
    type: scalar
    unit: 1/s
    value: 0.0030435967280952594
  angular_momentum_norm_std_motion:
    type: scalar
    unit: 1/s
    value: 0.022075879812970572
  angular_momentum_norm_std_phase1:
    type: scalar
    unit: 1/s
    value: 0.003017618702806455
  angular_momentum_norm_std_phase2:
    type: scalar
    unit: 1/s
    value: 0.0243649446646123
  chair_alignment_residual:
    type: scalar
    unit: N
    value: 50.74421127445311
  chair_alignment_residual_pct:
    type: scalar
    unit: '%'
    value: 6.674454805754905
  chair_max_load:
    type: scalar
    unit: N
    value: 656.4952141286644
  com_velocity_norm_integral_motion:
    type: scalar
    unit: m/s*s
    value: 0.17463808264150893
  com_velocity_norm_integral_phase1:
    type: scalar
    unit: m/s*s
    value: 0.03132123571894698
  com_velocity_norm_integral_phase2:
    type: scalar
    unit: m/s*s
    value: 0.14061041677439415
  com_velocity_norm_l2_per_duration_motion:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.09433626557085795
  com_velocity_norm_l2_per_duration_phase1:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.2160835050610974
  com_velocity_norm_l2_per_duration_phase2:
    type: scalar
    unit: m/s*s^-1/2
    value: 0.1053468654618784
  com_velocity_norm_max_motion:
    type: scalar
    unit: m/s
    value: 0.19456035743649355
  com_velocity_norm_max_phase1:
    type: scalar
    unit: m/s
    value: 0.13745963739091446
  com_velocity_norm_max_phase2:
    type: scalar
    unit: m/s
    value: 0.19456035743649355
  com_velocity_norm_mean_motion:
    type: scalar
    unit: m/s
    value: 0.10958695233451898
  com_velocity_norm_mean_phase1:
    type: scalar
    unit: m/s
    value: 0.11091697785531295
  com_velocity_norm_mean_phase2:
    type: scalar
    unit: m/s
    value: 0.10928002336818189
  com_velocity_norm_min_motion:
    type: scalar
    unit: m/s
    value: 0.00989929653938006
  com_velocity_norm_min_phase1:
    type: scalar
    unit: m/s
    value: 0.05987104599005493
  com_velocity_norm_min_phase2:
    type: scalar
    unit: m/s
    value: 0.00989929653938006
  com_velocity_norm_std_motion:
    type: scalar
    unit: m/s
    value: 0.043675898290328044
  com_velocity_norm_std_phase1:
    type: scalar
    unit: m/s
    value: 0.025695105915531702
  com_velocity_norm_std_phase2:
    type: scalar
    unit: m/s
    value: 0.04685008700895732
  cop_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.024221400485264694
  cop_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: -0.006647126749648519
  cop_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.03138654644988895
  cop_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.03012435718601066
  cop_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.04586469846710908
  cop_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.03568910707719088
  cop_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07619831443437876
  cop_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: -0.017964506361325416
  cop_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07619831443437876
  cop_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.015240669319844483
  cop_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: -0.02434728987300073
  cop_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.02437635221050107
  cop_bos_distance_min_motion:
    type: scalar
    unit: m
    value: -0.04016109473212104
  cop_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: -0.04016109473212104
  cop_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: -0.034504129469353634
  cop_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 61.25
  cop_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 0.0
  cop_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 75.38461538461539
  cop_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 38.75
  cop_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 100.0
  cop_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 24.615384615384617
  cop_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.03541152525522865
  cop_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.006036613261577324
  cop_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.03301245356135981
  cp_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.08369124011345276
  cp_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: 0.016195201607305157
  cp_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.06676996335901436
  cp_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.043341744882204436
  cp_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.11140378035591128
  cp_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.04745028579249119
  cp_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07742812342440589
  cp_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07635702749707543
  cp_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07742812342440589
  cp_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.053109772302280624
  cp_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: 0.05699226987587114
  cp_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.05221381132375973
  cp_bos_distance_min_motion:
    type: scalar
    unit: m
    value: 0.03440385566160366
  cp_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: 0.03736732637285554
  cp_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.03440385566160366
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
    value: 0.012821738245998065
  cp_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.011969460004991076
  cp_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.012844904906516175
  foot_max_impact_force:
    type: scalar
    unit: N
    value: 948.8140137108793
  fpe_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.08547969885992132
  fpe_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: 0.015634255659814984
  fpe_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.0692263626793046
  fpe_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.044354031634032336
  fpe_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.10890294593947399
  fpe_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.04916924162511386
  fpe_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07742232340550671
  fpe_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07652391987284428
  fpe_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07742232340550671
  fpe_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.054263411878138525
  fpe_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: 0.055191863164950686
  fpe_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.05404915388887418
  fpe_bos_distance_min_motion:
    type: scalar
    unit: m
    value: 0.02911816539983697
  fpe_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: 0.03207886436852059
  fpe_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.02911816539983697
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
    value: 0.01351993753217457
  fpe_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.014725492242506324
  fpe_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.013216877784852981
  joint_deviation_notes:
    type: string
    value: no reference motion given (a reference*.csv input)
  sts_duration:
    type: scalar
    unit: s
    value: 1.5999822998046866
  sts_motion_start:
    type: scalar
    unit: s
    value: 9.759840927124024
  sts_notes:
    type: string
    value: 'motion start detected; seat-off threshold 27.1 N (seated 532.5 N, unloaded
      0.5 N); 28 motion joints (robot.yaml sts_joints, else all but head/hand/wrist);
      chair force aligned by its own signal: least-squares fit (truncated at 40% of
      the weight) of chair + feet = constant over the chair recording, offset 8.8924
      s, level 659.0 N (87% of the weight), residual 50.7 N RMS (6.7% of the weight),
      0 of 105 samples outliers; max loads despiked (Hampel about a Theil-Sen line,
      7 frames, 3 robust sigmas): chair 3 samples replaced, feet 10 samples replaced'
  sts_phase1_duration:
    type: scalar
    unit: s
    value: 0.3119072111977328
  sts_phase2_duration:
    type: scalar
    unit: s
    value: 1.2880750886069539
  sts_seat_off_time:
    type: scalar
    unit: s
    value: 10.071748138321757
  sts_success:
    type: scalar
    unit: '1'
    value: 1.0
  torque_usage_max_integral_motion:
    type: scalar
    unit: s
    value: 1.276847048181673
  torque_usage_max_integral_phase1:
    type: scalar
    unit: s
    value: 0.347700766053643
  torque_usage_max_integral_phase2:
    type: scalar
    unit: s
    value: 0.9111070976235667
  torque_usage_max_l2_per_duration_motion:
    type: scalar
    unit: s^-1/2
    value: 0.6971351344439893
  torque_usage_max_l2_per_duration_phase1:
    type: scalar
    unit: s^-1/2
    value: 2.4271755683700613
  torque_usage_max_l2_per_duration_phase2:
    type: scalar
    unit: s^-1/2
    value: 0.6694931048049956
  torque_usage_max_max_motion:
    type: scalar
    unit: '1'
    value: 1.591665763231514
  torque_usage_max_max_phase1:
    type: scalar
    unit: '1'
    value: 1.591665763231514
  torque_usage_max_max_phase2:
    type: scalar
    unit: '1'
    value: 1.39763749211468
  torque_usage_max_mean_motion:
    type: scalar
    unit: '1'
    value: 0.8043444224324835
  torque_usage_max_mean_phase1:
    type: scalar
    unit: '1'
    value: 1.2106216297231345
  torque_usage_max_mean_phase2:
    type: scalar
    unit: '1'
    value: 0.7105881438269487
  torque_usage_max_min_motion:
    type: scalar
    unit: '1'
    value: 0.22855257384910824
  torque_usage_max_min_phase1:
    type: scalar
    unit: '1'
    value: 0.5278076169062562
  torque_usage_max_min_phase2:
    type: scalar
    unit: '1'
    value: 0.22855257384910824
  torque_usage_max_std_motion:
    type: scalar
    unit: '1'
    value: 0.3454621568310559
  torque_usage_max_std_phase1:
    type: scalar
    unit: '1'
    value: 0.35206260236451575
  torque_usage_max_std_phase2:
    type: scalar
    unit: '1'
    value: 0.2672084718085922
  zmp_bos_distance_integral_motion:
    type: scalar
    unit: m*s
    value: 0.05544818600095551
  zmp_bos_distance_integral_phase1:
    type: scalar
    unit: m*s
    value: 0.009000906980455291
  zmp_bos_distance_integral_phase2:
    type: scalar
    unit: m*s
    value: 0.04546672332971581
  zmp_bos_distance_l2_per_duration_motion:
    type: scalar
    unit: m*s^-1/2
    value: 0.03395462092561874
  zmp_bos_distance_l2_per_duration_phase1:
    type: scalar
    unit: m*s^-1/2
    value: 0.08254644023084166
  zmp_bos_distance_l2_per_duration_phase2:
    type: scalar
    unit: m*s^-1/2
    value: 0.03742567577964195
  zmp_bos_distance_max_motion:
    type: scalar
    unit: m
    value: 0.07786901590201689
  zmp_bos_distance_max_phase1:
    type: scalar
    unit: m
    value: 0.07625765494815935
  zmp_bos_distance_max_phase2:
    type: scalar
    unit: m
    value: 0.07786901590201689
  zmp_bos_distance_mean_motion:
    type: scalar
    unit: m
    value: 0.03478584471875371
  zmp_bos_distance_mean_phase1:
    type: scalar
    unit: m
    value: 0.03147527624184226
  zmp_bos_distance_mean_phase2:
    type: scalar
    unit: m
    value: 0.035549822059579426
  zmp_bos_distance_min_motion:
    type: scalar
    unit: m
    value: -0.008150156100887903
  zmp_bos_distance_min_phase1:
    type: scalar
    unit: m
    value: -0.008150156100887903
  zmp_bos_distance_min_phase2:
    type: scalar
    unit: m
    value: 0.0026139520712798233
  zmp_bos_distance_percent_inside_motion:
    type: scalar
    unit: '%'
    value: 95.0
  zmp_bos_distance_percent_inside_phase1:
    type: scalar
    unit: '%'
    value: 73.33333333333333
  zmp_bos_distance_percent_inside_phase2:
    type: scalar
    unit: '%'
    value: 100.0
  zmp_bos_distance_percent_outside_motion:
    type: scalar
    unit: '%'
    value: 5.0
  zmp_bos_distance_percent_outside_phase1:
    type: scalar
    unit: '%'
    value: 26.666666666666668
  zmp_bos_distance_percent_outside_phase2:
    type: scalar
    unit: '%'
    value: 0.0
  zmp_bos_distance_std_motion:
    type: scalar
    unit: m
    value: 0.024497383788034576
  zmp_bos_distance_std_phase1:
    type: scalar
    unit: m
    value: 0.02994102521856521
  zmp_bos_distance_std_phase2:
    type: scalar
    unit: m
    value: 0.022991782540541402
wrench_cone_margin:
  cwc_inside_pct:
    type: scalar
    unit: '%'
    value: 100.0
  cwc_margin_mean:
    type: scalar
    unit: N
    value: 73.53805603367006
  cwc_margin_min:
    type: scalar
    unit: N
    value: 1.7961359347758192
  cwc_notes:
    type: string
    value: 'foot l: usable base of support (robot.yaml has no contacts polygon), friction
      0.7 (default: robot.yaml has no ''friction''); foot r: usable base of support
      (robot.yaml has no contacts polygon), friction 0.7 (default: robot.yaml has
      no ''friction''); 504 seated frames with the chair contacts of robot.yaml, chair
      friction 0.7 (the left foot''s); wrench at the centroid of the contact corners;
      774 frames evaluated'
  cwc_potential_max:
    type: scalar
    unit: 1/N
    value: 5.197806598717544
