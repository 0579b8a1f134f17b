controller: hyon
push_impulse: 40.0
push_direction: forward
push_time: 1.0
push_duration: 0.1
push_body: base_link
success: false
