# Issues 9 and 10: seeds 0-19 x 10 steps on the default scenario (whole-body QP on the
# noisy sensors). python -m atlas_drake.sweep examples/sweeps/seeds_10_steps.yaml --out runs/seeds
base:
  gait: {steps: 10}
axes:
  random_seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
