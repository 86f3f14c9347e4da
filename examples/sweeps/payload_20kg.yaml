# Issue 10: a 20 kg payload on the upper torso (0.3 m above its origin), 20 seeds x 6 steps,
# the default scenario otherwise (whole-body QP, noisy sensors).
base:
  gait: {steps: 6}
  model_error: {payload_mass: 20.0}
axes:
  random_seed: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19]
