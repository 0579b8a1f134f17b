protocol: P2
chair_height_pct: 120
foot_position_pct: 30
repetition: 2
chair_height: 0.49782
ankle_distance: 0.12508
knee_height: 0.415
seed: 0
t1_planned: 0.4107
t2_planned: 1.2522
motion_start_time: 0.5
chair_start_time: 0.0
success: true
outcome: standing
seat_off_time: 0.78
fall_time: null
max_torque_ratio:
  hip: 1.0
  knee: 0.399
  ankle: 0.4855
saturation_fraction:
  hip: 0.2096
  knee: 0.0
  ankle: 0.0
min_cop_margin: 0.0001
final_base_height: 0.8302
final_tilt: 0.0106
