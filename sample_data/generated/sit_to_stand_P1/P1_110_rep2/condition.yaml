protocol: P1
chair_height_pct: 110
foot_position_pct: 25
repetition: 2
chair_height: 0.45691
ankle_distance: 0.10486
knee_height: 0.415
seed: 0
t1_planned: 0.4059
t2_planned: 1.2077
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.82
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.3997
  ankle: 0.4403
saturation_fraction:
  hip: 0.1645
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0002
final_base_height: 0.8305
final_tilt: 0.0017
