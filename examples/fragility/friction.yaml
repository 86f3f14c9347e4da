# Fragility: ground friction (static = dynamic, the factor `friction`) from 1.0 down to
# 0.3, 2-step walks, 2 seeds a point (8 runs; a few minutes on 2 cores).
# atlas-drake fragility examples/fragility/friction.yaml --out runs/fragility_friction
base:
  gait: {steps: 2}
axes:
  friction: [0.3, 0.5, 0.7, 1.0]
seeds: 2
