protocol: P2
chair_height_pct: 120
foot_position_pct: 35
repetition: 2
chair_height: 0.49692
ankle_distance: 0.14553
knee_height: 0.415
seed: 0
t1_planned: 0.5231
t2_planned: 1.2674
motion_start_time: 0.5
chair_start_time: 0.0
success: false
outcome: fell forward
seat_off_time: 0.82
fall_time: 2.02
max_torque_ratio:
  hip: 1.0
  knee: 0.8731
  ankle: 0.636
saturation_fraction:
  hip: 0.8176
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.004
final_base_height: -0.0613
final_tilt: 2.5735
