protocol: P1
chair_height_pct: 90
foot_position_pct: 25
repetition: 1
chair_height: 0.37198
ankle_distance: 0.10566
knee_height: 0.415
seed: 0
t1_planned: 0.9105
t2_planned: 1.3252
motion_start_time: 0.5
chair_start_time: 0.0
success: false
outcome: fell forward
seat_off_time: 1.44
fall_time: 2.58
max_torque_ratio:
  hip: 1.0
  knee: 0.745
  ankle: 0.8746
saturation_fraction:
  hip: 0.7694
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0019
final_base_height: -0.0477
final_tilt: 2.5982
