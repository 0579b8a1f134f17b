protocol: P1
chair_height_pct: 115
foot_position_pct: 25
repetition: 3
chair_height: 0.47626
ankle_distance: 0.10265
knee_height: 0.415
seed: 0
t1_planned: 0.4001
t2_planned: 1.231
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.8
fall_time: null
max_torque_ratio:
  hip: 0.9297
  knee: 0.4301
  ankle: 0.3428
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0135
final_base_height: 0.8311
final_tilt: 0.0146
