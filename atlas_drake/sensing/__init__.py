"""The sensing layer: the simulated instruments (``sensors``: joint encoders, a pelvis
IMU from Drake's Gyroscope and Accelerometer, foot force-torque sensors, seeded noise)
and the ``StateEstimator`` (``estimator``: leg odometry fused with the IMU); ``config``:
``SensorsConfig``."""
