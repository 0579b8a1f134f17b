protocol: push_recovery
controller: series-elastic
push_impulse: 20.0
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
lyapunov_energy_max: 2.097378890339209
lyapunov_energy_final: 0.6777977858388778
lyapunov_energy_elastic_max: 2.1081315026157426
lyapunov_energy_elastic_final: 0.6393251953985057
trigger_energy_front: 0.025996856069185892
trigger_energy_back: 0.03796493943622545
lambda_min_TD: 4686.291501015239
alpha: 875.9856500754788
delta: 3810.3058509397606
gamma: 21.5
