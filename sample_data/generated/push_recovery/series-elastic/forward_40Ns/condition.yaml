protocol: push_recovery
controller: series-elastic
push_impulse: 40.0
push_direction: forward
push_time: 1.0
push_duration: 0.1
push_body: base_link
disturbance_windows:
- - 1.0
  - 1.1
success: false
outcome: fell
fall_time: 2.002
lyapunov_energy_max: 9.577452288723139
lyapunov_energy_final: 7.295236074027081
lyapunov_energy_elastic_max: 9.149188439538959
lyapunov_energy_elastic_final: 7.510897305010857
trigger_energy_front: 0.025996856069185892
trigger_energy_back: 0.03796493943622545
lambda_min_TD: 4686.291501015239
alpha: 875.9856500754788
delta: 3810.3058509397606
gamma: 21.5
