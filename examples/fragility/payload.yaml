# Fragility: a payload welded to the upper torso (model error the controller does not
# know), its mass [kg] against its height above the torso's origin [m] (the factor
# `payload_height`: model_error.payload_offset [0, 0, h]), 2-step walks, 2 seeds a point
# (12 runs: a heatmap and the curves of the mass, one a height).
# atlas-drake fragility examples/fragility/payload.yaml --out runs/fragility_payload
base:
  gait: {steps: 2}
axes:
  model_error.payload_mass: [10, 20, 30]
  payload_height: [0.1, 0.5]
seeds: 2
