protocol: P1
chair_height_pct: 95
foot_position_pct: 25
repetition: 1
chair_height: 0.39323
ankle_distance: 0.10312
knee_height: 0.415
seed: 0
t1_planned: 0.9236
t2_planned: 1.3443
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 1.44
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.4261
  ankle: 0.1704
saturation_fraction:
  hip: 0.0588
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0615
final_base_height: 0.8303
final_tilt: 0.007
