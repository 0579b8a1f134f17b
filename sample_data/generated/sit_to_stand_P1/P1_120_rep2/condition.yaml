protocol: P1
chair_height_pct: 120
foot_position_pct: 25
repetition: 2
chair_height: 0.49974
ankle_distance: 0.10528
knee_height: 0.415
seed: 0
t1_planned: 0.359
t2_planned: 1.2206
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.76
fall_time: null
max_torque_ratio:
  hip: 0.7963
  knee: 0.4413
  ankle: 0.245
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0415
final_base_height: 0.831
final_tilt: 0.01
