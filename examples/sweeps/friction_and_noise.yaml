# Issue 10 (report): ground friction 0.4 (6 steps) and noise_scale 3 (10 steps), 5 seeds each.
cases:
  - {ground_static_friction: 0.4, ground_dynamic_friction: 0.4, gait.steps: 6, random_seed: 0}
  - {ground_static_friction: 0.4, ground_dynamic_friction: 0.4, gait.steps: 6, random_seed: 1}
  - {ground_static_friction: 0.4, ground_dynamic_friction: 0.4, gait.steps: 6, random_seed: 2}
  - {ground_static_friction: 0.4, ground_dynamic_friction: 0.4, gait.steps: 6, random_seed: 3}
  - {ground_static_friction: 0.4, ground_dynamic_friction: 0.4, gait.steps: 6, random_seed: 4}
  - {sensors.noise_scale: 3, gait.steps: 10, random_seed: 0}
  - {sensors.noise_scale: 3, gait.steps: 10, random_seed: 1}
  - {sensors.noise_scale: 3, gait.steps: 10, random_seed: 2}
  - {sensors.noise_scale: 3, gait.steps: 10, random_seed: 3}
  - {sensors.noise_scale: 3, gait.steps: 10, random_seed: 4}
