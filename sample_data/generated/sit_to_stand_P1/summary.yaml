protocol: P1
seed: 0
repetitions: 1
levels:
- level_pct: 120
  chair_height_pct: 120
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_120_rep1
    success: true
    outcome: standing
    seat_off_time: 0.26
    max_torque_ratio:
      hip: 0.8022
      knee: 0.4356
      ankle: 0.2518
    min_cop_margin: 0.0508
- level_pct: 115
  chair_height_pct: 115
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_115_rep1
    success: true
    outcome: standing
    seat_off_time: 1.24
    max_torque_ratio:
      hip: 1.0
      knee: 0.5255
      ankle: 0.3109
    min_cop_margin: 0.011
- level_pct: 110
  chair_height_pct: 110
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_110_rep1
    success: true
    outcome: standing
    seat_off_time: 1.26
    max_torque_ratio:
      hip: 1.0
      knee: 0.5322
      ankle: 0.3783
    min_cop_margin: 0.0086
- level_pct: 105
  chair_height_pct: 105
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_105_rep1
    success: true
    outcome: standing
    seat_off_time: 1.32
    max_torque_ratio:
      hip: 0.8838
      knee: 0.5101
      ankle: 0.1589
    min_cop_margin: 0.0514
- level_pct: 100
  chair_height_pct: 100
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_100_rep1
    success: true
    outcome: standing
    seat_off_time: 0.9
    max_torque_ratio:
      hip: 0.9286
      knee: 0.4648
      ankle: 0.1747
    min_cop_margin: 0.0646
- level_pct: 95
  chair_height_pct: 95
  foot_position_pct: 25
  success: true
  runs:
  - run: P1_095_rep1
    success: true
    outcome: standing
    seat_off_time: 0.94
    max_torque_ratio:
      hip: 1.0
      knee: 0.4185
      ankle: 0.1836
    min_cop_margin: 0.0608
- level_pct: 90
  chair_height_pct: 90
  foot_position_pct: 25
  success: false
  runs:
  - run: P1_090_rep1
    success: false
    outcome: fell forward
    seat_off_time: 0.94
    max_torque_ratio:
      hip: 1.0
      knee: 1.0
      ankle: 0.7297
    min_cop_margin: -0.0005
score: 95
levels_passed:
- 120
- 115
- 110
- 105
- 100
- 95
