protocol: P2
seed: 0
repetitions: 3
levels:
- level_pct: 25
  chair_height_pct: 120
  foot_position_pct: 25
  success: true
  runs:
  - run: P2_025_rep1
    success: true
    outcome: standing
    seat_off_time: 0.76
    max_torque_ratio:
      hip: 0.7999
      knee: 0.4366
      ankle: 0.2553
    min_cop_margin: 0.0389
  - run: P2_025_rep2
    success: true
    outcome: standing
    seat_off_time: 0.74
    max_torque_ratio:
      hip: 0.7756
      knee: 0.442
      ankle: 0.2408
    min_cop_margin: 0.0444
  - run: P2_025_rep3
    success: true
    outcome: standing
    seat_off_time: 0.74
    max_torque_ratio:
      hip: 0.7615
      knee: 0.4539
      ankle: 0.2333
    min_cop_margin: 0.0513
- level_pct: 30
  chair_height_pct: 120
  foot_position_pct: 30
  success: true
  runs:
  - run: P2_030_rep1
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 1.0
      knee: 0.4018
      ankle: 0.4826
    min_cop_margin: -0.0006
  - run: P2_030_rep2
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 1.0
      knee: 0.3985
      ankle: 0.4783
    min_cop_margin: 0.0002
  - run: P2_030_rep3
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 1.0
      knee: 0.3927
      ankle: 0.4623
    min_cop_margin: 0.0001
- level_pct: 35
  chair_height_pct: 120
  foot_position_pct: 35
  success: false
  runs:
  - run: P2_035_rep1
    success: false
    outcome: fell forward
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.7871
      ankle: 0.7303
    min_cop_margin: -0.003
  - run: P2_035_rep2
    success: false
    outcome: fell forward
    seat_off_time: 0.84
    max_torque_ratio:
      hip: 1.0
      knee: 0.9438
      ankle: 0.6254
    min_cop_margin: -0.0038
  - run: P2_035_rep3
    success: false
    outcome: fell forward
    seat_off_time: 0.84
    max_torque_ratio:
      hip: 1.0
      knee: 0.9641
      ankle: 0.7343
    min_cop_margin: -0.0045
score: 30
levels_passed:
- 25
- 30
