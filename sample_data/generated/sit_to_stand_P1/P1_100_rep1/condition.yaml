protocol: P1
chair_height_pct: 100
foot_position_pct: 25
repetition: 1
chair_height: 0.41679
ankle_distance: 0.10539
knee_height: 0.415
seed: 0
t1_planned: 0.8736
t2_planned: 1.2716
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 1.4
fall_time: null
max_torque_ratio:
  hip: 0.9518
  knee: 0.4753
  ankle: 0.1544
saturation_fraction:
  hip: 0.0
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0611
final_base_height: 0.8304
final_tilt: 0.0043
