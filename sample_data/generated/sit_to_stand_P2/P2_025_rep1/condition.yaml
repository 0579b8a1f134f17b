protocol: P2
chair_height_pct: 120
foot_position_pct: 25
repetition: 1
chair_height: 0.49757
ankle_distance: 0.10483
knee_height: 0.415
seed: 0
t1_planned: 0.3587
t2_planned: 1.2195
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.76
fall_time: null
max_torque_ratio:
  hip: 0.8036
  knee: 0.4408
  ankle: 0.2543
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0387
final_base_height: 0.8309
final_tilt: 0.0093
