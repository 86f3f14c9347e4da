# The thesis' action map: joint sets instead of the constrained CoM Jacobian.
#   python -m atlas_drake.run --scenario examples/thesis_map.yaml
# In double support this map moves the CoM forward by torso pitch alone, and Atlas v5's
# back_bky stops at 0.54 rad: the CoM can then travel about 10 cm forward, so the
# steps are shorter than the default 0.12 m.
gait:
  action_map: thesis
  step_length: 0.08   # landing sole centre ahead of the stance sole centre [m]
  # Torso pitch moves 84 kg of torso: at the default 1 mm per tick (10 cm/s of CoM) its
  # reaction asks for centres of pressure outside the soles; half that speed is safe.
  com_increment: 0.0005 # part of an action executed per planner tick [m]
