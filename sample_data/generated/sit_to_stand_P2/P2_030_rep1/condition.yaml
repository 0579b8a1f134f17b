protocol: P2
chair_height_pct: 120
foot_position_pct: 30
repetition: 1
chair_height: 0.49659
ankle_distance: 0.12507
knee_height: 0.415
seed: 0
t1_planned: 0.4095
t2_planned: 1.2484
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.8
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.4025
  ankle: 0.4909
saturation_fraction:
  hip: 0.2205
  knee: 0.0
  ankle: 0.0
min_cop_margin: -0.0004
final_base_height: 0.8299
final_tilt: 0.0186
