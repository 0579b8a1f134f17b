protocol: P1
chair_height_pct: 110
foot_position_pct: 25
repetition: 3
chair_height: 0.45488
ankle_distance: 0.10405
knee_height: 0.415
seed: 0
t1_planned: 0.398
t2_planned: 1.1842
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.82
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.4115
  ankle: 0.4558
saturation_fraction:
  hip: 0.1743
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0028
final_base_height: 0.8301
final_tilt: 0.0124
