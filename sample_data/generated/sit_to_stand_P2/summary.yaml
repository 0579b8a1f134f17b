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
      hip: 0.8036
      knee: 0.4408
      ankle: 0.2543
    min_cop_margin: 0.0387
  - run: P2_025_rep2
    success: true
    outcome: standing
    seat_off_time: 0.74
    max_torque_ratio:
      hip: 0.7761
      knee: 0.4476
      ankle: 0.239
    min_cop_margin: 0.0443
  - run: P2_025_rep3
    success: true
    outcome: standing
    seat_off_time: 0.74
    max_torque_ratio:
      hip: 0.7623
      knee: 0.4587
      ankle: 0.2347
    min_cop_margin: 0.051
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
      knee: 0.4025
      ankle: 0.4909
    min_cop_margin: -0.0004
  - run: P2_030_rep2
    success: true
    outcome: standing
    seat_off_time: 0.78
    max_torque_ratio:
      hip: 1.0
      knee: 0.399
      ankle: 0.4855
    min_cop_margin: 0.0001
  - run: P2_030_rep3
    success: true
    outcome: standing
    seat_off_time: 0.8
    max_torque_ratio:
      hip: 1.0
      knee: 0.392
      ankle: 0.4685
    min_cop_margin: -0.0001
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
      knee: 0.6706
      ankle: 0.6148
    min_cop_margin: -0.0031
  - run: P2_035_rep2
    success: false
    outcome: fell forward
    seat_off_time: 0.82
    max_torque_ratio:
      hip: 1.0
      knee: 0.8731
      ankle: 0.636
    min_cop_margin: -0.004
  - run: P2_035_rep3
    success: false
    outcome: fell forward
    seat_off_time: 0.84
    max_torque_ratio:
      hip: 1.0
      knee: 0.8895
      ankle: 0.6391
    min_cop_margin: -0.0033
score: 30
levels_passed:
- 25
- 30
