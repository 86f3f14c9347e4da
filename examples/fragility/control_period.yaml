# Fragility: the control cycle, the whole-body QP's solve period with the sensing period
# (the factor `control_period` [s]: both together; 10 ms is the default and the longest
# the ranges allow, and each must divide gait.planner_period, 10 ms), 2-step walks,
# 2 seeds a point (6 runs; the 2 ms cycle solves five times as many QPs).
# atlas-drake fragility examples/fragility/control_period.yaml --out runs/fragility_period
base:
  gait: {steps: 2}
axes:
  control_period: [0.002, 0.005, 0.01]
seeds: 2
