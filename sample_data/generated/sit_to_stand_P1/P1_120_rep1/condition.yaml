protocol: P1
chair_height_pct: 120
foot_position_pct: 25
repetition: 1
chair_height: 0.49829
ankle_distance: 0.10552
knee_height: 0.415
seed: 0
t1_planned: 0.3578
t2_planned: 1.2164
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.76
fall_time: null
max_torque_ratio:
  hip: 0.8111
  knee: 0.4337
  ankle: 0.2634
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0349
final_base_height: 0.831
final_tilt: 0.0114
