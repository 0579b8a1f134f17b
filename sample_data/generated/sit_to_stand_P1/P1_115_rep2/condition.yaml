protocol: P1
chair_height_pct: 115
foot_position_pct: 25
repetition: 2
chair_height: 0.47619
ankle_distance: 0.10401
knee_height: 0.415
seed: 0
t1_planned: 0.4015
t2_planned: 1.2355
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.8
fall_time: null
max_torque_ratio:
  hip: 0.9728
  knee: 0.4251
  ankle: 0.3773
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0063
final_base_height: 0.8312
final_tilt: 0.0166
