# Fragility: pushes of 0.1 s on the upper torso, by impulse [N s], direction [deg,
# 0 forward, 90 left] and phase: standing (mid settle, before the first shift), weight
# shift (mid first double-support shift), single support (mid first swing), each at its
# time in the undisturbed walk of the same seed (run first: DIR/reference/). 1-step
# walks, 2 seeds a point (48 runs and 2 reference walks; about 10 minutes on 2 cores).
# atlas-drake fragility examples/fragility/push.yaml --out runs/fragility_push
base:
  gait: {steps: 1, settle_duration: 1.0}  # standing: pushed at 0.5 s, as the push exam
axes:
  push.impulse: [30, 60]
  push.direction: [0, 90, 180, 270]
  push.phase: [standing, shift, single]
seeds: 2
