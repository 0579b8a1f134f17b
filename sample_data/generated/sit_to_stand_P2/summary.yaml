protocol: P2
seed: 0
repetitions: 1
levels:
- level_pct: 25
  chair_height_pct: 120
  foot_position_pct: 25
  success: true
  runs:
  - run: P2_025_rep1
    success: true
    outcome: standing
    seat_off_time: 0.26
    max_torque_ratio:
      hip: 0.7814
      knee: 0.4475
      ankle: 0.22
    min_cop_margin: 0.0588
- level_pct: 30
  chair_height_pct: 120
  foot_position_pct: 30
  success: true
  runs:
  - run: P2_030_rep1
    success: true
    outcome: standing
    seat_off_time: 0.3
    max_torque_ratio:
      hip: 1.0
      knee: 0.3872
      ankle: 0.5179
    min_cop_margin: -0.0003
- level_pct: 35
  chair_height_pct: 120
  foot_position_pct: 35
  success: false
  runs:
  - run: P2_035_rep1
    success: false
    outcome: fell forward
    seat_off_time: 0.34
    max_torque_ratio:
      hip: 1.0
      knee: 0.9788
      ankle: 0.6327
    min_cop_margin: 0.0005
score: 30
levels_passed:
- 25
- 30
