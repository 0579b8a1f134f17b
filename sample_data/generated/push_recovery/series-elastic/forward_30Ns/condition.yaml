protocol: push_recovery
controller: series-elastic
push_impulse: 30.0
push_direction: forward
push_time: 1.0
push_duration: 0.1
push_body: base_link
disturbance_windows:
- - 1.0
  - 1.1
success: false
outcome: moving
fall_time: null
lyapunov_energy_max: 5.077623007164684
lyapunov_energy_final: 3.816677409596123
lyapunov_energy_elastic_max: 4.980134009419193
lyapunov_energy_elastic_final: 3.930228519650864
trigger_energy_front: 0.025996856069185892
trigger_energy_back: 0.03796493943622545
lambda_min_TD: 4686.291501015239
alpha: 875.9856500754788
delta: 3810.3058509397606
gamma: 21.5
