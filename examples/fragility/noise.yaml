# Fragility: sensor noise, x0 to x4 of the default levels (sensors.noise_scale), 2-step
# walks, 2 seeds a point (8 runs).
# atlas-drake fragility examples/fragility/noise.yaml --out runs/fragility_noise
base:
  gait: {steps: 2}
axes:
  sensors.noise_scale: [0, 1, 2, 4]
seeds: 2
