protocol: push_recovery
controller: hyon
push_impulse: 10.0
push_direction: forward
push_time: 1.0
push_duration: 0.1
push_body: base_link
disturbance_windows:
- - 1.0
  - 1.1
success: true
outcome: recovered
fall_time: null
