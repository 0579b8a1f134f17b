protocol: P1
chair_height_pct: 120
foot_position_pct: 25
repetition: 3
chair_height: 0.49712
ankle_distance: 0.10201
knee_height: 0.415
seed: 0
t1_planned: 0.358
t2_planned: 1.2173
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.76
fall_time: null
max_torque_ratio:
  hip: 0.7613
  knee: 0.4663
  ankle: 0.2273
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0533
final_base_height: 0.8309
final_tilt: 0.008
