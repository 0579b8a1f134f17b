protocol: P1
chair_height_pct: 115
foot_position_pct: 25
repetition: 1
chair_height: 0.47816
ankle_distance: 0.10423
knee_height: 0.415
seed: 0
t1_planned: 0.395
t2_planned: 1.2155
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.8
fall_time: null
max_torque_ratio:
  hip: 0.9664
  knee: 0.4255
  ankle: 0.3789
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0071
final_base_height: 0.8312
final_tilt: 0.016
