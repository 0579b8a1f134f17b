protocol: P2
chair_height_pct: 120
foot_position_pct: 25
repetition: 3
chair_height: 0.4992
ankle_distance: 0.10248
knee_height: 0.415
seed: 0
t1_planned: 0.3396
t2_planned: 1.1546
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.74
fall_time: null
max_torque_ratio:
  hip: 0.7623
  knee: 0.4587
  ankle: 0.2347
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.051
final_base_height: 0.8309
final_tilt: 0.0077
