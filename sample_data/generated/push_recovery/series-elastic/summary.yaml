controller: series-elastic
push_direction: forward
push_body: base_link
max_push_impulse_survived: 10.0
runs:
- run: forward_10Ns
  push_impulse: 10.0
  success: true
- run: forward_20Ns
  push_impulse: 20.0
  success: false
- run: forward_30Ns
  push_impulse: 30.0
  success: false
- run: forward_40Ns
  push_impulse: 40.0
  success: false
