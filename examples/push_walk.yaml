# The walk with a push during the first double-support shift (issue 9's done-when):
#   python -m atlas_drake.run --scenario examples/push_walk.yaml --steps 6
# 50 N forward on the utorso origin for 0.1 s at t = 1.0 s (5 N s).
disturbances:
  - {time: 1.0, duration: 0.1, body: utorso, force: [50, 0, 0]}  # [s], [s], name, [N] in W
