protocol: P1
seed: 0
repetitions: 3
levels:
- level_pct: 120
  chair_height_pct: 120
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_120_rep1
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.8079
      knee: 0.4283
      ankle: 0.2654
    min_cop_margin: 0.0348
  - run: P1_120_rep2
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.7933
      knee: 0.4368
      ankle: 0.2473
    min_cop_margin: 0.0414
  - run: P1_120_rep3
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.7576
      knee: 0.4644
      ankle: 0.2256
    min_cop_margin: 0.0541
- level_pct: 115
  chair_height_pct: 115
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_115_rep1
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 0.9581
      knee: 0.4259
      ankle: 0.3759
    min_cop_margin: 0.0071
  - run: P1_115_rep2
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 0.9629
      knee: 0.426
      ankle: 0.3749
    min_cop_margin: 0.0066
  - run: P1_115_rep3
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 0.9211
      knee: 0.4308
      ankle: 0.3367
    min_cop_margin: 0.0139
- level_pct: 110
  chair_height_pct: 110
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_110_rep1
    success: true
    outcome: standing
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.4168
      ankle: 0.4214
    min_cop_margin: -0.0003
  - run: P1_110_rep2
    success: true
    outcome: standing
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.4031
      ankle: 0.4328
    min_cop_margin: -0.0002
  - run: P1_110_rep3
    success: true
    outcome: standing
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.4168
      ankle: 0.4505
    min_cop_margin: 0.0014
- level_pct: 105
  chair_height_pct: 105
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_105_rep1
    success: true
    outcome: standing
    seat_off_time: 1.48
    max_torque_ratio:
      hip: 0.8297
      knee: 0.5174
      ankle: 0.1557
    min_cop_margin: 0.0508
  - run: P1_105_rep2
    success: true
    outcome: standing
    seat_off_time: 1.46
    max_torque_ratio:
      hip: 0.808
      knee: 0.5304
      ankle: 0.1711
    min_cop_margin: 0.0459
  - run: P1_105_rep3
    success: true
    outcome: standing
    seat_off_time: 1.46
    max_torque_ratio:
      hip: 0.8268
      knee: 0.5129
      ankle: 0.151
    min_cop_margin: 0.0527
- level_pct: 100
  chair_height_pct: 100
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_100_rep1
    success: true
    outcome: standing
    seat_off_time: 1.4
    max_torque_ratio:
      hip: 0.95
      knee: 0.4775
      ankle: 0.1602
    min_cop_margin: 0.0644
  - run: P1_100_rep2
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 0.955
      knee: 0.4768
      ankle: 0.1588
    min_cop_margin: 0.0645
  - run: P1_100_rep3
    success: true
    outcome: standing
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 0.9462
      knee: 0.4756
      ankle: 0.1624
    min_cop_margin: 0.0654
- level_pct: 95
  chair_height_pct: 95
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_095_rep1
    success: true
    outcome: standing
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 1.0
      knee: 0.4272
      ankle: 0.1737
    min_cop_margin: 0.0611
  - run: P1_095_rep2
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.4411
      ankle: 0.169
    min_cop_margin: 0.0615
  - run: P1_095_rep3
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.4362
      ankle: 0.1674
    min_cop_margin: 0.0617
- level_pct: 90
  chair_height_pct: 90
  foot_position_pct: 25
  success: false
  runs:
  - run: P1_090_rep1
    success: false
    outcome: fell forward
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 1.0
      knee: 0.953
      ankle: 0.9073
    min_cop_margin: -0.0023
  - run: P1_090_rep2
    success: false
    outcome: fell forward
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 1.0
      knee: 0.7854
      ankle: 0.7645
    min_cop_margin: -0.0003
  - run: P1_090_rep3
    success: false
    outcome: fell forward
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.8798
      ankle: 0.6663
    min_cop_margin: -0.0015
score: 95
levels_passed:
- 120
- 115
- 110
- 105
- 100
- 95
