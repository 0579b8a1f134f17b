protocol: P1
chair_height_pct: 110
foot_position_pct: 25
repetition: 1
chair_height: 0.45794
ankle_distance: 0.10368
knee_height: 0.415
seed: 0
t1_planned: 0.4165
t2_planned: 1.2394
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.82
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.4179
  ankle: 0.4184
saturation_fraction:
  hip: 0.0866
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0003
final_base_height: 0.8313
final_tilt: 0.019
