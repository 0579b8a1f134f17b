protocol: P1
chair_height_pct: 90
foot_position_pct: 25
repetition: 3
chair_height: 0.37315
ankle_distance: 0.1044
knee_height: 0.415
seed: 0
t1_planned: 0.8951
t2_planned: 1.3029
motion_start_time: 0.5
chair_start_time: 0.0
success: false
outcome: fell forward
seat_off_time: 1.42
fall_time: 2.54
max_torque_ratio:
  hip: 1.0
  knee: 0.7854
  ankle: 0.6676
saturation_fraction:
  hip: 0.7604
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0011
final_base_height: -0.049
final_tilt: 2.4949
