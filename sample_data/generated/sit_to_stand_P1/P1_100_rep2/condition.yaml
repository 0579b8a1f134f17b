protocol: P1
chair_height_pct: 100
foot_position_pct: 25
repetition: 2
chair_height: 0.4148
ankle_distance: 0.10518
knee_height: 0.415
seed: 0
t1_planned: 0.8915
t2_planned: 1.2976
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 1.42
fall_time: null
max_torque_ratio:
  hip: 0.9577
  knee: 0.4742
  ankle: 0.153
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0606
final_base_height: 0.8304
final_tilt: 0.0046
