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
      hip: 0.8111
      knee: 0.4337
      ankle: 0.2634
    min_cop_margin: 0.0349
  - run: P1_120_rep2
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.7963
      knee: 0.4413
      ankle: 0.245
    min_cop_margin: 0.0415
  - run: P1_120_rep3
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.7613
      knee: 0.4663
      ankle: 0.2273
    min_cop_margin: 0.0533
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
      hip: 0.9664
      knee: 0.4255
      ankle: 0.3789
    min_cop_margin: 0.0071
  - run: P1_115_rep2
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 0.9728
      knee: 0.4251
      ankle: 0.3773
    min_cop_margin: 0.0063
  - run: P1_115_rep3
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 0.9297
      knee: 0.4301
      ankle: 0.3428
    min_cop_margin: 0.0135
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
      knee: 0.4179
      ankle: 0.4184
    min_cop_margin: -0.0003
  - run: P1_110_rep2
    success: true
    outcome: standing
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.3997
      ankle: 0.4403
    min_cop_margin: -0.0002
  - run: P1_110_rep3
    success: true
    outcome: standing
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.4115
      ankle: 0.4558
    min_cop_margin: 0.0028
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
      hip: 0.8317
      knee: 0.5155
      ankle: 0.1706
    min_cop_margin: 0.0452
  - run: P1_105_rep2
    success: true
    outcome: standing
    seat_off_time: 1.46
    max_torque_ratio:
      hip: 0.8101
      knee: 0.5295
      ankle: 0.1872
    min_cop_margin: 0.0411
  - run: P1_105_rep3
    success: true
    outcome: standing
    seat_off_time: 1.46
    max_torque_ratio:
      hip: 0.829
      knee: 0.5108
      ankle: 0.1615
    min_cop_margin: 0.0491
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
      hip: 0.9518
      knee: 0.4753
      ankle: 0.1544
    min_cop_margin: 0.0611
  - run: P1_100_rep2
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 0.9577
      knee: 0.4742
      ankle: 0.153
    min_cop_margin: 0.0606
  - run: P1_100_rep3
    success: true
    outcome: standing
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 0.9482
      knee: 0.4734
      ankle: 0.1563
    min_cop_margin: 0.0613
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
      knee: 0.4261
      ankle: 0.1704
    min_cop_margin: 0.0615
  - run: P1_095_rep2
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.4395
      ankle: 0.165
    min_cop_margin: 0.062
  - run: P1_095_rep3
    success: true
    outcome: standing
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.4349
      ankle: 0.164
    min_cop_margin: 0.0621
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
      knee: 0.745
      ankle: 0.8746
    min_cop_margin: -0.0019
  - run: P1_090_rep2
    success: false
    outcome: fell forward
    seat_off_time: 1.44
    max_torque_ratio:
      hip: 1.0
      knee: 0.6574
      ankle: 0.604
    min_cop_margin: 0.0001
  - run: P1_090_rep3
    success: false
    outcome: fell forward
    seat_off_time: 1.42
    max_torque_ratio:
      hip: 1.0
      knee: 0.7854
      ankle: 0.6676
    min_cop_margin: -0.0011
score: 95
levels_passed:
- 120
- 115
- 110
- 105
- 100
- 95
