protocol: push_recovery
controller: hyon
push_impulse: 30.0
push_direction: forward
push_time: 1.0
push_duration: 0.1
push_body: base_link
disturbance_windows:
- - 1.0
  - 1.1
success: false
outcome: fell
fall_time: 2.258
