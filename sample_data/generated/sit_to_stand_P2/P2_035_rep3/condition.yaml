protocol: P2
chair_height_pct: 120
foot_position_pct: 35
repetition: 3
chair_height: 0.49644
ankle_distance: 0.14648
knee_height: 0.415
seed: 0
t1_planned: 0.5204
t2_planned: 1.261
motion_start_time: 0.5
chair_start_time: 0.0
success: false
outcome: fell forward
seat_off_time: 0.84
fall_time: 2.02
max_torque_ratio:
  hip: 1.0
  knee: 0.8895
  ankle: 0.6391
saturation_fraction:
  hip: 0.8132
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0033
final_base_height: -0.0506
final_tilt: 2.4409
