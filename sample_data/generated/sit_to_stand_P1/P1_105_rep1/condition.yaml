protocol: P1
chair_height_pct: 105
foot_position_pct: 25
repetition: 1
chair_height: 0.43514
ankle_distance: 0.10442
knee_height: 0.415
seed: 0
t1_planned: 0.9628
t2_planned: 1.2972
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 1.48
fall_time: null
max_torque_ratio:
  hip: 0.8317
  knee: 0.5155
  ankle: 0.1706
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0452
final_base_height: 0.8305
final_tilt: 0.0028
