# Issue 31's walking targets: 10-step walks, seeds 0-9, each condition apart (noise x3,
# friction 0.4, 10 ms latency, a 20 kg payload 0.3 m above the torso).
# python -m atlas_drake.sweep examples/sweeps/conditions_10_steps.yaml --out runs/conditions
base:
  gait:
    steps: 10
cases:
- random_seed: 0
  sensors.noise_scale: 3
- random_seed: 0
  friction: 0.4
- random_seed: 0
  sensors.latency: 0.01
- random_seed: 0
  model_error.payload_mass: 20
- random_seed: 1
  sensors.noise_scale: 3
- random_seed: 1
  friction: 0.4
- random_seed: 1
  sensors.latency: 0.01
- random_seed: 1
  model_error.payload_mass: 20
- random_seed: 2
  sensors.noise_scale: 3
- random_seed: 2
  friction: 0.4
- random_seed: 2
  sensors.latency: 0.01
- random_seed: 2
  model_error.payload_mass: 20
- random_seed: 3
  sensors.noise_scale: 3
- random_seed: 3
  friction: 0.4
- random_seed: 3
  sensors.latency: 0.01
- random_seed: 3
  model_error.payload_mass: 20
- random_seed: 4
  sensors.noise_scale: 3
- random_seed: 4
  friction: 0.4
- random_seed: 4
  sensors.latency: 0.01
- random_seed: 4
  model_error.payload_mass: 20
- random_seed: 5
  sensors.noise_scale: 3
- random_seed: 5
  friction: 0.4
- random_seed: 5
  sensors.latency: 0.01
- random_seed: 5
  model_error.payload_mass: 20
- random_seed: 6
  sensors.noise_scale: 3
- random_seed: 6
  friction: 0.4
- random_seed: 6
  sensors.latency: 0.01
- random_seed: 6
  model_error.payload_mass: 20
- random_seed: 7
  sensors.noise_scale: 3
- random_seed: 7
  friction: 0.4
- random_seed: 7
  sensors.latency: 0.01
- random_seed: 7
  model_error.payload_mass: 20
- random_seed: 8
  sensors.noise_scale: 3
- random_seed: 8
  friction: 0.4
- random_seed: 8
  sensors.latency: 0.01
- random_seed: 8
  model_error.payload_mass: 20
- random_seed: 9
  sensors.noise_scale: 3
- random_seed: 9
  friction: 0.4
- random_seed: 9
  sensors.latency: 0.01
- random_seed: 9
  model_error.payload_mass: 20
