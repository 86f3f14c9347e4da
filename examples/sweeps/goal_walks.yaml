# Issue 12: the five goal walks of the done-when, seeds 0-4, default scenario (QP, noisy
# sensors). python -m atlas_drake.sweep examples/sweeps/goal_walks.yaml --out runs/goal_walks
cases:
  - {gait.goal: {x: 1.0, y: 0, yaw: 0}, random_seed: 0}
  - {gait.goal: {x: 1.0, y: 0, yaw: 0}, random_seed: 1}
  - {gait.goal: {x: 1.0, y: 0, yaw: 0}, random_seed: 2}
  - {gait.goal: {x: 1.0, y: 0, yaw: 0}, random_seed: 3}
  - {gait.goal: {x: 1.0, y: 0, yaw: 0}, random_seed: 4}
  - {gait.goal: {x: 0.6, y: 0.4, yaw: 90}, random_seed: 0}
  - {gait.goal: {x: 0.6, y: 0.4, yaw: 90}, random_seed: 1}
  - {gait.goal: {x: 0.6, y: 0.4, yaw: 90}, random_seed: 2}
  - {gait.goal: {x: 0.6, y: 0.4, yaw: 90}, random_seed: 3}
  - {gait.goal: {x: 0.6, y: 0.4, yaw: 90}, random_seed: 4}
  - {gait.goal: {x: 0, y: -0.3, yaw: 0}, random_seed: 0}
  - {gait.goal: {x: 0, y: -0.3, yaw: 0}, random_seed: 1}
  - {gait.goal: {x: 0, y: -0.3, yaw: 0}, random_seed: 2}
  - {gait.goal: {x: 0, y: -0.3, yaw: 0}, random_seed: 3}
  - {gait.goal: {x: 0, y: -0.3, yaw: 0}, random_seed: 4}
  - {gait.goal: {x: -0.3, y: 0, yaw: 0}, random_seed: 0}
  - {gait.goal: {x: -0.3, y: 0, yaw: 0}, random_seed: 1}
  - {gait.goal: {x: -0.3, y: 0, yaw: 0}, random_seed: 2}
  - {gait.goal: {x: -0.3, y: 0, yaw: 0}, random_seed: 3}
  - {gait.goal: {x: -0.3, y: 0, yaw: 0}, random_seed: 4}
  - {gait.goal: {x: 0, y: 0, yaw: 180}, random_seed: 0}
  - {gait.goal: {x: 0, y: 0, yaw: 180}, random_seed: 1}
  - {gait.goal: {x: 0, y: 0, yaw: 180}, random_seed: 2}
  - {gait.goal: {x: 0, y: 0, yaw: 180}, random_seed: 3}
  - {gait.goal: {x: 0, y: 0, yaw: 180}, random_seed: 4}
