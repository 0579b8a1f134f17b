protocol: P1
chair_height_pct: 105
foot_position_pct: 25
repetition: 3
chair_height: 0.43608
ankle_distance: 0.10421
knee_height: 0.415
seed: 0
t1_planned: 0.9355
t2_planned: 1.2604
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 1.46
fall_time: null
max_torque_ratio:
  hip: 0.829
  knee: 0.5108
  ankle: 0.1615
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0491
final_base_height: 0.8305
final_tilt: 0.0025
