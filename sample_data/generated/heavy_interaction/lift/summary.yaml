task: payload_lift
controller: abi-farraj
max_hand_force_survived: 49.05
max_payload_mass_survived: 10.0
runs:
- run: lift_10kg
  hand_force: 49.05
  payload_mass: 10.0
  success: true
- run: lift_40kg
  hand_force: 196.2
  payload_mass: 40.0
  success: false
