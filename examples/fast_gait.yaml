# A faster, longer gait (work toward issue 29; docs/GAIT_SPEED.md has its figures):
# 0.30 m steps from a deeper crouch, a paced CoM shift, a shorter, smoother swing with
# a toe-off for the rear foot, and shorter waits.
# python -m atlas_drake.run --scenario examples/fast_gait.yaml --steps 10
stand:
  knee_bend: 1.3          # a deeper crouch: the reach for 0.30 m steps [rad]
gait:
  step_length: 0.3        # landing sole centre ahead of the stance sole centre [m]
  com_increment: 0.004    # the shift's top speed: 0.4 m/s at 100 Hz [m per tick]
  com_acceleration: 0.6   # the shift's acceleration limit [m/s^2]
  reanchor_duration: 0.2  # [s]
  touchdown_search_fraction: 0.7
  swing:
    duration: 1.0         # lift + forward + lower [s]
    lift_height: 0.06     # [m]
    overlap: 0.16         # the forward move overlaps the lift and the lowering [-]
    toe_off_pitch: 0.3    # the rear sole pitches toe-down as it lifts [rad]
    landing_depth: 0.005  # the path ends this far below the floor [m]
    probe_duration: 0.5   # [s]
safety:
  # A wider band: the commanded CoM keeps off the thin diagonal edge of a long stance's
  # hull (with 3 cm, seed 2's body drifted past its command and left the polygon).
  penalty_band_width: 0.05
