# Fragility: every link's mass (and inertia) scaled in the simulated robot, not in its
# model (the factor `mass_scale`: model_error.mass_scale of every link group), 2-step
# walks, 2 seeds a point (8 runs).
# atlas-drake fragility examples/fragility/mass_scale.yaml --out runs/fragility_mass
base:
  gait: {steps: 2}
axes:
  mass_scale: [0.8, 1.0, 1.2, 1.4]
seeds: 2
