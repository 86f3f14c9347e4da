# An example scenario: only the fields that change; everything else keeps its default.
#   python -m atlas_drake.run --scenario examples/slow_long_steps.yaml
random_seed: 7
gait:
  steps: 4
  action_map: thesis        # the thesis' joint sets instead of the CoM Jacobian
  step_length: 0.14         # landing sole centre ahead of the stance sole centre [m]
  swing_duration: 2.5       # lift, forward and lower [s]
  lift_height: 0.06         # swing-foot clearance [m]
controller:
  gains:
    legs: {kp: 10.0, kd: 6.3}   # soft stance legs (see DESIGN.md on load transfer)
safety:
  penalty_band_width: 0.025 # the band along the inside of the support polygon's edge [m]
