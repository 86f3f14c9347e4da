# A 0.5 deg/s gyro bias on every axis from the start; 10-step walks, seeds 0-9.
# python -m atlas_drake.sweep examples/sweeps/gyro_bias_10_steps.yaml --out runs/gyro_bias
base:
  gait:
    steps: 10
  faults:
  - kind: gyro_bias
    time: 0.0
    rate_deg_s:
    - 0.5
    - 0.5
    - 0.5
axes:
  random_seed:
  - 0
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  - 7
  - 8
  - 9
