protocol: P1
chair_height_pct: 90
foot_position_pct: 25
repetition: 2
chair_height: 0.3748
ankle_distance: 0.10526
knee_height: 0.415
seed: 0
t1_planned: 0.9114
t2_planned: 1.3265
motion_start_time: 0.5
chair_start_time: 0.0
success: false
outcome: fell forward
seat_off_time: 1.44
fall_time: 2.62
max_torque_ratio:
  hip: 1.0
  knee: 0.6574
  ankle: 0.604
saturation_fraction:
  hip: 0.7731
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0001
final_base_height: -0.0463
final_tilt: 2.4666
